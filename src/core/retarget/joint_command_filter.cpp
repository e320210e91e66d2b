#include "diffusion_facilitator/core/retarget/joint_command_filter.h"

#include <algorithm>
#include <cmath>

#include "diffusion_facilitator/core/errors.h"

namespace diffusion_facilitator {

JointCommandFilter::JointCommandFilter(RobotJointLimits limits, const JointCommandFilterOptions& options)
    : limits_(std::move(limits)), options_(options) {
  if (!(options_.smoothing_time_constant >= 0.0) || !std::isfinite(options_.smoothing_time_constant))
    throw ConfigError("smoothing_time_constant must be >= 0 seconds");
  if (!(options_.max_step_seconds > 0.0) || !std::isfinite(options_.max_step_seconds))
    throw ConfigError("max_step_seconds must be > 0 seconds");
  if (!(options_.velocity_scale > 0.0 && options_.velocity_scale <= 1.0))
    throw ConfigError("velocity_scale must be in (0, 1]");
  positions_.resize(limits_.joints().size());
  for (std::size_t i = 0; i < positions_.size(); ++i) positions_[i] = limits_.joints()[i].clamp(0.0);
}

const std::vector<double>& JointCommandFilter::update(double stamp, const std::vector<double>& targets) {
  if (targets.size() != positions_.size())
    throw InputError("joint targets: expected " + std::to_string(positions_.size()) + " values, got " +
                     std::to_string(targets.size()));
  for (double t : targets)
    if (std::isinf(t)) throw InputError("joint targets: infinite value");
  if (!std::isfinite(stamp)) throw InputError("joint targets: non-finite stamp");

  double dt = 0.0;
  if (has_stamp_) dt = std::min(std::max(stamp - last_stamp_, 0.0), options_.max_step_seconds);
  has_stamp_ = true;
  last_stamp_ = stamp;
  if (dt <= 0.0) return positions_;

  const double alpha =
      options_.smoothing_time_constant > 0.0 ? 1.0 - std::exp(-dt / options_.smoothing_time_constant) : 1.0;
  for (std::size_t i = 0; i < positions_.size(); ++i) {
    if (std::isnan(targets[i])) continue;  // no target: hold
    const JointLimit& limit = limits_.joints()[i];
    const double target = limit.clamp(targets[i]);
    double step = alpha * (target - positions_[i]);
    const double max_step = limit.velocity * options_.velocity_scale * dt;
    step = std::min(max_step, std::max(-max_step, step));
    positions_[i] = limit.clamp(positions_[i] + step);
  }
  return positions_;
}

void JointCommandFilter::reset(const std::vector<double>& positions) {
  if (positions.size() != positions_.size())
    throw InputError("joint positions: expected " + std::to_string(positions_.size()) + " values, got " +
                     std::to_string(positions.size()));
  for (std::size_t i = 0; i < positions_.size(); ++i) {
    if (!std::isfinite(positions[i])) throw InputError("joint positions: non-finite value");
    positions_[i] = limits_.joints()[i].clamp(positions[i]);
  }
  has_stamp_ = false;
}

}  // namespace diffusion_facilitator
