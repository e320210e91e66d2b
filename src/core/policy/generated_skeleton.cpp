#include "diffusion_facilitator/core/policy/generated_skeleton.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/pose/keypoint_formats.h"

namespace diffusion_facilitator {
namespace {

// The BODY_25 tree rooted at the neck, parents before children: {joint, parent} (-1: the root).
constexpr std::array<std::array<int, 2>, 25> kTree = {{
    {kNeck, -1},           {kNose, kNeck},        {kRShoulder, kNeck}, {kLShoulder, kNeck},   {kMidHip, kNeck},
    {kRElbow, kRShoulder}, {kLElbow, kLShoulder}, {kREye, kNose},      {kLEye, kNose},        {kRHip, kMidHip},
    {kLHip, kMidHip},      {kRWrist, kRElbow},    {kLWrist, kLElbow},  {kREar, kREye},        {kLEar, kLEye},
    {kRKnee, kRHip},       {kLKnee, kLHip},       {kRAnkle, kRKnee},   {kLAnkle, kLKnee},     {kLBigToe, kLAnkle},
    {kLSmallToe, kLAnkle}, {kLHeel, kLAnkle},     {kRBigToe, kRAnkle}, {kRSmallToe, kRAnkle}, {kRHeel, kRAnkle},
}};

Eigen::Vector2d clampNorm(const Eigen::Vector2d& v, double max_norm) {
  const double n = v.norm();
  return n > max_norm ? Eigen::Vector2d(v * (max_norm / n)) : v;
}

}  // namespace

void SkeletonBounds::validate() const {
  if (!(rest_pull_time_s >= 0.0)) throw ConfigError("closed_loop.rest_pull_time_s must be >= 0 (0: no pull)");
  if (!(max_root_offset > 0.0)) throw ConfigError("closed_loop.max_root_offset must be positive (radians)");
  if (!(bone_min_ratio > 0.0 && bone_min_ratio <= 1.0))
    throw ConfigError("closed_loop.bone_min_ratio must be in (0, 1], got " + std::to_string(bone_min_ratio));
  if (!(bone_max_ratio >= 1.0 && std::isfinite(bone_max_ratio)))
    throw ConfigError("closed_loop.bone_max_ratio must be >= 1, got " + std::to_string(bone_max_ratio));
}

GeneratedSkeleton::GeneratedSkeleton(const RestPose& rest, const EquirectGeometry& frame, double seat_azimuth,
                                     double fps, const SkeletonBounds& bounds)
    : frame_(frame), bounds_(bounds) {
  bounds_.validate();
  if (rest.empty()) throw ConfigError("generated skeleton: the rest pose has no joints");
  if (!(fps > 0.0)) throw ConfigError("generated skeleton: fps must be positive");
  const double px_per_rad = frame.width() / (2.0 * M_PI);
  seat_x_ = frame.sphericalToPixel({std::remainder(seat_azimuth, 2.0 * M_PI), 0.0}).x();
  decay_ = bounds_.rest_pull_time_s > 0.0 ? std::exp(-1.0 / (fps * bounds_.rest_pull_time_s)) : 1.0;
  max_root_px_ = bounds_.max_root_offset * px_per_rad;
  for (std::size_t j = 0; j < 25; ++j) {
    present_[j] = rest.has(static_cast<int>(j));
    confidence_[j] = rest.confidence[j];
    const double row = frame.sphericalToPixel({0.0, rest.elevation[j]}).y();
    rest_[j] = Eigen::Vector2d(rest.azimuth[j] * px_per_rad, row);
    reach_px_[j] = rest.reach[j] > 0.0 ? rest.reach[j] * px_per_rad : std::numeric_limits<double>::infinity();
  }
  reset();
}

void GeneratedSkeleton::reset() { current_ = rest_; }

void GeneratedSkeleton::step(const std::vector<int>& joints, const Eigen::VectorXf& dx, const Eigen::VectorXf& dy) {
  const auto n = static_cast<Eigen::Index>(joints.size());
  if (dx.size() != n || dy.size() != n)
    throw InputError("generated skeleton: " + std::to_string(joints.size()) + " joints but " +
                     std::to_string(dx.size()) + " dx and " + std::to_string(dy.size()) + " dy");
  if (!dx.allFinite() || !dy.allFinite()) throw InputError("generated skeleton: non-finite displacement");
  std::array<Eigen::Vector2d, 25> move{};
  std::array<bool, 25> driven{};
  for (Eigen::Index c = 0; c < n; ++c) {
    const int j = joints[static_cast<std::size_t>(c)];
    if (j < 0 || j >= kBody25Count) throw InputError("generated skeleton: BODY_25 index " + std::to_string(j));
    move[static_cast<std::size_t>(j)] = Eigen::Vector2d(dx(c), dy(c));
    driven[static_cast<std::size_t>(j)] = true;
  }
  // Proposed positions: predicted joints move by their step, the others with their parent; then the pull.
  std::array<Eigen::Vector2d, 25> proposed = current_;
  for (const auto& [joint, parent] : kTree) {
    const auto j = static_cast<std::size_t>(joint);
    if (!present_[j]) continue;
    if (driven[j]) {
      proposed[j] += move[j];
    } else if (parent >= 0 && present_[static_cast<std::size_t>(parent)]) {
      const auto p = static_cast<std::size_t>(parent);
      proposed[j] += proposed[p] - current_[p];
    }
  }
  // The pull toward rest, then each joint within its reach of rest (the training facilitator's range).
  for (std::size_t j = 0; j < 25; ++j)
    proposed[j] = rest_[j] + clampNorm((proposed[j] - rest_[j]) * decay_, reach_px_[j]);
  // The bounds, root first: each bone keeps its proposed direction at a bounded length.
  std::array<Eigen::Vector2d, 25> bounded = proposed;
  for (const auto& [joint, parent] : kTree) {
    const auto j = static_cast<std::size_t>(joint);
    if (!present_[j]) continue;
    if (parent < 0 || !present_[static_cast<std::size_t>(parent)]) {
      bounded[j] = rest_[j] + clampNorm(proposed[j] - rest_[j], max_root_px_);
      continue;
    }
    const auto p = static_cast<std::size_t>(parent);
    const double rest_length = (rest_[j] - rest_[p]).norm();
    Eigen::Vector2d bone = proposed[j] - proposed[p];
    const double length = bone.norm();
    if (rest_length > 1e-6) {
      if (length < 1e-9) bone = rest_[j] - rest_[p];  // collapsed: back to the rest direction
      const double target =
          std::clamp(bone.norm(), bounds_.bone_min_ratio * rest_length, bounds_.bone_max_ratio * rest_length);
      bone *= target / bone.norm();
    }
    bounded[j] = bounded[p] + bone;
  }
  current_ = bounded;
}

Body25Pose GeneratedSkeleton::toFrame(const std::array<Eigen::Vector2d, 25>& positions) const {
  Body25Pose pose{};
  for (std::size_t j = 0; j < 25; ++j)
    if (present_[j]) pose[j] = Keypoint{frame_.wrapX(seat_x_ + positions[j].x()), positions[j].y(), confidence_[j]};
  return pose;
}

Body25Pose GeneratedSkeleton::pose() const { return toFrame(current_); }
Body25Pose GeneratedSkeleton::restPose() const { return toFrame(rest_); }

}  // namespace diffusion_facilitator
