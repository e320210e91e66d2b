// The trained policy as a node and the evaluator use it: loaded from a checkpoint folder, it turns an
// observation history (raw frames, or the people's keypoints) into a chunk of the facilitator's future
// joint displacements. The header is torch-free, so ROS code including it stays quick to compile.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "diffusion_facilitator/core/policy/facilitator_policy.h"
#include "diffusion_facilitator/core/policy/rest_pose.h"

namespace diffusion_facilitator {

struct PolicyLoadOptions {
  // What the caller was configured for; a checkpoint trained otherwise is a ConfigError at load time that
  // names the differing field (ObservationSpec::requireSame).
  std::optional<ObservationSpec> expected_spec;
  std::optional<Conditioning> expected_conditioning;  // a node that only knows its conditioning
  std::string device = "cpu";
  std::uint64_t seed = 0;  // of the sampling noise
  // Sampling on the same trained network: "" keeps the checkpoint's; diffusion_x, ddpm or ddim.
  std::string sampler;
  int extra_steps = -1;  // Diffusion-X / DDIM M; -1 keeps the checkpoint's
  int ddim_steps = -1;   // DDIM S; -1 keeps the checkpoint's
  // Classifier-free guidance w (model.guidance_scale, docs/learning.md section 3) instead of the
  // checkpoint's; negative keeps it. 1 is the plain conditional model; another value needs a diffusion
  // checkpoint trained with model.condition_dropout > 0 (a ConfigError otherwise) and doubles the calls.
  double guidance_scale = -1.0;
  // The factor on the regressed mean of a model.mean_residual checkpoint (PolicyNetworkConfig::mean_scale,
  // 0..1); negative keeps 1, the model as trained. Another value on a checkpoint without a mean is a
  // ConfigError.
  double mean_scale = -1.0;
  // A model.invitation_decision checkpoint's decision: "drawn" (each sample's from the head's probability, as
  // trained), "shared" (one draw from it per call, the same for every sample: the samples a closed loop
  // averages into one command are then of one mode), or "invite" / "wait" for every sample: a diagnostic of
  // whether the denoiser draws the mode it is told, apart from whether the head tells it. The draws are made
  // either way, so a seed gives the same noise under each. Another value than drawn on a checkpoint without
  // the decision is a ConfigError.
  std::string invitation_decision = "drawn";
  int threads = 0;  // 0 keeps libtorch's default
  // Which implementation runs the denoiser at decision time: "auto" (the Eigen path of eigen_denoiser.h on
  // the CPU when the checkpoint allows it, about twice as fast at the compact size; libtorch otherwise),
  // "eigen" (an error if it cannot) or "libtorch". Both give the same actions up to float rounding.
  std::string inference = "auto";
};

// "auto", "eigen" or "libtorch"; anything else is a ConfigError naming `where`.
std::string checkInferenceName(const std::string& name, const std::string& where);

class DiffusionPolicy : public FacilitatorPolicy {
 public:
  // Throws FormatError for a missing/corrupt/truncated checkpoint (or one of an older format version),
  // ConfigError for a mismatch with the expectations.
  static std::unique_ptr<DiffusionPolicy> load(const std::string& folder, const PolicyLoadOptions& options = {});
  ~DiffusionPolicy() override;

  const ObservationSpec& spec() const override;
  // The observation's frames beyond spec().history are ignored; missing ones repeat the oldest given.
  // InputError: no frame, a raw policy without an image, a people frame of no size. Error: the network
  // produced a non-finite action (a corrupt checkpoint), so nothing non-finite ever reaches a robot.
  PolicyPrediction predict(const PolicyObservation& observation) override;
  std::vector<PolicyPrediction> predictSamples(const PolicyObservation& observation, int count) override;
  int networkCallsPerDecision() const override;
  std::string name() const override;

  std::string kindName() const;       // "diffusion" or "mse"
  std::string inferenceName() const;  // "eigen" or "libtorch": what predict() runs
  std::string description() const;

 private:
  DiffusionPolicy();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The factory a node calls: any trained policy kind behind the FacilitatorPolicy interface.
std::unique_ptr<FacilitatorPolicy> loadFacilitatorPolicy(const std::string& folder,
                                                         const PolicyLoadOptions& options = {});

// The checkpoint's rest pose, where a robot's generated facilitator starts (closed loop). Throws FormatError
// for an unreadable checkpoint and ConfigError, naming the folder and what to do, for one made before rest
// poses were stored.
RestPose checkpointRestPose(const std::string& folder);

}  // namespace diffusion_facilitator
