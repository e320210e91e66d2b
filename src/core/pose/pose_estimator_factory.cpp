#include "diffusion_facilitator/core/pose/pose_estimator_factory.h"

#include <cmath>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/pose/openpose_detector.h"
#include "diffusion_facilitator/core/pose/posenet_detector.h"
#include "diffusion_facilitator/core/pose/recorded_pose_estimator.h"

namespace diffusion_facilitator {
namespace {

constexpr double kDeg = M_PI / 180.0;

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

PanoramaPoseOptions panoramaOptionsFromConfig(const ConfigNode& config) {
  PanoramaPoseOptions o;
  const ConfigNode views = config.child("views");
  views.rejectUnknownKeys({"count", "horizontal_fov_deg", "pitch_deg", "yaw_offset_deg", "width", "height"});
  o.views.count = static_cast<int>(views.getInt("count", o.views.count, 1, 64));
  o.views.horizontal_fov = views.getDouble("horizontal_fov_deg", o.views.horizontal_fov / kDeg, 1.0, 179.0) * kDeg;
  o.views.pitch = views.getDouble("pitch_deg", o.views.pitch / kDeg, -89.0, 89.0) * kDeg;
  o.views.yaw_offset = views.getDouble("yaw_offset_deg", 0.0, -360.0, 360.0) * kDeg;
  o.views.width = static_cast<int>(views.getInt("width", 0, 0, 4096));
  o.views.height = static_cast<int>(views.getInt("height", 0, 0, 4096));
  const ConfigNode merge = config.child("merge");
  merge.rejectUnknownKeys({"max_relative_distance", "max_angle_deg", "min_shared_keypoints"});
  o.merge.max_relative_distance = merge.getDouble("max_relative_distance", o.merge.max_relative_distance, 0.0, 10.0);
  o.merge.max_angle = merge.getDouble("max_angle_deg", o.merge.max_angle / kDeg, 0.0, 90.0) * kDeg;
  o.merge.min_shared_keypoints = static_cast<int>(merge.getInt("min_shared_keypoints", o.merge.min_shared_keypoints, 1, 25));
  o.min_pose_score = config.getDouble("min_pose_score", o.min_pose_score, 0.0, 1.0);
  o.min_keypoints = static_cast<int>(config.getInt("min_keypoints", o.min_keypoints, 1, 25));
  return o;
}

PoseTrackerOptions trackerOptionsFromConfig(const ConfigNode& t) {
  t.rejectUnknownKeys({"enabled", "max_match_angle_deg", "skeleton_weight", "max_gap_s", "facilitator"});
  PoseTrackerOptions o;
  o.max_match_angle = t.getDouble("max_match_angle_deg", o.max_match_angle / kDeg, 0.1, 180.0) * kDeg;
  o.skeleton_weight = t.getDouble("skeleton_weight", o.skeleton_weight, 0.0, 100.0);
  o.max_gap = t.getDouble("max_gap_s", o.max_gap, 0.0, 3600.0);
  const ConfigNode f = t.child("facilitator");
  f.rejectUnknownKeys({"seat_azimuth_deg", "id", "seat_tolerance_deg"});
  if (f.has("seat_azimuth_deg")) o.facilitator_azimuth = f.getDouble("seat_azimuth_deg", 0.0, -360.0, 360.0) * kDeg;
  if (f.has("id")) o.facilitator_id = static_cast<int>(f.getInt("id", 0, 0, 1 << 30));
  o.facilitator_azimuth_tolerance = f.getDouble("seat_tolerance_deg", o.facilitator_azimuth_tolerance / kDeg, 0.1, 180.0) * kDeg;
  if (o.facilitator_azimuth && o.facilitator_id)
    throw ConfigError(f.path() + ": set either seat_azimuth_deg or id for the facilitator, not both");
  return o;
}

std::unique_ptr<PoseEstimator> makePoseEstimator(const ConfigNode& config, const std::string& base_dir) {
  config.rejectUnknownKeys({"backend", "model_dir", "posenet", "openpose", "recorded", "views", "merge",
                            "min_pose_score", "min_keypoints", "tracking"});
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
      const ConfigNode p = config.child("posenet");
      p.rejectUnknownKeys({"input_width", "input_height", "part_score_threshold", "nms_radius", "min_pose_score",
                           "max_poses", "keypoint_threshold"});
      PoseNetDetectorOptions o;
      o.input_width = static_cast<int>(p.getInt("input_width", o.input_width, 17, 4097));
      o.input_height = static_cast<int>(p.getInt("input_height", o.input_height, 17, 4097));
      o.decoder.part_score_threshold = p.getDouble("part_score_threshold", o.decoder.part_score_threshold, 0.0, 1.0);
      o.decoder.nms_radius = p.getDouble("nms_radius", o.decoder.nms_radius, 0.0, 1000.0);
      o.decoder.min_pose_score = p.getDouble("min_pose_score", o.decoder.min_pose_score, 0.0, 1.0);
      o.decoder.max_poses = static_cast<int>(p.getInt("max_poses", o.decoder.max_poses, 1, 100));
      o.keypoint_threshold = p.getDouble("keypoint_threshold", o.keypoint_threshold, 0.0, 1.0);
      detector = std::make_unique<PoseNetDetector>(
          defaultPoseNetFiles(resolve(config.getString("model_dir", ""), base_dir)), o);
    } else {
      const ConfigNode p = config.child("openpose");
      p.rejectUnknownKeys({"model", "config", "format", "input_width", "input_height", "peak_threshold",
                           "paf_threshold", "min_parts"});
      OpenPoseDetectorOptions o;
      o.model_path = resolve(p.requireString("model"), base_dir);
      o.config_path = resolve(p.getString("config", ""), base_dir);
      o.format = parseKeypointFormat(p.getChoice("format", {"BODY_25", "COCO-18"}, "BODY_25"));
      o.input_width = static_cast<int>(p.getInt("input_width", o.input_width, 8, 4096));
      o.input_height = static_cast<int>(p.getInt("input_height", o.input_height, 8, 4096));
      o.decoder.peak_threshold = p.getDouble("peak_threshold", o.decoder.peak_threshold, 0.0, 1.0);
      o.decoder.paf_threshold = p.getDouble("paf_threshold", o.decoder.paf_threshold, 0.0, 1.0);
      o.decoder.min_parts = static_cast<int>(p.getInt("min_parts", o.decoder.min_parts, 1, 25));
      detector = std::make_unique<OpenPoseDetector>(o);
    }
    estimator = std::make_unique<PanoramaPoseEstimator>(std::move(detector), panorama_options);
  }
  if (!track) return estimator;
  return std::make_unique<TrackedPoseEstimator>(std::move(estimator), tracker_options);
}

}  // namespace diffusion_facilitator
