#include "diffusion_facilitator/core/observation/observation_spec.h"

#include <cmath>
#include <sstream>

#include "diffusion_facilitator/core/config/config_node.h"
#include "diffusion_facilitator/core/config/field_table.h"
#include "diffusion_facilitator/core/config/yaml_field.h"
#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/pose/keypoint_formats.h"

namespace diffusion_facilitator {
namespace {

std::string jointList(const std::vector<int>& joints) {
  std::ostringstream s;
  s << "[";
  for (std::size_t i = 0; i < joints.size(); ++i) s << (i ? ", " : "") << joints[i];
  s << "]";
  return s.str();
}

template <typename T>
T field(const YAML::Node& node, const char* key, const std::string& source) {
  return requiredField<T>(node, key, source, "observation spec field");
}

const EnumNames<Conditioning>& conditioningNames() {
  static const EnumNames<Conditioning> names = {
      {"raw", Conditioning::kRaw}, {"plotted", Conditioning::kPlotted}, {"keypoints", Conditioning::kKeypoints}};
  return names;
}

const EnumNames<DiscussionContext>& discussionContextNames() {
  static const EnumNames<DiscussionContext> names = {{"none", DiscussionContext::kNone},
                                                     {"oracle", DiscussionContext::kOracle}};
  return names;
}

}  // namespace

std::string discussionContextName(DiscussionContext context) { return enumName(discussionContextNames(), context); }

std::string conditioningName(Conditioning conditioning) { return enumName(conditioningNames(), conditioning); }

Conditioning parseConditioning(const std::string& name) {
  for (const auto& [n, c] : conditioningNames())
    if (n == name) return c;
  throw ConfigError("unknown conditioning '" + name + "': allowed values are raw, plotted, keypoints");
}

bool isImageConditioning(Conditioning conditioning) { return conditioning != Conditioning::kKeypoints; }

std::vector<int> defaultFacilitatorJoints() {
  return {kNose, kNeck, kRShoulder, kRElbow, kRWrist, kLShoulder, kLElbow, kLWrist, kREye, kLEye, kREar, kLEar};
}

PosePlotOptions ObservationSpec::plotOptions() const {
  PosePlotOptions p;
  p.size = image_size;
  p.limb_thickness = plot_limb_thickness;
  p.joint_radius = plot_joint_radius;
  p.min_confidence = min_confidence;
  return p;
}

const FieldTable<ObservationSpec>& ObservationSpec::configFields() {
  using S = ObservationSpec;
  static const auto table = FieldTable<S>()
                                .choice("conditioning", &S::conditioning, conditioningNames())
                                .custom(
                                    "joints",
                                    [](const ConfigNode& c, S& s) {
                                      if (!c.has("joints")) return;
                                      s.joints.clear();
                                      for (std::int64_t j : c.getIntList("joints", {}, 0, kBody25Count - 1))
                                        s.joints.push_back(static_cast<int>(j));
                                    },
                                    [](const S& s, YAML::Node& out) {
                                      out["joints"] = s.joints;
                                      out["joints"].SetStyle(YAML::EmitterStyle::Flow);
                                    })
                                .integer<int>("history", &S::history, 1, 64)
                                .integer<int>("history_stride", &S::history_stride, 1, 300)
                                .integer<int>("horizon", &S::horizon, 1, 600)
                                .integer<int>("execute_steps", &S::execute_steps, 1, 600)
                                .integer<int>("image_size", &S::image_size, 16, 1024)
                                .integer<int>("max_people", &S::max_people, 1, 64)
                                .choice("discussion_context", &S::discussion_context, discussionContextNames())
                                .number("min_confidence", &S::min_confidence, 0.0, 1.0)
                                .integer<int>("plot_limb_thickness", &S::plot_limb_thickness, 1, 32)
                                .integer<int>("plot_joint_radius", &S::plot_joint_radius, 0, 32);
  return table;
}

const std::vector<std::string>& ObservationSpec::configKeys() {
  static const std::vector<std::string> keys = configFields().keys();
  return keys;
}

ObservationSpec ObservationSpec::fromConfig(const ConfigNode& c) {
  ObservationSpec s;
  configFields().readFieldsInto(c, s);  // the section's other keys are its reader's (configKeys)
  s.validate();
  return s;
}

void ObservationSpec::validate() const {
  if (joints.empty()) throw ConfigError("observation spec: joints needs at least one BODY_25 index");
  for (int j : joints)
    if (j < 0 || j >= kBody25Count)
      throw ConfigError("observation spec: joint " + std::to_string(j) + " is not a BODY_25 index");
  if (history < 1) throw ConfigError("observation spec: history must be >= 1, got " + std::to_string(history));
  if (history_stride < 1) throw ConfigError("observation spec: history_stride must be >= 1");
  if (horizon < 1) throw ConfigError("observation spec: horizon must be >= 1, got " + std::to_string(horizon));
  if (execute_steps < 1 || execute_steps > horizon)
    throw ConfigError("observation spec: execute_steps must be in 1..horizon (" + std::to_string(horizon) + "), got " +
                      std::to_string(execute_steps));
  if (image_size < 16) throw ConfigError("observation spec: image_size must be >= 16");
  if (max_people < 1) throw ConfigError("observation spec: max_people must be >= 1");
  if (discussion_context != DiscussionContext::kNone && conditioning != Conditioning::kKeypoints)
    throw ConfigError("observation spec: discussion_context " + discussionContextName(discussion_context) +
                      " needs the keypoints conditioning, not " + conditioningName(conditioning));
  if (frame_width <= 0 || frame_height <= 0) throw ConfigError("observation spec: the frame size must be positive");
  if (!(fps > 0.0)) throw ConfigError("observation spec: fps must be positive");
}

YAML::Node ObservationSpec::toYaml() const {
  YAML::Node n;
  n["conditioning"] = conditioningName(conditioning);
  n["joints"] = joints;
  n["joints"].SetStyle(YAML::EmitterStyle::Flow);
  n["history"] = history;
  n["history_stride"] = history_stride;
  n["horizon"] = horizon;
  n["execute_steps"] = execute_steps;
  n["image_size"] = image_size;
  n["max_people"] = max_people;
  n["discussion_context"] = discussionContextName(discussion_context);
  n["frame_width"] = frame_width;
  n["frame_height"] = frame_height;
  n["fps"] = fps;
  n["min_confidence"] = min_confidence;
  n["plot_limb_thickness"] = plot_limb_thickness;
  n["plot_joint_radius"] = plot_joint_radius;
  return n;
}

ObservationSpec ObservationSpec::fromYaml(const YAML::Node& node, const std::string& source) {
  if (!node || !node.IsMap()) throw FormatError(source + ": the observation spec is missing");
  ObservationSpec s;
  try {
    s.conditioning = parseConditioning(field<std::string>(node, "conditioning", source));
  } catch (const ConfigError& e) {
    throw FormatError(source + ": " + e.what());
  }
  s.joints = field<std::vector<int>>(node, "joints", source);
  s.history = field<int>(node, "history", source);
  s.history_stride = field<int>(node, "history_stride", source);
  s.horizon = field<int>(node, "horizon", source);
  s.execute_steps = field<int>(node, "execute_steps", source);
  s.image_size = field<int>(node, "image_size", source);
  s.max_people = field<int>(node, "max_people", source);
  // Optional: datasets and checkpoints written before it was introduced observe no discussion context.
  if (node["discussion_context"]) {
    const std::string name = field<std::string>(node, "discussion_context", source);
    bool known = false;
    for (const auto& [n, c] : discussionContextNames())
      if (n == name) {
        s.discussion_context = c;
        known = true;
      }
    if (!known)
      throw FormatError(source + ": observation spec field discussion_context '" + name +
                        "': allowed values are none, oracle");
  }
  s.frame_width = field<int>(node, "frame_width", source);
  s.frame_height = field<int>(node, "frame_height", source);
  s.fps = field<double>(node, "fps", source);
  s.min_confidence = field<double>(node, "min_confidence", source);
  s.plot_limb_thickness = field<int>(node, "plot_limb_thickness", source);
  s.plot_joint_radius = field<int>(node, "plot_joint_radius", source);
  try {
    s.validate();
  } catch (const ConfigError& e) {
    throw FormatError(source + ": " + e.what());
  }
  return s;
}

void ObservationSpec::requireSame(const ObservationSpec& o, const std::string& this_name,
                                  const std::string& other_name) const {
  auto differ = [&](const std::string& key, const std::string& mine, const std::string& theirs) {
    if (mine == theirs) return;
    throw ConfigError(this_name + ": " + key + " " + mine + ", but " + other_name + ": " + key + " " + theirs +
                      " (observation specs must match; rebuild the dataset or retrain with the same settings)");
  };
  auto num = [](double v) {
    std::ostringstream s;
    s << v;
    return s.str();
  };
  differ("conditioning", conditioningName(conditioning), conditioningName(o.conditioning));
  differ("joints", jointList(joints), jointList(o.joints));
  differ("history", num(history), num(o.history));
  differ("history_stride", num(history_stride), num(o.history_stride));
  differ("horizon", num(horizon), num(o.horizon));
  if (isImageConditioning(conditioning)) differ("image_size", num(image_size), num(o.image_size));
  if (conditioning == Conditioning::kKeypoints) differ("max_people", num(max_people), num(o.max_people));
  differ("discussion_context", discussionContextName(discussion_context), discussionContextName(o.discussion_context));
  differ("frame size", num(frame_width) + "x" + num(frame_height), num(o.frame_width) + "x" + num(o.frame_height));
  if (std::abs(fps - o.fps) > 0.01) differ("fps", num(fps), num(o.fps));
  differ("min_confidence", num(min_confidence), num(o.min_confidence));
  if (conditioning == Conditioning::kPlotted) {
    differ("plot_limb_thickness", num(plot_limb_thickness), num(o.plot_limb_thickness));
    differ("plot_joint_radius", num(plot_joint_radius), num(o.plot_joint_radius));
  }
  // execute_steps is how a chunk is used, not what the network saw: a node may execute fewer steps.
}

}  // namespace diffusion_facilitator
