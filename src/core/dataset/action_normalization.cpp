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

ActionStatsAccumulator::ActionStatsAccumulator(std::size_t joints)
    : joints_(joints), n_(2 * joints, 0), mean_(2 * joints, 0.0), m2_(2 * joints, 0.0) {}

void ActionStatsAccumulator::add(const FacilitatorMotion& motion) {
  if (motion.valid.size() != joints_) throw InputError("motion has the wrong number of joints for the statistics");
  for (std::size_t j = 0; j < joints_; ++j) {
    if (!motion.valid[j]) continue;
    const double v[2] = {motion.dx[j], motion.dy[j]};
    for (int c = 0; c < 2; ++c) {
      const std::size_t d = 2 * j + static_cast<std::size_t>(c);
      ++n_[d];
      const double delta = v[c] - mean_[d];
      mean_[d] += delta / static_cast<double>(n_[d]);
      m2_[d] += delta * (v[c] - mean_[d]);
    }
  }
}

ActionNormalization ActionStatsAccumulator::finish(double min_std) const {
  ActionNormalization a;
  a.mean.resize(2 * joints_);
  a.std.resize(2 * joints_);
  a.count = n_;
  for (std::size_t d = 0; d < 2 * joints_; ++d) {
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
