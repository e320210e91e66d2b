#include "ros/latency_monitor.h"

#include <cstdio>
#include <fstream>

#include "diffusion_facilitator/core/errors.h"
#include "ros/image_topics.h"

namespace diffusion_facilitator {

LatencyMonitor::LatencyMonitor(ros::NodeHandle& nh, ros::NodeHandle& private_nh) {
  const ImageTransport transport = imageTransportParam(private_nh, ImageTransport::kCompressed);
  warmup_ = std::max(0, private_nh.param("warmup", 10));
  count_ = static_cast<std::size_t>(std::max(0, private_nh.param("count", 0)));
  idle_timeout_ = private_nh.param("idle_timeout", 3.0);
  duration_ = private_nh.param("duration", 0.0);
  output_ = private_nh.param<std::string>("output", "");
  ImageCallbacks callbacks;
  callbacks.raw = [this](const sensor_msgs::ImageConstPtr& m) { onFrame(m->header.stamp); };
  callbacks.compressed = [this](const sensor_msgs::CompressedImageConstPtr& m) { onFrame(m->header.stamp); };
  image_sub_ = subscribeImage(nh, "image_raw", transport, 50, callbacks);
  joint_sub_ = nh.subscribe("joint_states", 50, &LatencyMonitor::onJointStates, this);
  start_ = ros::WallTime::now();
  timer_ = nh.createWallTimer(ros::WallDuration(0.2), &LatencyMonitor::onTimer, this);
  diagnostics_ = std::make_unique<NodeDiagnostics>(nh, private_nh, image_sub_.getTopic());
  diagnostics_->add("latency", [this](diagnostic_updater::DiagnosticStatusWrapper& st) {
    const LatencySummary s = summary();
    st.summary(diagnostic_msgs::DiagnosticStatus::OK, std::to_string(s.count) + " frames timed");
    st.add("frames seen", frames_seen_);
    st.add("frames without joint_states", framesWithoutJointStates());
    st.addf("latency median ms", "%.2f", s.median);
    st.addf("latency p95 ms", "%.2f", s.p95);
  });
  ROS_INFO("latency_monitor: timing %s -> %s", image_sub_.getTopic().c_str(), joint_sub_.getTopic().c_str());
}

void LatencyMonitor::onFrame(const ros::Time& stamp) {
  last_frame_ = ros::WallTime::now();
  ++frames_seen_;
  arrivals_[stamp] = last_frame_;
  while (arrivals_.size() > 1000) arrivals_.erase(arrivals_.begin());
}

void LatencyMonitor::onJointStates(const sensor_msgs::JointStateConstPtr& msg) {
  const ros::WallTime now = ros::WallTime::now();
  const auto it = arrivals_.find(msg->header.stamp);
  if (it == arrivals_.end()) return;  // a held pose (stamped now), or a frame seen before we started
  const double ms = (now - it->second).toSec() * 1e3;
  arrivals_.erase(arrivals_.begin(), std::next(it));
  if (++matched_ <= static_cast<std::size_t>(warmup_)) return;
  latencies_ms_.push_back(ms);
  stamps_.push_back(msg->header.stamp.toSec());
  if (count_ > 0 && latencies_ms_.size() >= count_) ros::shutdown();
}

void LatencyMonitor::onTimer(const ros::WallTimerEvent&) {
  const ros::WallTime now = ros::WallTime::now();
  const bool idle = frames_seen_ > 0 && (now - last_frame_).toSec() > idle_timeout_;
  const bool timed_out = duration_ > 0.0 && (now - start_).toSec() > duration_;
  if (idle || timed_out) ros::shutdown();
}

std::size_t LatencyMonitor::framesWithoutJointStates() const {
  return frames_seen_ > matched_ ? frames_seen_ - matched_ : 0;
}

int LatencyMonitor::finish() {
  finished_ = true;
  const LatencySummary s = summary();
  std::printf(
      "latency image -> joint_states: %zu frames (after %d warm-up), median %.2f ms, p95 %.2f ms, "
      "mean %.2f ms, max %.2f ms; %zu of %zu frames gave no joint_states\n",
      s.count, warmup_, s.median, s.p95, s.mean, s.max, framesWithoutJointStates(), frames_seen_);
  std::fflush(stdout);
  if (!output_.empty()) {
    std::ofstream out(output_);
    out << "stamp,latency_ms\n";
    for (std::size_t i = 0; i < latencies_ms_.size(); ++i)
      out << std::fixed << stamps_[i] << "," << latencies_ms_[i] << "\n";
    if (!out) std::fprintf(stderr, "latency_monitor: cannot write %s\n", output_.c_str());
  }
  return s.count > 0 ? 0 : 1;
}

}  // namespace diffusion_facilitator
