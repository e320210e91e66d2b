// capture_node: frames from a camera (a V4L2 device such as a Ricoh Theta Z1 streaming over USB), a video
// file or a folder of images, published as sensor_msgs/Image on `image_raw`, as a JPEG
// sensor_msgs/CompressedImage on `image_raw/compressed` and their sensor_msgs/CameraInfo (equirectangular;
// camera_info.h) on `camera_info`, all in the node's namespace (one camera namespace: push the node into
// one with ns=), stamped with the capture time. Diagnostics: the frame rate, frames the source failed to give.
#pragma once

#include <atomic>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <ros/ros.h>
#include <opencv2/videoio.hpp>

#include "diffusion_facilitator/ros/node_diagnostics.h"

namespace diffusion_facilitator {

class CaptureNode {
 public:
  // Parameters (private, read once):
  //   ~source       "/dev/video0" or a device number ("0"): V4L2 camera; a video file; or a folder of
  //                 images (.jpg/.jpeg/.png/.bmp, sorted by name). Required.
  //   ~rate         Hz for files and folders (default: the video's frame rate, else 29.97); a camera runs at
  //                 its own rate, ~rate only asks it for one.
  //   ~loop         restart a file or folder at its end (false: stop publishing there).
  //   ~frame_id     header.frame_id ("camera").
  //   ~width, ~height   size asked of a camera (1920 x 960, the Theta Z1's stitched stream).
  //   ~fourcc       pixel format asked of a camera ("" = the driver's choice, e.g. "H264", "MJPG").
  //   ~jpeg_quality 1..100 (90).  ~publish_raw, ~publish_compressed (both true).
  // Throws diffusion_facilitator::Error if the source cannot be opened or holds no images.
  CaptureNode(ros::NodeHandle& nh, ros::NodeHandle& private_nh);
  ~CaptureNode();

  std::size_t framesPublished() const { return published_; }

 private:
  enum class Kind { kDevice, kVideo, kFolder };
  void run();
  bool grab(cv::Mat& frame);  // false at the end of a file/folder (after loop handling)
  void publish(const cv::Mat& frame, const ros::Time& stamp);

  Kind kind_ = Kind::kFolder;
  std::string source_;
  std::vector<std::string> files_;
  std::size_t next_file_ = 0;
  cv::VideoCapture capture_;
  double rate_ = 29.97;
  bool loop_ = false;
  std::string frame_id_;
  int jpeg_quality_ = 90;
  bool publish_raw_ = true;
  bool publish_compressed_ = true;
  ros::Publisher raw_pub_;
  ros::Publisher compressed_pub_;
  ros::Publisher info_pub_;
  std::unique_ptr<NodeDiagnostics> diagnostics_;
  diagnostic_updater::HeaderlessTopicDiagnostic* frame_rate_ = nullptr;
  std::atomic<std::size_t> failed_{0};  // grabs that gave no usable frame
  std::atomic<bool> stop_{false};
  std::atomic<std::size_t> published_{0};
  std::uint32_t seq_ = 0;
  int consecutive_failures_ = 0;
  std::thread worker_;
};

}  // namespace diffusion_facilitator
