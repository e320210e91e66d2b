// The trained policy as a node and the evaluator use it: loaded from a checkpoint folder, it turns one
// observation (a raw frame, or the people's keypoints) into the facilitator's next joint deltas. The header
// is torch-free, so ROS code including it stays quick to compile.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "diffusion_facilitator/core/policy/facilitator_policy.h"

namespace diffusion_facilitator {

struct PolicyLoadOptions {
  // What the caller was configured for; a checkpoint trained otherwise is a ConfigError at load time.
  std::optional<Conditioning> expected_conditioning;
  std::optional<std::vector<int>> expected_joints;
  std::string device = "cpu";
  std::uint64_t seed = 0;  // of the sampling noise
  int extra_steps = -1;    // Diffusion-X M; -1 keeps the checkpoint's
  int threads = 0;         // 0 keeps libtorch's default
};

class DiffusionPolicy : public FacilitatorPolicy {
 public:
  // Throws FormatError for a missing/corrupt/truncated checkpoint, ConfigError for a mismatch with the
  // expectations.
  static std::unique_ptr<DiffusionPolicy> load(const std::string& folder, const PolicyLoadOptions& options = {});
  ~DiffusionPolicy() override;

  Conditioning conditioning() const override;
  std::vector<int> joints() const override;
  // InputError: raw policy without an image; plotted policy with a people frame of no size.
  PolicyPrediction predict(const PolicyObservation& observation) override;
  // From an already built S x S BGR observation (as stored in a dataset).
  PolicyPrediction predictFromObservation(const cv::Mat& observation);

  std::string kindName() const;  // "diffusion" or "mse"
  std::string description() const;

 private:
  DiffusionPolicy();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The factory a node calls: any trained policy kind behind the FacilitatorPolicy interface.
std::unique_ptr<FacilitatorPolicy> loadFacilitatorPolicy(const std::string& folder, const PolicyLoadOptions& options = {});

}  // namespace diffusion_facilitator
