#include "diffusion_facilitator/core/policy/rest_pose.h"

#include <algorithm>
#include <cmath>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/pose/keypoint_formats.h"
#include "diffusion_facilitator/core/pose/pose_tracker.h"

namespace diffusion_facilitator {
namespace {

double wrapAngle(double a) { return std::remainder(a, 2.0 * M_PI); }  // into [-pi, pi]

double quantile(std::vector<double> v, double q) {
  const auto k =
      static_cast<std::size_t>(std::min<double>(static_cast<double>(v.size() - 1), q * static_cast<double>(v.size())));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

double median(std::vector<double> v) {
  const std::size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid), v.end());
  const double upper = v[mid];
  if (v.size() % 2 == 1) return upper;
  return 0.5 * (upper + *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid)));
}

bool usable(const Keypoint& k, double min_confidence) {
  return k.valid() && k.confidence >= min_confidence && std::isfinite(k.x) && std::isfinite(k.y) &&
         std::isfinite(k.confidence);
}

}  // namespace

bool RestPose::empty() const {
  return std::none_of(confidence.begin(), confidence.end(), [](double c) { return c > 0.0; });
}

Body25Pose RestPose::toPixels(const EquirectGeometry& frame, double seat_azimuth) const {
  Body25Pose pose{};
  for (std::size_t j = 0; j < pose.size(); ++j) {
    if (!(confidence[j] > 0.0)) continue;
    const Eigen::Vector2d px = frame.sphericalToPixel({wrapAngle(seat_azimuth + azimuth[j]), elevation[j]});
    pose[j] = Keypoint{px.x(), px.y(), confidence[j]};
  }
  return pose;
}

YAML::Node RestPose::toYaml() const {
  YAML::Node n(YAML::NodeType::Map);
  n["frames"] = frames;
  YAML::Node joints(YAML::NodeType::Map);
  const auto& names = formatInfo(KeypointFormat::kBody25).joint_names;
  for (std::size_t j = 0; j < confidence.size(); ++j) {
    if (!(confidence[j] > 0.0)) continue;
    YAML::Node v(YAML::NodeType::Sequence);
    v.push_back(azimuth[j]);
    v.push_back(elevation[j]);
    v.push_back(confidence[j]);
    v.push_back(reach[j]);
    v.SetStyle(YAML::EmitterStyle::Flow);
    joints[names[j]] = v;
  }
  n["joints"] = joints;  // name: [azimuth rad, elevation rad, confidence, reach rad]
  return n;
}

RestPose RestPose::fromYaml(const YAML::Node& node, const std::string& source) {
  if (!node || !node.IsMap() || !node["joints"] || !node["joints"].IsMap())
    throw FormatError(source + ": the rest pose ('rest_pose' with 'joints') is missing or malformed");
  RestPose r;
  try {
    r.frames = node["frames"] ? node["frames"].as<int>() : 0;
    for (const auto& entry : node["joints"]) {
      const std::string name = entry.first.as<std::string>();
      const int j = jointIndex(KeypointFormat::kBody25, name);
      if (j < 0) throw FormatError(source + ": rest pose joint '" + name + "' is not a BODY_25 joint");
      const auto v = entry.second.as<std::vector<double>>();
      if (v.size() != 4 || !std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2]) || !(v[2] > 0.0) ||
          !(v[3] > 0.0))
        throw FormatError(source + ": rest pose joint '" + name +
                          "' needs [azimuth, elevation, confidence, reach] with finite values, confidence > 0 and "
                          "reach > 0");
      r.azimuth[static_cast<std::size_t>(j)] = v[0];
      r.elevation[static_cast<std::size_t>(j)] = v[1];
      r.confidence[static_cast<std::size_t>(j)] = v[2];
      r.reach[static_cast<std::size_t>(j)] = v[3];
    }
  } catch (const YAML::Exception& e) {
    throw FormatError(source + ": the rest pose is malformed (" + e.what() + ")");
  }
  if (r.empty()) throw FormatError(source + ": the rest pose has no joints");
  return r;
}

RestPose estimateRestPose(const std::vector<Body25Pose>& poses, const EquirectGeometry& frame, double min_confidence) {
  // The seat: circular mean of the neck's direction (the person's centre where the neck is missing).
  double sum_sin = 0.0, sum_cos = 0.0;
  for (const Body25Pose& pose : poses) {
    double azimuth = 0.0;
    if (usable(pose[kNeck], min_confidence)) {
      azimuth = frame.pixelToSpherical(pose[kNeck].x, pose[kNeck].y).azimuth;
    } else {
      Body25Pose filtered{};
      for (std::size_t j = 0; j < pose.size(); ++j)
        if (usable(pose[j], min_confidence)) filtered[j] = pose[j];
      const auto centre = personCentre(frame, filtered);
      if (!centre) continue;
      azimuth = std::atan2(-centre->y(), centre->x());  // REP-103: y is left, azimuth grows to the right
    }
    sum_sin += std::sin(azimuth);
    sum_cos += std::cos(azimuth);
  }
  if (sum_sin == 0.0 && sum_cos == 0.0)
    throw InputError("rest pose: none of the " + std::to_string(poses.size()) + " poses has a usable keypoint");
  const double seat = std::atan2(sum_sin, sum_cos);

  RestPose rest;
  rest.frames = static_cast<int>(poses.size());
  for (std::size_t j = 0; j < rest.confidence.size(); ++j) {
    std::vector<double> az, el, conf;
    for (const Body25Pose& pose : poses) {
      const Keypoint& k = pose[j];
      if (!usable(k, min_confidence)) continue;
      const SphericalDirection d = frame.pixelToSpherical(k.x, k.y);
      az.push_back(wrapAngle(d.azimuth - seat));
      el.push_back(d.elevation);
      conf.push_back(k.confidence);
    }
    if (az.empty() || 2 * az.size() < poses.size()) continue;  // seen in fewer than half of the frames
    rest.azimuth[j] = median(az);
    rest.elevation[j] = median(el);
    rest.confidence[j] = median(conf);
    std::vector<double> distance;
    for (std::size_t i = 0; i < az.size(); ++i)
      distance.push_back(std::hypot(az[i] - rest.azimuth[j], el[i] - rest.elevation[j]));
    // Never zero: a joint that never moved in training may still move a little (1 mrad, about 0.3 px).
    rest.reach[j] = std::max(1e-3, quantile(distance, 0.98));
  }
  return rest;
}

}  // namespace diffusion_facilitator
