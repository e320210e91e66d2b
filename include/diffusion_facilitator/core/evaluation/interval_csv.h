// The CSV the comparison tools write with --metrics (compare_contingency, plan_head_at_turns): one row per
// figure, `measure,who,mean,low,high,count`, numbers to 6 significant digits, "nan" where a figure has none.
#pragma once

#include <sstream>
#include <string>

#include "diffusion_facilitator/core/evaluation/block_bootstrap.h"

namespace diffusion_facilitator {

class IntervalCsv {
 public:
  void add(const std::string& measure, const std::string& who, const Interval& value);
  // The header and the rows added so far.
  std::string text() const;

 private:
  std::ostringstream rows_;
};

}  // namespace diffusion_facilitator
