#include "diffusion_facilitator/core/evaluation/interval_csv.h"

#include <cmath>
#include <cstdio>

namespace diffusion_facilitator {

namespace {

std::string number(double v) {
  if (!std::isfinite(v)) return "nan";
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.6g", v);
  return buffer;
}

}  // namespace

void IntervalCsv::add(const std::string& measure, const std::string& who, const Interval& value) {
  rows_ << measure << ',' << who << ',' << number(value.mean) << ',' << number(value.low) << ',' << number(value.high)
        << ',' << value.count << '\n';
}

std::string IntervalCsv::text() const { return "measure,who,mean,low,high,count\n" + rows_.str(); }

}  // namespace diffusion_facilitator
