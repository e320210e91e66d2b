#include "diffusion_facilitator/core/dataset/action_normalization.h"

#include <algorithm>
#include <cmath>

#include "diffusion_facilitator/core/errors.h"

namespace diffusion_facilitator {

YAML::Node ActionNormalization::toYaml() const {
  YAML::Node n;
  n["mean"] = mean;
  n["std"] = std;
  n["count"] = count;
  n["mean"].SetStyle(YAML::EmitterStyle::Flow);
  n["std"].SetStyle(YAML::EmitterStyle::Flow);
  n["count"].SetStyle(YAML::EmitterStyle::Flow);
  return n;
}

ActionNormalization ActionNormalization::fromYaml(const YAML::Node& node, const std::string& source) {
  ActionNormalization a;
  try {
    a.mean = node["mean"].as<std::vector<float>>();
    a.std = node["std"].as<std::vector<float>>();
    if (node["count"]) a.count = node["count"].as<std::vector<std::int64_t>>();
  } catch (const YAML::Exception& e) {
    throw FormatError(source + ": normalisation statistics are malformed (" + e.what() + ")");
  }
  if (a.mean.empty() || a.mean.size() != a.std.size())
    throw FormatError(source + ": normalisation mean and std must be non-empty and of equal length");
  for (float s : a.std)
    if (!(s > 0.f) || !std::isfinite(s)) throw FormatError(source + ": normalisation std must be positive");
  if (a.count.size() != a.mean.size()) a.count.assign(a.mean.size(), 0);
  return a;
}

ActionStatsAccumulator::ActionStatsAccumulator(std::size_t dims)
    : dims_(dims), n_(dims, 0), mean_(dims, 0.0), m2_(dims, 0.0) {
  if (dims % 2 != 0) throw InputError("action statistics need (dx, dy) pairs, got " + std::to_string(dims) + " dims");
}

void ActionStatsAccumulator::add(const std::vector<float>& values, const std::vector<std::uint8_t>& valid) {
  if (values.size() != dims_ || valid.size() * 2 != dims_)
    throw InputError("action of " + std::to_string(values.size()) + " values for statistics of " +
                     std::to_string(dims_));
  for (std::size_t d = 0; d < dims_; ++d) {
    if (!valid[d / 2]) continue;
    ++n_[d];
    const double delta = values[d] - mean_[d];
    mean_[d] += delta / static_cast<double>(n_[d]);
    m2_[d] += delta * (values[d] - mean_[d]);
  }
}

ActionNormalization ActionStatsAccumulator::finish(double min_std) const {
  ActionNormalization a;
  a.mean.resize(dims_);
  a.std.resize(dims_);
  a.count = n_;
  for (std::size_t d = 0; d < dims_; ++d) {
    if (n_[d] < 2) {
      a.mean[d] = 0.f;
      a.std[d] = 1.f;
      continue;
    }
    a.mean[d] = static_cast<float>(mean_[d]);
    a.std[d] = static_cast<float>(std::max(min_std, std::sqrt(m2_[d] / static_cast<double>(n_[d] - 1))));
  }
  return a;
}

}  // namespace diffusion_facilitator
