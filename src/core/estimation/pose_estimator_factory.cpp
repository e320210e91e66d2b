#include "diffusion_facilitator/core/estimation/pose_estimator_factory.h"

#include <cmath>

#include "diffusion_facilitator/core/config/field_table.h"
#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/estimation/recorded_pose_estimator.h"
#include "diffusion_facilitator/core/pose/equirect_pose_estimator.h"
#include "diffusion_facilitator/core/pose/interval_pose_estimator.h"
#include "diffusion_facilitator/core/pose/movenet_detector.h"
#include "diffusion_facilitator/core/pose/openpose_detector.h"
#include "diffusion_facilitator/core/pose/posenet_detector.h"

namespace diffusion_facilitator {
namespace {

// The backend when the configuration names none.
constexpr char kDefaultPoseBackend[] = "movenet";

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

// The whole frame's default network input: 416 frame columns (people of 220-370 px in the frame become 48-80 px)
// between two 32-column wrap paddings, 128 rows of band (about 110 degrees of elevation).
MoveNetDetectorOptions wholeFrameInput() {
  MoveNetDetectorOptions o;
  o.input_width = 480;
  o.input_height = 128;
  return o;
}

// MoveNet's settings: the detector's, and how the frame reaches it (whole, or as the perspective views).
struct MoveNetSettings {
  enum class Layout { kEquirect, kViews };
  Layout layout = Layout::kEquirect;
  MoveNetDetectorOptions detector = wholeFrameInput();
  int wrap_pad = 32;
  double band_elevation = 0.0;
};

const EnumNames<MoveNetSettings::Layout>& moveNetLayoutNames() {
  static const EnumNames<MoveNetSettings::Layout> names = {{"equirect", MoveNetSettings::Layout::kEquirect},
                                                           {"views", MoveNetSettings::Layout::kViews}};
  return names;
}

const FieldTable<MoveNetSettings>& moveNetFields() {
  using S = MoveNetSettings;
  static const auto table =
      FieldTable<S>()
          .choice("layout", &S::layout, moveNetLayoutNames())
          .integer<int>(
              "input_width", [](S& s) -> int& { return s.detector.input_width; }, 32, 4096)
          .integer<int>(
              "input_height", [](S& s) -> int& { return s.detector.input_height; }, 32, 4096)
          .integer<int>("wrap_pad", &S::wrap_pad, 0, 1024)
          .angleDegrees("band_elevation_deg", &S::band_elevation, -89.0, 89.0)
          .number(
              "min_pose_score", [](S& s) -> double& { return s.detector.min_pose_score; }, 0.0, 1.0)
          .integer<int>(
              "max_poses", [](S& s) -> int& { return s.detector.decoder.max_poses; }, 1, 100)
          .number(
              "keypoint_threshold", [](S& s) -> double& { return s.detector.keypoint_threshold; }, 0.0, 1.0);
  return table;
}

const FieldTable<DetectionIntervalOptions>& detectionFields() {
  using D = DetectionIntervalOptions;
  static const auto table = FieldTable<D>()
                                .integer<int>("every_n_frames", &D::every_n_frames, 1, 100)
                                .integer<int>("flow_width", &D::flow_width, 64, 3840)
                                .integer<int>("flow_window", &D::window, 3, 63)
                                .integer<int>("flow_pyramid_levels", &D::pyramid_levels, 0, 6)
                                .number("flow_max_error", &D::max_error, 0.0, 255.0)
                                .number("flow_max_round_trip", &D::max_round_trip, 0.0, 100.0);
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
  std::vector<std::string> keys = {"backend",  "model_dir", "movenet",  "posenet",
                                   "openpose", "recorded",  "tracking", "detection"};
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
  const std::string backend =
      config.getChoice("backend", {"movenet", "posenet", "openpose", "recorded"}, kDefaultPoseBackend);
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
    if (!track) return estimator;
    return std::make_unique<TrackedPoseEstimator>(std::move(estimator), tracker_options);
  }
  const PanoramaPoseOptions panorama_options = panoramaOptionsFromConfig(config);
  const DetectionIntervalOptions interval = detectionFields().read(config.child("detection"));
  const std::string model_dir = resolve(config.getString("model_dir", ""), base_dir);
  std::unique_ptr<ImagePoseDetector> detector;
  bool whole_frame = false;
  EquirectPoseOptions equirect_options;
  if (backend == "movenet") {
    const MoveNetSettings s = moveNetFields().read(config.child("movenet"));
    detector = std::make_unique<MoveNetDetector>(defaultMoveNetFiles(model_dir), s.detector);
    whole_frame = s.layout == MoveNetSettings::Layout::kEquirect;
    equirect_options.wrap_pad = s.wrap_pad;
    equirect_options.band_elevation = s.band_elevation;
    equirect_options.min_pose_score = panorama_options.min_pose_score;
    equirect_options.min_keypoints = panorama_options.min_keypoints;
  } else if (backend == "posenet") {
    detector = std::make_unique<PoseNetDetector>(defaultPoseNetFiles(model_dir),
                                                 poseNetFields().read(config.child("posenet")));
  } else {
    OpenPoseDetectorOptions o = openPoseFields().read(config.child("openpose"));
    o.model_path = resolve(o.model_path, base_dir);
    o.config_path = resolve(o.config_path, base_dir);
    detector = std::make_unique<OpenPoseDetector>(o);
  }
  if (whole_frame)
    estimator = std::make_unique<EquirectPoseEstimator>(std::move(detector), equirect_options);
  else
    estimator = std::make_unique<PanoramaPoseEstimator>(std::move(detector), panorama_options);
  if (interval.every_n_frames > 1) estimator = std::make_unique<IntervalPoseEstimator>(std::move(estimator), interval);
  if (!track) return estimator;
  return std::make_unique<TrackedPoseEstimator>(std::move(estimator), tracker_options);
}

}  // namespace diffusion_facilitator
