#include "ros/pose_node.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <vector>

#include <diffusion_facilitator/People.h>

#include "diffusion_facilitator/core/config/config_node.h"
#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/estimation/pose_estimator_factory.h"
#include "diffusion_facilitator/core/pose/frame_size.h"
#include "diffusion_facilitator/core/pose/people_view.h"
#include "diffusion_facilitator/ros/image_codec.h"
#include "diffusion_facilitator/ros/latency_stats.h"
#include "diffusion_facilitator/ros/people_conversions.h"

namespace diffusion_facilitator {
namespace {

double msSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

ConfigNode poseConfigFromParams(ros::NodeHandle& nh, ros::NodeHandle& private_nh) {
  const std::string file = private_nh.param<std::string>("config", "");
  ConfigNode config = file.empty() ? ConfigNode() : ConfigNode::loadFile(file);
  std::string backend, keypoints;
  const std::string prefix = config.has("pose") ? "pose." : "";
  if (private_nh.getParam("backend", backend) && !backend.empty()) config.set(prefix + "backend", backend);
  if (private_nh.getParam("keypoints", keypoints) && !keypoints.empty())
    config.set(prefix + "recorded.source", keypoints);
  std::vector<std::string> overrides;
  if (private_nh.getParam("overrides", overrides)) config.applyOverrides(overrides);
  // The robot's (= the facilitator's) seat, one parameter for pose_node, policy_node and retarget_node: it
  // replaces the pose configuration's seat azimuth unless that names the facilitator by track id.
  double seat_azimuth = 0.0;
  if (nh.getParam("facilitator_seat_azimuth", seat_azimuth)) {
    const ConfigNode pose = config.has("pose") ? config.child("pose") : config;
    if (pose.child("tracking").child("facilitator").has("id"))
      ROS_WARN("pose_node: facilitator_seat_azimuth ignored: the pose configuration names the facilitator by id");
    else
      config.set(prefix + "tracking.facilitator.seat_azimuth_deg", std::to_string(seat_azimuth * 180.0 / M_PI));
  }
  return config;
}

}  // namespace

PoseNode::PoseNode(ros::NodeHandle& nh, ros::NodeHandle& private_nh) {
  readParams(private_nh);
  const ConfigNode config = poseConfigFromParams(nh, private_nh);
  const ConfigNode pose = config.has("pose") ? config.child("pose") : config;
  if (input_ == "people") {
    RecordedPeopleOptions options = RecordedPeopleOptions::fromPoseConfig(pose);
    options.default_width = default_width_;
    options.default_height = default_height_;
    options.require_equirect = require_equirect_;
    recorded_ = std::make_unique<RecordedPeopleFilter>(options);
  } else {
    const std::string file = private_nh.param<std::string>("config", "");
    const std::string base_dir = file.empty() ? "" : std::filesystem::path(file).parent_path().string();
    estimator_ = makePoseEstimator(pose, base_dir);
  }
  advertise(nh, private_nh);
}

PoseNode::PoseNode(ros::NodeHandle& nh, ros::NodeHandle& private_nh, std::unique_ptr<PoseEstimator> estimator)
    : estimator_(std::move(estimator)) {
  if (!estimator_) throw ConfigError("PoseNode needs an estimator");
  readParams(private_nh);
  input_ = "image";
  advertise(nh, private_nh);
}

void PoseNode::readParams(ros::NodeHandle& private_nh) {
  input_ = private_nh.param<std::string>("input", "image");
  if (input_ != "image" && input_ != "people")
    throw ConfigError("parameter ~input must be image or people, got '" + input_ + "'");
  transport_ = imageTransportParam(private_nh, ImageTransport::kRaw);
  annotated_width_ = private_nh.param("annotated_width", 480);
  if (annotated_width_ < 16 || annotated_width_ > 7680)
    throw ConfigError("parameter ~annotated_width must be in 16..7680, got " + std::to_string(annotated_width_));
  expected_rate_ = private_nh.param("expected_rate", 29.97);
  if (!(expected_rate_ > 0.0)) throw ConfigError("parameter ~expected_rate must be positive");
  plot_options_.size = private_nh.param("plot_size", 128);
  if (plot_options_.size < 8 || plot_options_.size > 4096)
    throw ConfigError("parameter ~plot_size must be in 8..4096, got " + std::to_string(plot_options_.size));
  publish_plotted_ = private_nh.param("publish_plotted", true);
  queue_size_ = std::max(1, private_nh.param("queue_size", 2));
  expected_width_ = private_nh.param("expected_width", 0);
  expected_height_ = private_nh.param("expected_height", 0);
  require_equirect_ = private_nh.param("require_equirect", true);
  default_width_ = private_nh.param("default_width", kDefaultFrameWidth);
  default_height_ = private_nh.param("default_height", kDefaultFrameHeight);
  report_period_ = private_nh.param("report_period", 10.0);
}

void PoseNode::advertise(ros::NodeHandle& nh, ros::NodeHandle& private_nh) {
  people_pub_ = nh.advertise<People>("people", 10);
  if (publish_plotted_) plotted_pub_ = nh.advertise<sensor_msgs::Image>("plotted", 2);
  if (input_ != "people") annotated_pub_ = nh.advertise<sensor_msgs::Image>("annotated_image", 1);
  const std::string topic =
      input_ == "people" ? nh.resolveName("recorded_people") : imageTopic(nh, "image_raw", transport_);
  diagnostics_ = std::make_unique<NodeDiagnostics>(nh, private_nh, topic);
  frames_in_ = &diagnostics_->addRate(input_ == "people" ? "recorded people in" : "frames in", 0.95 * expected_rate_,
                                      1.05 * expected_rate_);
  people_out_ = &diagnostics_->addRate("people out", 0.95 * expected_rate_, 1.05 * expected_rate_);
  diagnostics_->add("facilitator in view",
                    [this](diagnostic_updater::DiagnosticStatusWrapper& st) { inViewStatus(st); });
  if (report_period_ > 0.0)
    report_timer_ = nh.createWallTimer(ros::WallDuration(report_period_), &PoseNode::report, this);
  // Subscribed last: as a nodelet, the manager's threads deliver frames as soon as the subscription exists,
  // while this constructor may still be running.
  if (input_ == "people") {
    subscriber_ = nh.subscribe("recorded_people", queue_size_, &PoseNode::onPeople, this);
  } else {
    ImageCallbacks callbacks;
    callbacks.raw = [this](const sensor_msgs::ImageConstPtr& m) { onImage(m); };
    callbacks.compressed = [this](const sensor_msgs::CompressedImageConstPtr& m) { onCompressed(m); };
    subscriber_ = subscribeImage(nh, "image_raw", transport_, queue_size_, callbacks);
  }
  ROS_INFO("pose_node: reading %s", subscriber_.getTopic().c_str());
}

void PoseNode::onImage(const sensor_msgs::ImageConstPtr& msg) {
  frames_in_->tick();
  input_gaps_.observe(msg->header.seq);
  cv::Mat frame;
  const auto start = std::chrono::steady_clock::now();
  try {
    frame = decodeImage(msg);  // a view of the message's pixels, no copy (bgr8)
  } catch (const Error& e) {
    skipped(msg->header, e.what());
    return;
  }
  if (report_period_ > 0.0) decode_ms_.push_back(msSince(start));
  process(frame, msg->header, start);
}

void PoseNode::onCompressed(const sensor_msgs::CompressedImageConstPtr& msg) {
  frames_in_->tick();
  input_gaps_.observe(msg->header.seq);
  cv::Mat frame;
  const auto start = std::chrono::steady_clock::now();
  try {
    frame = decodeCompressedImage(*msg);
  } catch (const Error& e) {
    skipped(msg->header, e.what());
    return;
  }
  if (report_period_ > 0.0) decode_ms_.push_back(msSince(start));
  process(frame, msg->header, start);
}

void PoseNode::process(const cv::Mat& frame, const std_msgs::Header& header,
                       std::chrono::steady_clock::time_point received) {
  if ((expected_width_ > 0 && frame.cols != expected_width_) ||
      (expected_height_ > 0 && frame.rows != expected_height_)) {
    skipped(header, "a frame of " + std::to_string(frame.cols) + "x" + std::to_string(frame.rows) + ", expected " +
                        std::to_string(expected_width_) + "x" + std::to_string(expected_height_));
    return;
  }
  if (require_equirect_ && std::abs(frame.cols - 2 * frame.rows) > 2) {
    skipped(header, "a frame of " + std::to_string(frame.cols) + "x" + std::to_string(frame.rows) +
                        ": an equirectangular frame is twice as wide as high");
    return;
  }
  try {
    const auto start = std::chrono::steady_clock::now();
    PeopleFrame people = estimator_->estimate(frame, header.stamp.toSec());
    if (report_period_ > 0.0) pose_ms_.push_back(msSince(start));
    people.image_width = frame.cols;
    people.image_height = frame.rows;
    publish(people, header);
    frame_ms_.add(msSince(received));  // receipt to publication: decode, pose, plot
    if (annotated_pub_.getNumSubscribers() > 0)
      annotated_pub_.publish(toImageMsg(annotatePeople(frame, people, annotated_width_), header));
  } catch (const Error& e) {
    skipped(header, e.what());
  } catch (const cv::Exception& e) {
    skipped(header, std::string("OpenCV: ") + e.what());
  }
}

void PoseNode::onPeople(const PeopleConstPtr& msg) {
  frames_in_->tick();
  input_gaps_.observe(msg->header.seq);
  try {
    const PeopleFrame people = recorded_->filter(fromPeopleMsg(*msg));
    const RecordedPeopleReport& r = recorded_->lastReport();
    if (r.default_size)
      ROS_WARN_ONCE("pose_node: recorded people without an image size: taken as %dx%d (~default_width/height)",
                    default_width_, default_height_);
    if (r.dropped_keypoints > 0 || r.dropped_people > 0)
      ROS_WARN_THROTTLE(
          5.0, "pose_node: frame %u: %d recorded keypoints outside the frame or not finite, %d people left with none",
          msg->header.seq, r.dropped_keypoints, r.dropped_people);
    if (r.demoted_facilitators > 0)
      ROS_WARN_THROTTLE(5.0, "pose_node: frame %u names %d facilitators; the first is kept", msg->header.seq,
                        r.demoted_facilitators + 1);
    if ((expected_width_ > 0 && people.image_width != expected_width_) ||
        (expected_height_ > 0 && people.image_height != expected_height_)) {
      ROS_WARN_THROTTLE(2.0, "pose_node: recorded people in a %dx%d frame skipped, expected %dx%d", people.image_width,
                        people.image_height, expected_width_, expected_height_);
      return;
    }
    publish(people, msg->header);
  } catch (const Error& e) {
    ROS_WARN_THROTTLE(2.0, "pose_node: recorded people of frame %u skipped: %s", msg->header.seq, e.what());
  } catch (const cv::Exception& e) {
    ROS_WARN_THROTTLE(2.0, "pose_node: recorded people of frame %u skipped: OpenCV: %s", msg->header.seq, e.what());
  }
}

void PoseNode::publish(const PeopleFrame& people, const std_msgs::Header& header) {
  people_pub_.publish(toPeopleMsg(people, header));
  people_out_->tick();
  ++published_;
  if (people.facilitator()) ++with_facilitator_;
  if (publish_plotted_ && plotted_pub_.getNumSubscribers() > 0) {
    const auto start = std::chrono::steady_clock::now();
    plotted_pub_.publish(toImageMsg(plotPeople(people, plot_options_), header));
    if (report_period_ > 0.0) plot_ms_.push_back(msSince(start));
  }
}

void PoseNode::skipped(const std_msgs::Header& header, const std::string& why) {
  ++skipped_;
  ROS_WARN_THROTTLE(2.0, "pose_node: frame %u skipped: %s", header.seq, why.c_str());
}

void PoseNode::inViewStatus(diagnostic_updater::DiagnosticStatusWrapper& status) {
  // Without a facilitator in view the observed policy holds its pose; in closed loop (the robot in the
  // facilitator's seat) nobody is expected there, and policy_node says so in its own status.
  const double share = published_ > 0 ? static_cast<double>(with_facilitator_) / published_ : 0.0;
  const std::uint64_t dropped = input_gaps_.missing() + skipped_;
  if (published_ == 0)
    status.summary(diagnostic_msgs::DiagnosticStatus::WARN, "no frame processed yet");
  else if (dropped > 0)
    status.summary(diagnostic_msgs::DiagnosticStatus::WARN, "frames dropped");
  else
    status.summary(diagnostic_msgs::DiagnosticStatus::OK, "every frame processed");
  status.add("frames processed", published_);
  status.addf("share with a facilitator in view", "%.3f", share);
  status.add("frames dropped before pose_node (header.seq gaps)", input_gaps_.missing());
  status.add("frames skipped (unreadable, wrong size, estimator error)", skipped_);
  frame_ms_.report(status, "frame");
}

void PoseNode::report(const ros::WallTimerEvent&) {
  if (decode_ms_.empty() && pose_ms_.empty()) return;
  const LatencySummary d = summarizeLatencies(decode_ms_), p = summarizeLatencies(pose_ms_),
                       q = summarizeLatencies(plot_ms_);
  ROS_INFO(
      "pose_node: %zu frames, decode median %.2f ms (p95 %.2f), pose median %.2f ms (p95 %.2f), plot median "
      "%.2f ms over %zu",
      std::max(d.count, p.count), d.median, d.p95, p.median, p.p95, q.median, q.count);
  decode_ms_.clear();
  pose_ms_.clear();
  plot_ms_.clear();
}

}  // namespace diffusion_facilitator
