#include "diffusion_facilitator/core/policy/facilitator_policy.h"

#include "diffusion_facilitator/core/errors.h"

namespace diffusion_facilitator {

const ObservedFrame& PolicyObservation::current() const {
  if (frames.empty()) throw InputError("the policy observation has no frame");
  return frames.front();
}

std::vector<PolicyPrediction> FacilitatorPolicy::predictSamples(const PolicyObservation& observation, int count) {
  if (count < 1) throw InputError("predictSamples needs at least one sample, got " + std::to_string(count));
  std::vector<PolicyPrediction> out;
  out.reserve(static_cast<std::size_t>(count));
  for (int k = 0; k < count; ++k) out.push_back(predict(observation));
  return out;
}

NoMotionPolicy::NoMotionPolicy(ObservationSpec spec) : spec_(std::move(spec)) { spec_.validate(); }

PolicyPrediction NoMotionPolicy::predict(const PolicyObservation&) {
  return zeroPrediction(spec_.joints, spec_.horizon);
}

PolicyPrediction zeroPrediction(const std::vector<int>& joints, int steps) {
  PolicyPrediction p;
  p.joints = joints;
  p.dx = Eigen::MatrixXf::Zero(steps, static_cast<Eigen::Index>(joints.size()));
  p.dy = Eigen::MatrixXf::Zero(steps, static_cast<Eigen::Index>(joints.size()));
  return p;
}

PolicyPrediction perStepDeltas(const PolicyPrediction& cumulative) {
  PolicyPrediction steps = cumulative;
  for (Eigen::Index s = steps.dx.rows() - 1; s > 0; --s) {
    steps.dx.row(s) -= cumulative.dx.row(s - 1);
    steps.dy.row(s) -= cumulative.dy.row(s - 1);
  }
  return steps;
}

}  // namespace diffusion_facilitator
