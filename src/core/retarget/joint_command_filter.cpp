#include "diffusion_facilitator/core/retarget/joint_command_filter.h"

#include <algorithm>
#include <cmath>
#include <limits>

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
  if (!(options_.default_velocity > 0.0) || !std::isfinite(options_.default_velocity))
    throw ConfigError("default_velocity must be a finite velocity > 0");
  positions_.resize(limits_.joints().size());
  for (std::size_t i = 0; i < positions_.size(); ++i) {
    const JointLimit& limit = limits_.joints()[i];
    positions_[i] = limit.clamp(0.0);
    double velocity = limit.velocity;
    if (!std::isfinite(velocity)) {
      velocity = options_.default_velocity;
      default_velocity_joints_.push_back(limit.name);
    }
    velocity_limits_.push_back(velocity * options_.velocity_scale);
  }
}

const std::vector<double>& JointCommandFilter::update(double stamp, const std::vector<double>& targets) {
  return update(stamp, std::numeric_limits<double>::quiet_NaN(), targets);
}

const std::vector<double>& JointCommandFilter::update(double stamp, double wall_time,
                                                      const std::vector<double>& targets) {
  if (targets.size() != positions_.size())
    throw InputError("joint targets: expected " + std::to_string(positions_.size()) + " values, got " +
                     std::to_string(targets.size()));
  for (double t : targets)
    if (std::isinf(t)) throw InputError("joint targets: infinite value");
  if (!std::isfinite(stamp)) throw InputError("joint targets: non-finite stamp");
  if (std::isinf(wall_time)) throw InputError("joint targets: infinite wall time");

  const auto step_of = [this](double now, double last) {
    return std::min(std::max(now - last, 0.0), options_.max_step_seconds);
  };
  const bool first = !has_stamp_;
  double dt = first ? 0.0 : step_of(stamp, last_stamp_);
  has_stamp_ = true;
  last_stamp_ = stamp;
  if (std::isnan(wall_time)) {
    has_wall_time_ = false;
  } else {
    if (has_wall_time_) dt = std::min(dt, step_of(wall_time, last_wall_time_));
    has_wall_time_ = true;
    last_wall_time_ = wall_time;
  }
  if (first || dt <= 0.0) return positions_;

  const double alpha =
      options_.smoothing_time_constant > 0.0 ? 1.0 - std::exp(-dt / options_.smoothing_time_constant) : 1.0;
  for (std::size_t i = 0; i < positions_.size(); ++i) {
    if (std::isnan(targets[i])) continue;  // no target: hold
    const JointLimit& limit = limits_.joints()[i];
    const double target = limit.clamp(targets[i]);
    double step = alpha * (target - positions_[i]);
    const double max_step = velocity_limits_[i] * dt;
    step = std::min(max_step, std::max(-max_step, step));
    positions_[i] = limit.clamp(positions_[i] + step);
  }
  return positions_;
}

void JointCommandFilter::notePublished(double wall_time) {
  if (!std::isfinite(wall_time)) throw InputError("joint positions: non-finite wall time of publication");
  has_wall_time_ = true;
  last_wall_time_ = wall_time;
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
  has_wall_time_ = false;
}

}  // namespace diffusion_facilitator
