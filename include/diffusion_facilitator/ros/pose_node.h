// pose_node: runs the configured PoseEstimator on every frame of `image_raw` (or its JPEG
// `image_raw/compressed`) and publishes everyone's keypoints on `people` and the 128x128 plotted
// observation (core/pose/pose_plot.h) on `plotted`, both with the frame's header.
#pragma once

#include <memory>
#include <string>

#include <ros/ros.h>
#include <sensor_msgs/CompressedImage.h>
#include <sensor_msgs/Image.h>

#include "diffusion_facilitator/core/pose/pose_estimator.h"
#include "diffusion_facilitator/core/pose/pose_plot.h"

namespace diffusion_facilitator {

class PoseNode {
 public:
  // Parameters (private, read once):
  //   ~input_transport  "raw" (image_raw) or "compressed" (image_raw/compressed); default raw.
  //   ~config           YAML file of the pose configuration (optional; see config/pose_recorded.yaml).
  //   ~backend          overrides the configuration's `backend`.
  //   ~keypoints        shortcut for `recorded.source` (a session or OpenPose JSON folder).
  //   ~overrides        list of "key=value" strings applied to the configuration (like tools' --set).
  //   ~plot_size (128), ~publish_plotted (true), ~queue_size (2).
  //   ~expected_width, ~expected_height   frames of another size are skipped (0 = any size).
  //   ~require_equirect  skip frames whose width is not twice their height (true).
  // Throws diffusion_facilitator::Error when the estimator cannot be made.
  PoseNode(ros::NodeHandle& nh, ros::NodeHandle& private_nh);
  // For tests: a ready estimator instead of the factory's.
  PoseNode(ros::NodeHandle& nh, ros::NodeHandle& private_nh, std::unique_ptr<PoseEstimator> estimator);

 private:
  void readParams(ros::NodeHandle& private_nh);
  void advertise(ros::NodeHandle& nh);
  void onImage(const sensor_msgs::ImageConstPtr& msg);
  void onCompressed(const sensor_msgs::CompressedImageConstPtr& msg);
  void process(const cv::Mat& frame, const std_msgs::Header& header);

  std::unique_ptr<PoseEstimator> estimator_;
  std::string input_transport_;
  PosePlotOptions plot_options_;
  bool publish_plotted_ = true;
  int queue_size_ = 2;
  int expected_width_ = 0;
  int expected_height_ = 0;
  bool require_equirect_ = true;
  ros::Subscriber subscriber_;
  ros::Publisher people_pub_;
  ros::Publisher plotted_pub_;
};

}  // namespace diffusion_facilitator
