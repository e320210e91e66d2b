#include "diffusion_facilitator/core/retarget/retarget_config.h"

#include "diffusion_facilitator/core/errors.h"

namespace diffusion_facilitator {
namespace {

constexpr const char* kQuantityKeys[kMappedQuantityCount] = {
    "head_pan",    "head_tilt",           "right_shoulder_pitch", "right_shoulder_roll",
    "right_elbow", "left_shoulder_pitch", "left_shoulder_roll",   "left_elbow"};

}  // namespace

const char* mappedQuantityKey(MappedQuantity quantity) { return kQuantityKeys[static_cast<int>(quantity)]; }

RetargetConfig RetargetConfig::defaults() {
  RetargetConfig c;
  // The joints of urdf/facilitator_robot.urdf carry the same names as the quantities.
  for (int i = 0; i < kMappedQuantityCount; ++i) c.mappings[i].robot_joint = kQuantityKeys[i];
  return c;
}

RetargetConfig RetargetConfig::fromConfig(const ConfigNode& root) {
  const ConfigNode node = root.has("retarget") ? root.child("retarget") : root;
  node.rejectUnknownKeys({"lookahead_steps", "smoothing_time_constant", "max_step_seconds", "velocity_scale",
                          "default_velocity", "geometry", "joints"});
  RetargetConfig c = defaults();
  c.lookahead_steps = static_cast<int>(node.getInt("lookahead_steps", c.lookahead_steps, 0, 1000));
  c.smoothing_time_constant = node.getDouble("smoothing_time_constant", c.smoothing_time_constant, 0.0, 10.0);
  c.max_step_seconds = node.getDouble("max_step_seconds", c.max_step_seconds, 1e-4, 10.0);
  c.velocity_scale = node.getDouble("velocity_scale", c.velocity_scale, 1e-3, 1.0);
  c.default_velocity = node.getDouble("default_velocity", c.default_velocity, 1e-3, 100.0);

  const ConfigNode g = node.child("geometry");
  g.rejectUnknownKeys({"min_confidence", "upper_arm_ratio", "head_yaw_ratio", "head_neutral_height", "head_pitch_ratio",
                       "min_arm_projection", "min_shoulder_width_px"});
  SkeletonGeometry& geo = c.geometry;
  geo.min_confidence = g.getDouble("min_confidence", geo.min_confidence, 0.0, 1.0);
  geo.upper_arm_ratio = g.getDouble("upper_arm_ratio", geo.upper_arm_ratio, 0.05, 5.0);
  geo.head_yaw_ratio = g.getDouble("head_yaw_ratio", geo.head_yaw_ratio, 0.01, 5.0);
  geo.head_neutral_height = g.getDouble("head_neutral_height", geo.head_neutral_height, -5.0, 5.0);
  geo.head_pitch_ratio = g.getDouble("head_pitch_ratio", geo.head_pitch_ratio, 0.01, 5.0);
  geo.min_arm_projection = g.getDouble("min_arm_projection", geo.min_arm_projection, 0.0, 5.0);
  geo.min_shoulder_width_px = g.getDouble("min_shoulder_width_px", geo.min_shoulder_width_px, 0.0, 1e4);

  const ConfigNode joints = node.child("joints");
  joints.rejectUnknownKeys(std::vector<std::string>(kQuantityKeys, kQuantityKeys + kMappedQuantityCount));
  for (int i = 0; i < kMappedQuantityCount; ++i) {
    const ConfigNode j = joints.child(kQuantityKeys[i]);
    j.rejectUnknownKeys({"robot_joint", "gain", "offset", "enabled"});
    JointMapping& m = c.mappings[i];
    m.robot_joint = j.getString("robot_joint", m.robot_joint);
    m.gain = j.getDouble("gain", m.gain, -100.0, 100.0);
    m.offset = j.getDouble("offset", m.offset, -10.0, 10.0);
    m.enabled = j.getBool("enabled", m.enabled);
    if (m.enabled && m.robot_joint.empty())
      throw ConfigError(j.path() + ".robot_joint: an enabled mapping needs a robot joint name");
  }
  return c;
}

}  // namespace diffusion_facilitator
