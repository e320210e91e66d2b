// pose_node: runs the configured PoseEstimator on every frame of `image_raw` (or its JPEG
// `image_raw/compressed`) and publishes everyone's keypoints on `people` and the 128x128 plotted
// observation (core/pose/pose_plot.h) on `plotted`, both with the frame's header, and, while someone
// watches it, the frame downscaled with everyone's skeleton and label drawn (core/pose/people_view.h) on
// `annotated_image`. Frames are read as image_transport names them (image_topics.h): remap `image_raw`.
// Diagnostics: frames in and people out per second, the stage times, the share of frames with a
// facilitator in view, and frames dropped (gaps in the frames' header.seq, and frames skipped as bad).
// With ~input people it runs no estimator: keypoints extracted earlier arrive as People messages on
// `recorded_people` (a bag's keypoints topic, remapped there) and are checked (core/pose/
// recorded_people_filter.h) and republished the same way, so the rest of the pipeline cannot tell.
#pragma once

#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include <ros/ros.h>
#include <sensor_msgs/CompressedImage.h>
#include <sensor_msgs/Image.h>

#include <diffusion_facilitator/People.h>

#include "diffusion_facilitator/core/pose/frame_size.h"
#include "diffusion_facilitator/core/pose/pose_estimator.h"
#include "diffusion_facilitator/core/pose/pose_plot.h"
#include "diffusion_facilitator/core/pose/recorded_people_filter.h"
#include "diffusion_facilitator/ros/node_diagnostics.h"
#include "ros/image_topics.h"

namespace diffusion_facilitator {

class PoseNode {
 public:
  // Parameters (private, read once):
  //   ~input            "image" (frames through the estimator; default) or "people" (recorded People).
  //   ~image_transport  "raw" (image_raw) or "compressed" (image_raw/compressed); default raw.
  //   ~annotated_width  width of `annotated_image` (480; its height is half of it).
  //   ~expected_rate    Hz of the frames (29.97): the rate the diagnostics hold the node to.
  //   ~config           YAML file of the pose configuration (optional; see config/pose_recorded.yaml).
  //   ~backend          overrides the configuration's `backend`.
  //   ~keypoints        shortcut for `recorded.source` (a session or OpenPose JSON folder).
  //   ~overrides        list of "key=value" strings applied to the configuration (like tools' --set).
  //   ~plot_size (128), ~publish_plotted (true), ~queue_size (2).
  //   ~report_period    s between log summaries of the stages' times (decode, pose, plot; 10; 0: none).
  //   ~expected_width, ~expected_height   frames of another size are skipped (0 = any size).
  //   ~require_equirect  skip frames whose width is not twice their height (true).
  //   ~default_width, ~default_height  input people: the pixel space of messages that carry none (1920x960).
  //   With input people, only the configuration's `tracking` section is read; it is off unless enabled.
  //   facilitator_seat_azimuth  (shared with policy_node and retarget_node, not private) radians: where the
  //                     facilitator (or the robot) sits; replaces tracking.facilitator.seat_azimuth_deg
  //                     unless the configuration names the facilitator by id.
  // Throws diffusion_facilitator::Error when the estimator cannot be made.
  PoseNode(ros::NodeHandle& nh, ros::NodeHandle& private_nh);
  // For tests: a ready estimator instead of the factory's.
  PoseNode(ros::NodeHandle& nh, ros::NodeHandle& private_nh, std::unique_ptr<PoseEstimator> estimator);

 private:
  void readParams(ros::NodeHandle& private_nh);
  void advertise(ros::NodeHandle& nh, ros::NodeHandle& private_nh);
  void onImage(const sensor_msgs::ImageConstPtr& msg);
  void onCompressed(const sensor_msgs::CompressedImageConstPtr& msg);
  void onPeople(const PeopleConstPtr& msg);
  void process(const cv::Mat& frame, const std_msgs::Header& header, std::chrono::steady_clock::time_point received);
  void publish(const PeopleFrame& people, const std_msgs::Header& header);
  void report(const ros::WallTimerEvent& event);
  void skipped(const std_msgs::Header& header, const std::string& why);
  void inViewStatus(diagnostic_updater::DiagnosticStatusWrapper& status);

  std::unique_ptr<PoseEstimator> estimator_;        // input image
  std::unique_ptr<RecordedPeopleFilter> recorded_;  // input people
  std::string input_;
  ImageTransport transport_ = ImageTransport::kRaw;
  int annotated_width_ = 480;
  double expected_rate_ = 29.97;
  PosePlotOptions plot_options_;
  bool publish_plotted_ = true;
  int queue_size_ = 2;
  int expected_width_ = 0;
  int expected_height_ = 0;
  bool require_equirect_ = true;
  int default_width_ = kDefaultFrameWidth;
  int default_height_ = kDefaultFrameHeight;
  ros::Subscriber subscriber_;
  ros::Publisher people_pub_;
  ros::Publisher plotted_pub_;
  ros::Publisher annotated_pub_;
  std::unique_ptr<NodeDiagnostics> diagnostics_;
  diagnostic_updater::HeaderlessTopicDiagnostic* frames_in_ = nullptr;
  diagnostic_updater::HeaderlessTopicDiagnostic* people_out_ = nullptr;
  SequenceGaps input_gaps_;
  std::uint64_t skipped_ = 0;
  std::uint64_t published_ = 0;
  std::uint64_t with_facilitator_ = 0;
  // Receipt to publication of each frame from the camera (decode, pose, plot); not "now - stamp": a bag's
  // stamps are the recording's.
  RecentLatencies frame_ms_;
  // Milliseconds per frame of each stage since the last report, for the end-to-end benchmark's breakdown.
  std::vector<double> decode_ms_, pose_ms_, plot_ms_;
  double report_period_ = 10.0;
  ros::WallTimer report_timer_;
};

}  // namespace diffusion_facilitator
