// latency_monitor: how long a frame takes from its appearance on the image topic to the joint_states
// message carrying its stamp. Both arrivals are timed on the wall clock here, so the figure is right for
// live cameras and for bag replays alike (a bag's stamps are its recording's, not now). Prints the median
// and the 95th percentile when done.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include <ros/ros.h>
#include <sensor_msgs/CompressedImage.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/JointState.h>

#include "diffusion_facilitator/ros/latency_stats.h"
#include "diffusion_facilitator/ros/node_diagnostics.h"

namespace diffusion_facilitator {

class LatencyMonitor {
 public:
  // Parameters (private): ~image_transport raw | compressed (compressed: cheap to receive; image_topics.h), ~warmup
  // frames left out at the start (10), ~count samples after which it stops (0 = no limit), ~idle_timeout seconds
  // without images after the first one that end the measurement (3), ~duration (0 = no limit), ~output CSV
  // path for the per-frame latencies ("" = none).
  LatencyMonitor(ros::NodeHandle& nh, ros::NodeHandle& private_nh);

  // True once the measurement has ended (then ros::shutdown() has been requested).
  bool finished() const { return finished_; }
  LatencySummary summary() const { return summarizeLatencies(latencies_ms_); }
  std::size_t framesSeen() const { return frames_seen_; }
  std::size_t framesWithoutJointStates() const;
  // Prints the summary to stdout (and writes ~output); returns the exit status (0 if any sample).
  int finish();

 private:
  void onFrame(const ros::Time& stamp);
  void onJointStates(const sensor_msgs::JointStateConstPtr& msg);
  void onTimer(const ros::WallTimerEvent& event);

  int warmup_ = 10;
  std::size_t count_ = 0;
  double idle_timeout_ = 3.0;
  double duration_ = 0.0;
  std::string output_;
  std::map<ros::Time, ros::WallTime> arrivals_;
  std::vector<double> latencies_ms_;
  std::vector<double> stamps_;
  std::size_t frames_seen_ = 0;
  std::size_t matched_ = 0;
  ros::WallTime start_;
  ros::WallTime last_frame_;
  bool finished_ = false;
  ros::Subscriber image_sub_;
  ros::Subscriber joint_sub_;
  ros::WallTimer timer_;
  std::unique_ptr<NodeDiagnostics> diagnostics_;  // frames seen and timed, the latency so far
};

}  // namespace diffusion_facilitator
