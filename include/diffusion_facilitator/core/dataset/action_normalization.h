// Per-dimension mean and standard deviation of the actions, from the training rows' valid entries only.
// Actions are flattened per joint as (dx_0, dy_0, dx_1, dy_1, ...).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "diffusion_facilitator/core/dataset/facilitator_motion.h"

namespace diffusion_facilitator {

struct ActionNormalization {
  std::vector<float> mean;
  std::vector<float> std;
  std::vector<std::int64_t> count;  // valid samples behind each dimension

  std::size_t dims() const { return mean.size(); }
  YAML::Node toYaml() const;
  // Throws FormatError naming `source` if the node is malformed or a std is not positive.
  static ActionNormalization fromYaml(const YAML::Node& node, const std::string& source);
};

// Streaming (Welford) accumulation, so building never needs all actions at once.
class ActionStatsAccumulator {
 public:
  explicit ActionStatsAccumulator(std::size_t joints);
  void add(const FacilitatorMotion& motion);
  // A dimension with fewer than two samples gets mean 0, std 1; std is floored at `min_std` pixels so a
  // joint that never moves does not blow up the normalised values.
  ActionNormalization finish(double min_std = 0.01) const;

 private:
  std::size_t joints_;
  std::vector<std::int64_t> n_;
  std::vector<double> mean_, m2_;
};

}  // namespace diffusion_facilitator
