#include "ros/capture_node.h"

#include <algorithm>
#include <cctype>
#include <filesystem>

#include <sensor_msgs/CompressedImage.h>
#include <sensor_msgs/Image.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/pose/frame_size.h"
#include "diffusion_facilitator/ros/image_codec.h"
#include "ros/camera_info.h"

namespace diffusion_facilitator {
namespace {

namespace fs = std::filesystem;

bool isImageFile(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext == ".jpg" || ext == ".jpeg" || ext == ".png" || ext == ".bmp";
}

bool isDeviceNumber(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c); });
}

}  // namespace

CaptureNode::CaptureNode(ros::NodeHandle& nh, ros::NodeHandle& private_nh) {
  if (!private_nh.getParam("source", source_) || source_.empty())
    throw ConfigError(
        "parameter ~source is required: a V4L2 device (/dev/video0 or 0), a video file or an image folder");
  loop_ = private_nh.param("loop", false);
  frame_id_ = private_nh.param<std::string>("frame_id", "camera");
  jpeg_quality_ = private_nh.param("jpeg_quality", 90);
  if (jpeg_quality_ < 1 || jpeg_quality_ > 100)
    throw ConfigError("parameter ~jpeg_quality must be in 1..100, got " + std::to_string(jpeg_quality_));
  publish_raw_ = private_nh.param("publish_raw", true);
  publish_compressed_ = private_nh.param("publish_compressed", true);
  if (!publish_raw_ && !publish_compressed_) throw ConfigError("~publish_raw and ~publish_compressed are both false");
  const bool has_rate = private_nh.hasParam("rate");

  std::error_code ec;
  if (isDeviceNumber(source_) || source_.rfind("/dev/video", 0) == 0) {
    kind_ = Kind::kDevice;
    const bool opened = isDeviceNumber(source_) ? capture_.open(std::stoi(source_), cv::CAP_V4L2)
                                                : capture_.open(source_, cv::CAP_V4L2);
    if (!opened)
      throw FormatError("camera " + source_ + " cannot be opened through V4L2 (is it plugged in and live-streaming?)");
    const std::string fourcc = private_nh.param<std::string>("fourcc", "");
    if (fourcc.size() == 4)
      capture_.set(cv::CAP_PROP_FOURCC, cv::VideoWriter::fourcc(fourcc[0], fourcc[1], fourcc[2], fourcc[3]));
    capture_.set(cv::CAP_PROP_FRAME_WIDTH, private_nh.param("width", kDefaultFrameWidth));
    capture_.set(cv::CAP_PROP_FRAME_HEIGHT, private_nh.param("height", kDefaultFrameHeight));
    if (has_rate) capture_.set(cv::CAP_PROP_FPS, private_nh.param("rate", 29.97));
    rate_ = capture_.get(cv::CAP_PROP_FPS) > 0 ? capture_.get(cv::CAP_PROP_FPS) : 29.97;
  } else if (fs::is_directory(source_, ec)) {
    kind_ = Kind::kFolder;
    for (const auto& entry : fs::directory_iterator(source_))
      if (entry.is_regular_file() && isImageFile(entry.path())) files_.push_back(entry.path().string());
    std::sort(files_.begin(), files_.end());
    if (files_.empty()) throw FormatError(source_ + ": folder has no .jpg/.jpeg/.png/.bmp images");
  } else if (fs::is_regular_file(source_, ec)) {
    kind_ = Kind::kVideo;
    if (!capture_.open(source_)) throw FormatError(source_ + ": video file cannot be opened by OpenCV");
    if (capture_.get(cv::CAP_PROP_FPS) > 0) rate_ = capture_.get(cv::CAP_PROP_FPS);
  } else {
    throw FormatError(source_ + ": no such device, file or folder");
  }
  if (kind_ != Kind::kDevice) rate_ = private_nh.param("rate", rate_);
  if (!(rate_ > 0.0)) throw ConfigError("parameter ~rate must be positive, got " + std::to_string(rate_));

  if (publish_raw_) raw_pub_ = nh.advertise<sensor_msgs::Image>("image_raw", 2);
  if (publish_compressed_) compressed_pub_ = nh.advertise<sensor_msgs::CompressedImage>("image_raw/compressed", 2);
  info_pub_ = nh.advertise<sensor_msgs::CameraInfo>("camera_info", 2);
  diagnostics_ = std::make_unique<NodeDiagnostics>(nh, private_nh, source_);
  frame_rate_ = &diagnostics_->addRate("frames published", 0.8 * rate_, 1.2 * rate_);
  diagnostics_->add("source", [this](diagnostic_updater::DiagnosticStatusWrapper& status) {
    const std::size_t failed = failed_.load();
    if (failed > 0)
      status.summary(diagnostic_msgs::DiagnosticStatus::WARN, "the source failed to give some frames");
    else
      status.summary(diagnostic_msgs::DiagnosticStatus::OK, "every frame grabbed");
    status.add("source", source_);
    status.add("frames published", published_.load());
    status.add("frames dropped (unreadable or not given)", failed);
  });
  ROS_INFO("capture_node: %s %s at %.2f Hz%s",
           kind_ == Kind::kDevice  ? "camera"
           : kind_ == Kind::kVideo ? "video"
                                   : "folder",
           source_.c_str(), rate_, loop_ ? ", looping" : "");
  worker_ = std::thread(&CaptureNode::run, this);
}

CaptureNode::~CaptureNode() {
  stop_ = true;
  if (worker_.joinable()) worker_.join();
}

bool CaptureNode::grab(cv::Mat& frame) {
  frame.release();
  if (kind_ == Kind::kFolder) {
    if (next_file_ >= files_.size()) {
      if (!loop_) return false;
      next_file_ = 0;
    }
    const std::string& path = files_[next_file_++];
    frame = cv::imread(path, cv::IMREAD_COLOR);
    if (frame.empty()) {
      ++failed_;
      ROS_WARN_THROTTLE(5.0, "capture_node: %s is not a readable image; skipped", path.c_str());
    }
    return true;
  }
  if (!capture_.read(frame) || frame.empty()) {
    if (kind_ == Kind::kVideo) {
      if (!loop_) return false;
      capture_.set(cv::CAP_PROP_POS_FRAMES, 0);
      if (!capture_.read(frame)) frame.release();
    }
    if (frame.empty()) {
      ++failed_;
      ROS_WARN_THROTTLE(5.0, "capture_node: %s gave no frame; retrying", source_.c_str());
    }
  }
  return true;
}

void CaptureNode::publish(const cv::Mat& frame, const ros::Time& stamp) {
  cv::Mat bgr = frame;
  if (frame.type() == CV_8UC1)
    cv::cvtColor(frame, bgr, cv::COLOR_GRAY2BGR);
  else if (frame.type() == CV_8UC4)
    cv::cvtColor(frame, bgr, cv::COLOR_BGRA2BGR);
  if (bgr.type() != CV_8UC3) {
    ROS_WARN_THROTTLE(5.0, "capture_node: frame of OpenCV type %d is not 8-bit colour; skipped", frame.type());
    ++failed_;
    return;
  }
  std_msgs::Header header;
  header.stamp = stamp;
  header.frame_id = frame_id_;
  header.seq = seq_++;
  if (publish_raw_ && raw_pub_.getNumSubscribers() > 0) raw_pub_.publish(toImageMsg(bgr, header));
  if (publish_compressed_ && compressed_pub_.getNumSubscribers() > 0)
    compressed_pub_.publish(toCompressedMsg(bgr, header, jpeg_quality_));
  info_pub_.publish(equirectCameraInfo(bgr.cols, bgr.rows, header));
  ++published_;
  frame_rate_->tick();
}

void CaptureNode::run() {
  ros::WallRate pace(rate_);
  cv::Mat frame;
  while (!stop_ && ros::ok()) {
    const bool more = grab(frame);
    if (!more) {
      ROS_INFO("capture_node: end of %s after %zu frames", source_.c_str(), published_.load());
      return;
    }
    // Stamp at capture: for a camera this is when the driver handed the frame over.
    const ros::Time stamp = ros::Time::now();
    if (!frame.empty()) {
      consecutive_failures_ = 0;
      try {
        publish(frame, stamp);
      } catch (const std::exception& e) {
        ROS_WARN_THROTTLE(5.0, "capture_node: frame not published: %s", e.what());
      }
    } else if (kind_ == Kind::kDevice && ++consecutive_failures_ > 100) {
      ROS_ERROR_THROTTLE(5.0, "capture_node: camera %s has given no frame 100 times in a row", source_.c_str());
    }
    if (kind_ != Kind::kDevice) pace.sleep();  // a camera paces itself
  }
}

}  // namespace diffusion_facilitator
