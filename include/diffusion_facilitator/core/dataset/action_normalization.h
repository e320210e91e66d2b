// Per-dimension mean and standard deviation of the action chunks, from the training samples' valid entries
// only. Chunks are flattened as [(step * joints + joint) * 2 + {0: dx, 1: dy}].
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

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
  explicit ActionStatsAccumulator(std::size_t dims);
  // `values` has dims() entries; `valid` one per (dx, dy) pair, i.e. dims() / 2.
  void add(const std::vector<float>& values, const std::vector<std::uint8_t>& valid);
  // A dimension with fewer than two samples gets mean 0, std 1; std is floored at `min_std` pixels so a
  // joint that never moves does not blow up the normalised values.
  ActionNormalization finish(double min_std = 0.01) const;

 private:
  std::size_t dims_;
  std::vector<std::int64_t> n_;
  std::vector<double> mean_, m2_;
};

}  // namespace diffusion_facilitator
