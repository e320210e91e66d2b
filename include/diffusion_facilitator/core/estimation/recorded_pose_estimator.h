// The "recorded" pose backend: keypoints extracted offline (a folder of OpenPose JSON, or a session
// folder's keypoints/) served frame by frame, so the whole pipeline replays recorded sessions without a
// pose network. Frames are matched by stamp (index = round((stamp - start_stamp) * fps)) or by call order.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "diffusion_facilitator/core/config/config_node.h"
#include "diffusion_facilitator/core/pose/keypoint_formats.h"
#include "diffusion_facilitator/core/pose/pose_estimator.h"

namespace diffusion_facilitator {

struct RecordedPoseOptions {
  std::string source;                               // session folder (with session.yaml) or OpenPose JSON folder
  KeypointFormat format = KeypointFormat::kBody25;  // of an OpenPose JSON folder: BODY_25 or COCO-18
  std::string match = "stamp";                      // "stamp" or "order"
  double fps = 0.0;                                 // 0: the session's fps, else 29.97
  std::optional<double> start_stamp;                // stamp of frame 0; empty: the first stamp seen
  bool loop = false;                                // past the last frame: wrap around (true) or no people (false)
  int keypoint_width = 0;                           // pixel space of the JSON; 0: the session's, else 1920 x 960
  int keypoint_height = 0;

  // Reads the `recorded` section: source (required), format, match, fps, start_stamp, loop,
  // keypoint_width/height. Paths are used as given; the factory resolves them against the config's folder.
  static RecordedPoseOptions fromConfig(const ConfigNode& node);
};

class RecordedPoseEstimator : public PoseEstimator {
 public:
  // Throws FormatError if the source cannot be read or holds no frames, ConfigError for bad options.
  explicit RecordedPoseEstimator(const RecordedPoseOptions& options);

  // Keypoints are scaled from the recording's pixel space to the frame's size (an empty frame keeps the
  // recording's). Throws InputError for a frame that is not BGR uint8 or a non-finite stamp.
  PeopleFrame estimate(const cv::Mat& frame, double stamp) override;

  std::size_t frameCount() const { return frames_.size(); }
  // Index served for `stamp` (after the first call has fixed start_stamp), or -1 past the end.
  long long indexFor(double stamp) const;

 private:
  RecordedPoseOptions options_;
  std::vector<PeopleFrame> frames_;
  double fps_ = 29.97;
  long long calls_ = 0;
};

}  // namespace diffusion_facilitator
