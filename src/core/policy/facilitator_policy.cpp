#include "diffusion_facilitator/core/policy/facilitator_policy.h"

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/pose/keypoint_formats.h"

namespace diffusion_facilitator {

std::string conditioningName(Conditioning conditioning) {
  return conditioning == Conditioning::kRaw ? "raw" : "plotted";
}

Conditioning parseConditioning(const std::string& name) {
  if (name == "raw") return Conditioning::kRaw;
  if (name == "plotted") return Conditioning::kPlotted;
  throw ConfigError("unknown conditioning '" + name + "': allowed values are raw, plotted");
}

NoMotionPolicy::NoMotionPolicy(std::vector<int> joints, Conditioning conditioning)
    : joints_(std::move(joints)), conditioning_(conditioning) {}

PolicyPrediction NoMotionPolicy::predict(const PolicyObservation&) {
  PolicyPrediction p;
  p.joints = joints_;
  p.dx = Eigen::MatrixXf::Zero(1, static_cast<Eigen::Index>(joints_.size()));
  p.dy = Eigen::MatrixXf::Zero(1, static_cast<Eigen::Index>(joints_.size()));
  return p;
}

std::vector<int> defaultFacilitatorJoints() {
  return {kNose, kNeck, kRShoulder, kRElbow, kRWrist, kLShoulder, kLElbow, kLWrist, kREye, kLEye, kREar, kLEar};
}

}  // namespace diffusion_facilitator
