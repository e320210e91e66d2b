#include "diffusion_facilitator/core/retarget/skeleton_mapper.h"

#include <algorithm>
#include <cmath>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/pose/keypoint_formats.h"

namespace diffusion_facilitator {
namespace {

double clampUnit(double v) { return std::min(1.0, std::max(-1.0, v)); }

struct Arm {
  int shoulder, elbow, wrist;
  double outward_sign;  // +1: the body's lateral axis (towards the left shoulder) points outwards
  MappedQuantity pitch, roll, elbow_flex;
};

}  // namespace

MeasuredAngles SkeletonMapper::measure(const Body25Pose& pose, const EquirectGeometry& frame) const {
  for (std::size_t i = 0; i < pose.size(); ++i)
    if (pose[i].valid() && !(std::isfinite(pose[i].x) && std::isfinite(pose[i].y)))
      throw InputError("facilitator keypoint " + formatInfo(KeypointFormat::kBody25).joint_names[i] +
                       " has a non-finite coordinate");

  MeasuredAngles out{};
  auto ok = [&](int k) { return pose[k].confidence >= geometry_.min_confidence && pose[k].valid(); };
  auto pt = [&](int k) { return Eigen::Vector2d(pose[k].x, pose[k].y); };
  // Seam-aware vector from a to b in pixels.
  auto vec = [&](int a, int b) { return frame.seamAwareDifference(pt(a), pt(b)); };

  if (!ok(kRShoulder) || !ok(kLShoulder)) return out;  // no body frame: nothing is measurable
  const Eigen::Vector2d across = vec(kRShoulder, kLShoulder);
  const double width = across.norm();
  if (!(width >= geometry_.min_shoulder_width_px) || width <= 0.0) return out;
  const Eigen::Vector2d lateral = across / width;  // towards the person's left shoulder
  // The normal of the shoulder line that points down the image is the body's "down".
  Eigen::Vector2d down(-lateral.y(), lateral.x());
  if (down.y() < 0.0) down = -down;

  // Head: the nose against the neck (or the middle of the shoulders when the neck is missing).
  if (ok(kNose)) {
    Eigen::Vector2d nose_from_neck;
    if (ok(kNeck)) {
      nose_from_neck = vec(kNeck, kNose);
    } else {
      nose_from_neck = vec(kRShoulder, kNose) - 0.5 * across;
    }
    const double side = nose_from_neck.dot(lateral) / width;
    const double height = -nose_from_neck.dot(down) / width;
    out[static_cast<int>(MappedQuantity::kHeadPan)] = std::asin(clampUnit(side / geometry_.head_yaw_ratio));
    out[static_cast<int>(MappedQuantity::kHeadTilt)] =
        std::asin(clampUnit((geometry_.head_neutral_height - height) / geometry_.head_pitch_ratio));
  }

  const Arm arms[2] = {{kRShoulder, kRElbow, kRWrist, -1.0, MappedQuantity::kRightShoulderPitch,
                        MappedQuantity::kRightShoulderRoll, MappedQuantity::kRightElbow},
                       {kLShoulder, kLElbow, kLWrist, +1.0, MappedQuantity::kLeftShoulderPitch,
                        MappedQuantity::kLeftShoulderRoll, MappedQuantity::kLeftElbow}};
  for (const Arm& arm : arms) {
    if (!ok(arm.elbow)) continue;
    const Eigen::Vector2d upper = vec(arm.shoulder, arm.elbow);
    const double along_down = upper.dot(down);
    const double along_out = arm.outward_sign * upper.dot(lateral);
    const double projected = upper.norm() / width;  // shoulder widths
    // Foreshortening: how far the upper arm leaves the image plane.
    const double out_of_plane = std::acos(std::min(1.0, projected / geometry_.upper_arm_ratio));
    // An elbow above the shoulder and more up than sideways is an arm raised forwards past horizontal:
    // pitch beyond 90 degrees, and the roll is read against "up" instead of "down".
    const bool raised_forward = along_down < 0.0 && std::abs(along_out) < -along_down;
    double pitch = raised_forward ? M_PI - out_of_plane : out_of_plane;
    out[static_cast<int>(arm.pitch)] = pitch;
    if (projected >= geometry_.min_arm_projection) {
      out[static_cast<int>(arm.roll)] =
          raised_forward ? std::atan2(along_out, -along_down) : std::atan2(along_out, along_down);
    }
    if (ok(arm.wrist)) {
      const Eigen::Vector2d fore = vec(arm.elbow, arm.wrist);
      const double n = upper.norm() * fore.norm();
      if (n > 0.0 && fore.norm() / width >= geometry_.min_arm_projection)
        out[static_cast<int>(arm.elbow_flex)] = std::acos(clampUnit(upper.dot(fore) / n));
    }
  }
  return out;
}

}  // namespace diffusion_facilitator
