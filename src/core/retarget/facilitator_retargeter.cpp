#include "diffusion_facilitator/core/retarget/facilitator_retargeter.h"

#include <cmath>
#include <limits>

#include "diffusion_facilitator/core/errors.h"

namespace diffusion_facilitator {

FacilitatorRetargeter::FacilitatorRetargeter(const RetargetConfig& config, RobotJointLimits limits)
    : config_(config),
      mapper_(config.geometry),
      filter_(std::move(limits), JointCommandFilterOptions{config.smoothing_time_constant, config.max_step_seconds,
                                                           config.velocity_scale, config.default_velocity}) {
  for (int i = 0; i < kMappedQuantityCount; ++i) {
    const JointMapping& m = config_.mappings[i];
    target_index_[i] = -1;
    if (!m.enabled) continue;
    try {
      filter_.limits().at(m.robot_joint);
    } catch (const ConfigError& e) {
      throw ConfigError(std::string("retarget.joints.") + mappedQuantityKey(static_cast<MappedQuantity>(i)) +
                        ".robot_joint: " + e.what());
    }
    target_index_[i] = filter_.limits().indexOf(m.robot_joint);
  }
}

void FacilitatorRetargeter::validate(const RetargetInput& input) const {
  if (input.image_width <= 0 || input.image_height <= 0)
    throw InputError("facilitator action: image size " + std::to_string(input.image_width) + "x" +
                     std::to_string(input.image_height) + " is not positive");
  const auto n = static_cast<Eigen::Index>(input.joints.size());
  if (input.current.size() != input.joints.size())
    throw InputError("facilitator action: " + std::to_string(input.joints.size()) + " joints but " +
                     std::to_string(input.current.size()) + " current keypoints");
  if (input.dx.cols() != n || input.dy.cols() != n || input.dx.rows() != input.dy.rows())
    throw InputError("facilitator action: deltas are " + std::to_string(input.dx.rows()) + "x" +
                     std::to_string(input.dx.cols()) + " and " + std::to_string(input.dy.rows()) + "x" +
                     std::to_string(input.dy.cols()) + ", expected steps x " + std::to_string(n));
  for (int j : input.joints)
    if (j < 0 || j >= 25) throw InputError("facilitator action: BODY_25 index " + std::to_string(j) + " out of range");
  if (!input.dx.allFinite() || !input.dy.allFinite()) throw InputError("facilitator action: non-finite delta");
  if (!std::isfinite(input.stamp)) throw InputError("facilitator action: non-finite stamp");
  if (std::isinf(input.wall_time)) throw InputError("facilitator action: infinite wall time");
}

Body25Pose FacilitatorRetargeter::predictedPose(const RetargetInput& input) const {
  validate(input);
  Body25Pose pose{};
  const auto steps = std::min<Eigen::Index>(config_.lookahead_steps, input.dx.rows());
  for (std::size_t c = 0; c < input.joints.size(); ++c) {
    Keypoint k = input.current[c];
    if (k.valid()) {
      const auto col = static_cast<Eigen::Index>(c);
      for (Eigen::Index s = 0; s < steps; ++s) {
        k.x += input.dx(s, col);
        k.y += input.dy(s, col);
      }
    }
    pose[static_cast<std::size_t>(input.joints[c])] = k;
  }
  return pose;
}

RetargetOutput FacilitatorRetargeter::update(const RetargetInput& input) {
  const Body25Pose pose = predictedPose(input);  // validates
  const EquirectGeometry frame(input.image_width, input.image_height);
  const MeasuredAngles measured = mapper_.measure(pose, frame);

  std::vector<double> targets(filter_.positions().size(), std::numeric_limits<double>::quiet_NaN());
  RetargetOutput out;
  for (int i = 0; i < kMappedQuantityCount; ++i) {
    if (target_index_[i] < 0 || !measured[i]) continue;
    const JointMapping& m = config_.mappings[i];
    targets[static_cast<std::size_t>(target_index_[i])] = m.gain * *measured[i] + m.offset;
    ++out.joints_updated;
  }
  out.facilitator_seen = out.joints_updated > 0;
  out.stamp = input.stamp;
  out.positions = filter_.update(input.stamp, input.wall_time, targets);
  return out;
}

RetargetOutput FacilitatorRetargeter::hold(double stamp, double wall_time) {
  RetargetOutput out;
  out.stamp = stamp;
  out.positions = filter_.update(
      stamp, wall_time, std::vector<double>(filter_.positions().size(), std::numeric_limits<double>::quiet_NaN()));
  return out;
}

}  // namespace diffusion_facilitator
