#include "diffusion_facilitator/core/estimation/recorded_pose_estimator.h"

#include <cmath>
#include <filesystem>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/pose/frame_size.h"
#include "diffusion_facilitator/core/session/openpose_json.h"
#include "diffusion_facilitator/core/session/session.h"

namespace diffusion_facilitator {

RecordedPoseOptions RecordedPoseOptions::fromConfig(const ConfigNode& node) {
  node.rejectUnknownKeys(
      {"source", "format", "match", "fps", "start_stamp", "loop", "keypoint_width", "keypoint_height"});
  RecordedPoseOptions o;
  o.source = node.requireString("source");
  if (o.source.empty())
    throw ConfigError((node.path().empty() ? std::string("recorded") : node.path()) +
                      ".source: empty; give a session folder or a folder of OpenPose JSON (pose_node's ~keypoints)");
  o.format = parseKeypointFormat(node.getChoice("format", {"BODY_25", "COCO-18"}, "BODY_25"));
  o.match = node.getChoice("match", {"stamp", "order"}, o.match);
  o.fps = node.getDouble("fps", 0.0, 0.0, 1000.0);
  if (node.has("start_stamp")) o.start_stamp = node.getDouble("start_stamp", 0.0);
  o.loop = node.getBool("loop", false);
  o.keypoint_width = static_cast<int>(node.getInt("keypoint_width", 0, 0, 100000));
  o.keypoint_height = static_cast<int>(node.getInt("keypoint_height", 0, 0, 100000));
  return o;
}

RecordedPoseEstimator::RecordedPoseEstimator(const RecordedPoseOptions& options) : options_(options) {
  if (options_.match != "stamp" && options_.match != "order")
    throw ConfigError("recorded.match must be stamp or order, got '" + options_.match + "'");
  int width = kDefaultFrameWidth, height = kDefaultFrameHeight;
  if (std::filesystem::exists(std::filesystem::path(options_.source) / "session.yaml")) {
    const Session session = Session::open(options_.source);
    fps_ = session.info().fps;
    width = session.info().image_width;
    height = session.info().image_height;
    for (std::int64_t i = 0; i < session.frameCount(); ++i) frames_.push_back(session.keypoints(i));
  } else {
    frames_ = readOpenPoseJsonFolder(options_.source, options_.format);
  }
  if (frames_.empty()) throw FormatError(options_.source + ": no recorded keypoint frames");
  if (options_.fps > 0.0) fps_ = options_.fps;
  if (options_.keypoint_width > 0) width = options_.keypoint_width;
  if (options_.keypoint_height > 0) height = options_.keypoint_height;
  for (PeopleFrame& f : frames_) {
    if (f.image_width <= 0) f.image_width = width;
    if (f.image_height <= 0) f.image_height = height;
  }
}

long long RecordedPoseEstimator::indexFor(double stamp) const {
  long long index = calls_;
  if (options_.match == "stamp") index = std::llround((stamp - options_.start_stamp.value_or(stamp)) * fps_);
  const auto n = static_cast<long long>(frames_.size());
  if (options_.loop) return ((index % n) + n) % n;
  return (index < 0 || index >= n) ? -1 : index;
}

PeopleFrame RecordedPoseEstimator::estimate(const cv::Mat& frame, double stamp) {
  // No image (a keypoints-only replay) is fine: the recording's own pixel space is kept.
  if (!frame.empty() && frame.type() != CV_8UC3) throw InputError("pose estimator needs a BGR uint8 frame");
  if (!std::isfinite(stamp)) throw InputError("pose estimator: non-finite stamp");
  if (options_.match == "stamp" && !options_.start_stamp) options_.start_stamp = stamp;
  const long long index = indexFor(stamp);
  ++calls_;
  PeopleFrame out;
  out.stamp = stamp;
  out.frame_index = index;
  out.image_width = frame.empty() ? frames_.front().image_width : frame.cols;
  out.image_height = frame.empty() ? frames_.front().image_height : frame.rows;
  if (index < 0) return out;  // past the recording: nobody
  const PeopleFrame& rec = frames_[static_cast<std::size_t>(index)];
  if (frame.empty()) {
    out.image_width = rec.image_width;
    out.image_height = rec.image_height;
  }
  const double sx = static_cast<double>(out.image_width) / rec.image_width;
  const double sy = static_cast<double>(out.image_height) / rec.image_height;
  out.people = rec.people;
  for (Person& p : out.people)
    for (Keypoint& k : p.keypoints)
      if (k.valid()) {
        k.x *= sx;
        k.y *= sy;
      }
  return out;
}

}  // namespace diffusion_facilitator
