#include "diffusion_facilitator/core/estimation/pose_estimator_factory.h"

#include <cmath>

#include "diffusion_facilitator/core/config/field_table.h"
#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/estimation/recorded_pose_estimator.h"
#include "diffusion_facilitator/core/pose/openpose_detector.h"
#include "diffusion_facilitator/core/pose/posenet_detector.h"

namespace diffusion_facilitator {
namespace {

std::string resolve(const std::string& path, const std::string& base_dir) {
  if (path.empty() || path[0] == '/' || base_dir.empty()) return path;
  return base_dir + "/" + path;
}

}  // namespace

TrackedPoseEstimator::TrackedPoseEstimator(std::unique_ptr<PoseEstimator> inner, const PoseTrackerOptions& options)
    : inner_(std::move(inner)), tracker_(options) {}

PeopleFrame TrackedPoseEstimator::estimate(const cv::Mat& frame, double stamp) {
  return tracker_.update(inner_->estimate(frame, stamp));
}

namespace {

// The pose configuration's settings, each declared once (field_table.h). Angles are written in degrees.
const FieldTable<PanoramaViewOptions>& viewFields() {
  using V = PanoramaViewOptions;
  static const auto table = FieldTable<V>()
                                .integer<int>("count", &V::count, 1, 64)
                                .angleDegrees("horizontal_fov_deg", &V::horizontal_fov, 1.0, 179.0)
                                .angleDegrees("pitch_deg", &V::pitch, -89.0, 89.0)
                                .angleDegrees("yaw_offset_deg", &V::yaw_offset, -360.0, 360.0)
                                .integer<int>("width", &V::width, 0, 4096)
                                .integer<int>("height", &V::height, 0, 4096);
  return table;
}

const FieldTable<ViewMergeOptions>& mergeFields() {
  using M = ViewMergeOptions;
  static const auto table = FieldTable<M>()
                                .number("max_relative_distance", &M::max_relative_distance, 0.0, 10.0)
                                .angleDegrees("max_angle_deg", &M::max_angle, 0.0, 90.0)
                                .integer<int>("min_shared_keypoints", &M::min_shared_keypoints, 1, 25);
  return table;
}

// The panorama's keys sit at the root of the pose configuration, beside the backend's (poseRootKeys).
const FieldTable<PanoramaPoseOptions>& panoramaFields() {
  using P = PanoramaPoseOptions;
  static const auto table = FieldTable<P>()
                                .section("views", &P::views, viewFields())
                                .section("merge", &P::merge, mergeFields())
                                .number("min_pose_score", &P::min_pose_score, 0.0, 1.0)
                                .integer<int>("min_keypoints", &P::min_keypoints, 1, 25);
  return table;
}

const FieldTable<PoseNetDetectorOptions>& poseNetFields() {
  using O = PoseNetDetectorOptions;
  static const auto table =
      FieldTable<O>()
          .integer<int>("input_width", &O::input_width, 17, 4097)
          .integer<int>("input_height", &O::input_height, 17, 4097)
          .number(
              "part_score_threshold", [](O& o) -> double& { return o.decoder.part_score_threshold; }, 0.0, 1.0)
          .number(
              "nms_radius", [](O& o) -> double& { return o.decoder.nms_radius; }, 0.0, 1000.0)
          .number(
              "min_pose_score", [](O& o) -> double& { return o.decoder.min_pose_score; }, 0.0, 1.0)
          .integer<int>(
              "max_poses", [](O& o) -> int& { return o.decoder.max_poses; }, 1, 100)
          .number("keypoint_threshold", &O::keypoint_threshold, 0.0, 1.0);
  return table;
}

const EnumNames<KeypointFormat>& openPoseFormatNames() {
  static const EnumNames<KeypointFormat> names = {{"BODY_25", KeypointFormat::kBody25},
                                                  {"COCO-18", KeypointFormat::kCoco18}};
  return names;
}

// model and config are paths, resolved against the configuration's folder by makePoseEstimator.
const FieldTable<OpenPoseDetectorOptions>& openPoseFields() {
  using O = OpenPoseDetectorOptions;
  static const auto table =
      FieldTable<O>()
          .custom(
              "model", [](const ConfigNode& n, O& o) { o.model_path = n.requireString("model"); },
              [](const O& o, YAML::Node& out) { out["model"] = o.model_path; })
          .text("config", &O::config_path)
          .choice("format", &O::format, openPoseFormatNames())
          .integer<int>("input_width", &O::input_width, 8, 4096)
          .integer<int>("input_height", &O::input_height, 8, 4096)
          .number(
              "peak_threshold", [](O& o) -> double& { return o.decoder.peak_threshold; }, 0.0, 1.0)
          .number(
              "paf_threshold", [](O& o) -> double& { return o.decoder.paf_threshold; }, 0.0, 1.0)
          .integer<int>(
              "min_parts", [](O& o) -> int& { return o.decoder.min_parts; }, 1, 25);
  return table;
}

std::vector<std::string> poseRootKeys() {
  std::vector<std::string> keys = {"backend", "model_dir", "posenet", "openpose", "recorded", "tracking"};
  for (const std::string& key : panoramaFields().keys()) keys.push_back(key);
  return keys;
}

}  // namespace

PanoramaPoseOptions panoramaOptionsFromConfig(const ConfigNode& config) {
  PanoramaPoseOptions o;
  panoramaFields().readFieldsInto(config, o);  // the root's other keys are makePoseEstimator's
  return o;
}

std::unique_ptr<PoseEstimator> makePoseEstimator(const ConfigNode& config, const std::string& base_dir) {
  config.rejectUnknownKeys(poseRootKeys());
  const std::string backend = config.getChoice("backend", {"posenet", "openpose", "recorded"}, "posenet");
  // Settings first, so that a typo is reported before a model is loaded.
  const ConfigNode tracking = config.child("tracking");
  // Recorded keypoints arrive with their ids and roles (a session's), so they are not re-tracked by default.
  const bool track = tracking.getBool("enabled", backend != "recorded");
  const PoseTrackerOptions tracker_options = trackerOptionsFromConfig(tracking);
  std::unique_ptr<PoseEstimator> estimator;
  if (backend == "recorded") {
    RecordedPoseOptions options = RecordedPoseOptions::fromConfig(config.child("recorded"));
    options.source = resolve(options.source, base_dir);
    estimator = std::make_unique<RecordedPoseEstimator>(options);
  } else {
    const PanoramaPoseOptions panorama_options = panoramaOptionsFromConfig(config);
    std::unique_ptr<ImagePoseDetector> detector;
    if (backend == "posenet") {
      const PoseNetDetectorOptions o = poseNetFields().read(config.child("posenet"));
      detector = std::make_unique<PoseNetDetector>(
          defaultPoseNetFiles(resolve(config.getString("model_dir", ""), base_dir)), o);
    } else {
      OpenPoseDetectorOptions o = openPoseFields().read(config.child("openpose"));
      o.model_path = resolve(o.model_path, base_dir);
      o.config_path = resolve(o.config_path, base_dir);
      detector = std::make_unique<OpenPoseDetector>(o);
    }
    estimator = std::make_unique<PanoramaPoseEstimator>(std::move(detector), panorama_options);
  }
  if (!track) return estimator;
  return std::make_unique<TrackedPoseEstimator>(std::move(estimator), tracker_options);
}

}  // namespace diffusion_facilitator
