// What a node (and the evaluator) calls to get the facilitator's next movements. Implementations: the
// trained diffusion policy (and its baselines) loaded from a checkpoint folder, and NoMotionPolicy.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "diffusion_facilitator/core/pose/keypoint.h"

namespace diffusion_facilitator {

// The observation conditioning a policy was trained on.
enum class Conditioning { kRaw, kPlotted };
std::string conditioningName(Conditioning conditioning);   // "raw", "plotted"
Conditioning parseConditioning(const std::string& name);    // throws ConfigError

struct PolicyObservation {
  cv::Mat image;       // BGR frame of any size (raw conditioning); may be empty for plotted policies
  PeopleFrame people;  // everyone's keypoints in the frame (plotted conditioning; also gives the current pose)
};

struct PolicyPrediction {
  std::vector<int> joints;  // BODY_25 indices of the predicted joints, in column order
  // steps x joints, pixels of the source frame; row 0 is the movement to the next frame.
  Eigen::MatrixXf dx;
  Eigen::MatrixXf dy;
};

class FacilitatorPolicy {
 public:
  virtual ~FacilitatorPolicy() = default;
  virtual Conditioning conditioning() const = 0;
  virtual std::vector<int> joints() const = 0;
  // Throws InputError for an observation that lacks what the conditioning needs (e.g. an empty image).
  virtual PolicyPrediction predict(const PolicyObservation& observation) = 0;
};

// Predicts no movement at all: the baseline every result is reported beside.
class NoMotionPolicy : public FacilitatorPolicy {
 public:
  explicit NoMotionPolicy(std::vector<int> joints, Conditioning conditioning = Conditioning::kPlotted);
  Conditioning conditioning() const override { return conditioning_; }
  std::vector<int> joints() const override { return joints_; }
  PolicyPrediction predict(const PolicyObservation& observation) override;

 private:
  std::vector<int> joints_;
  Conditioning conditioning_;
};

// The upper-body joints the package predicts by default: Nose, Neck, shoulders, elbows, wrists, eyes, ears.
std::vector<int> defaultFacilitatorJoints();

}  // namespace diffusion_facilitator
