// Writes a session folder (core/session/session.h) to a rosbag as a standard ROS camera set-up would have
// recorded it: sensor_msgs/CompressedImage (JPEG, format "bgr8; jpeg compressed bgr8") on
// <camera>/image_raw/compressed, sensor_msgs/CameraInfo on <camera>/camera_info and the package's People
// message on a keypoints topic, all stamped start_time + i / fps with the same header per frame. Topics
// are global names (a leading '/'), as `rosbag record` writes them; with the default camera namespace
// (none) they are the ones the package's nodes use, so replay.launch plays the bag as it is.
#pragma once

#include <cstdint>
#include <string>

#include "diffusion_facilitator/core/session/session.h"

namespace diffusion_facilitator {

struct SessionBagOptions {
  std::string camera;                      // topic namespace of the camera (none: /image_raw/compressed)
  std::string frame_id = "camera";         // header.frame_id of every message
  std::string keypoints_topic = "people";  // estimator-like keypoints (People)
  std::string ground_truth_topic;          // if set and the session has ground truth: clean keypoints too
  double start_time = 1.0;                 // stamp of frame 0, seconds (ROS time 0 means "unset")
  bool images = true;                      // write the images when the session has them
  int jpeg_quality = 90;                   // when frames come from a video and must be encoded
  bool lz4 = false;                        // compress the bag's chunks
  bool overwrite = false;                  // replace an existing bag (kept until the new one is complete)
};

struct SessionBagSummary {
  std::int64_t frames = 0;
  std::int64_t images = 0;
  std::int64_t camera_infos = 0;
  std::int64_t keypoint_messages = 0;
  std::string image_topic, info_topic, keypoints_topic;  // as written, global
};

// Refuses (InputError, before writing anything) an existing bag_path unless options.overwrite, and a bag_path
// that is a folder, a device or lies inside the session folder (core/config/output_path.h). Writes
// bag_path + ".tmp" in the same folder and renames it to bag_path only after the bag is closed (indexed), so
// that a failure or a kill leaves an existing bag as it was. Throws FormatError when the bag cannot be written
// (a full disk included) or a frame cannot be read; the temporary is removed.
SessionBagSummary writeSessionBag(const Session& session, const std::string& bag_path,
                                  const SessionBagOptions& options);

}  // namespace diffusion_facilitator
