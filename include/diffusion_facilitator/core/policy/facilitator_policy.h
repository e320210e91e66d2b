// What a node (and the evaluator) calls to get the facilitator's next movements. Implementations: the
// trained diffusion policy (and its MSE baseline) loaded from a checkpoint folder, and NoMotionPolicy.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "diffusion_facilitator/core/observation/discussion_context.h"
#include "diffusion_facilitator/core/observation/observation_spec.h"
#include "diffusion_facilitator/core/pose/keypoint.h"

namespace diffusion_facilitator {

// One camera frame as a policy sees it.
struct ObservedFrame {
  cv::Mat image;       // BGR frame of any size (raw conditioning); may be empty for the others
  PeopleFrame people;  // everyone's keypoints in the frame (plotted and keypoints conditioning; the current pose)
};

// The observation history, newest first: frames[k] is k * history_stride frames before frames[0]. A policy
// takes exactly spec().history frames (ObservationHistory assembles them, padding at the start of a stream).
struct PolicyObservation {
  std::vector<ObservedFrame> frames;
  // The discussion at frames[0], for a policy whose spec observes a discussion context (only simulated
  // sessions give it: discussion_context.h); empty otherwise.
  std::optional<DiscussionMoment> discussion;
  // frames[0]; throws InputError if there is none.
  const ObservedFrame& current() const;
};

// A chunk of the facilitator's future movement: for steps s = 0..H-1 (s = 0 is the next frame) and each
// predicted joint, the displacement in pixels of the source frame from the current pose to the pose s + 1
// frames ahead. Cumulative, so executing a chunk never integrates (and drifts with) per-step errors.
struct PolicyPrediction {
  std::vector<int> joints;  // BODY_25 indices of the predicted joints, in column order
  Eigen::MatrixXf dx;       // steps x joints
  Eigen::MatrixXf dy;
  int steps() const { return static_cast<int>(dx.rows()); }
};

class FacilitatorPolicy {
 public:
  virtual ~FacilitatorPolicy() = default;
  // What the policy needs and what it predicts (its conditioning, joints, history, horizon, sizes).
  virtual const ObservationSpec& spec() const = 0;
  Conditioning conditioning() const { return spec().conditioning; }
  const std::vector<int>& joints() const { return spec().joints; }
  // Throws InputError for an observation that lacks what the conditioning needs (too few frames, an empty
  // image for raw conditioning, a people frame without an image size).
  virtual PolicyPrediction predict(const PolicyObservation& observation) = 0;
  // `count` independent samples for the same observation (best-of-K and diversity metrics). The default
  // calls predict() `count` times; the diffusion policy draws them in one batch.
  virtual std::vector<PolicyPrediction> predictSamples(const PolicyObservation& observation, int count);
  // Denoiser (network) calls per decision: T + M for Diffusion-X, 1 for the MSE model, 0 for no-motion.
  virtual int networkCallsPerDecision() const { return 0; }
  virtual std::string name() const = 0;
};

// Predicts no movement at all: the baseline every result is reported beside.
class NoMotionPolicy : public FacilitatorPolicy {
 public:
  explicit NoMotionPolicy(ObservationSpec spec = {});
  const ObservationSpec& spec() const override { return spec_; }
  PolicyPrediction predict(const PolicyObservation& observation) override;
  std::string name() const override { return "no_motion"; }

 private:
  ObservationSpec spec_;
};

// A prediction of `steps` steps of zero movement for `joints`.
PolicyPrediction zeroPrediction(const std::vector<int>& joints, int steps);
// The per-step movements of a cumulative chunk: row s is the displacement from step s - 1 to step s (row 0
// from the current pose), what a FacilitatorAction and the retargeter take.
PolicyPrediction perStepDeltas(const PolicyPrediction& cumulative);

}  // namespace diffusion_facilitator
