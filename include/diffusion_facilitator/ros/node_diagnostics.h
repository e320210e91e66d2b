// A node's health on /diagnostics (diagnostic_updater; rqt_runtime_monitor and diagnostic_aggregator read
// it): the rates of its streams against what the pipeline needs, and the node's own status lines (latency,
// whether the facilitator or the robot's seat is in view, dropped frames). Published once a second of wall
// time (~diagnostic_period), so that it keeps coming while a bag's clock stands still.
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <diagnostic_updater/diagnostic_updater.h>
#include <diagnostic_updater/publisher.h>
#include <diagnostic_updater/update_functions.h>
#include <ros/ros.h>

namespace diffusion_facilitator {

// Frames missing from a stream, from the gaps in its header.seq (a publisher numbers its messages; a bag keeps
// the recorded numbers): a frame dropped by a full queue or a slow subscriber shows as a gap.
class SequenceGaps {
 public:
  void observe(std::uint32_t seq);
  std::uint64_t missing() const { return missing_; }
  std::uint64_t seen() const { return seen_; }

 private:
  bool started_ = false;
  std::uint32_t last_ = 0;
  std::uint64_t missing_ = 0;
  std::uint64_t seen_ = 0;
};

// The last `capacity` latencies of a stage, for its median and 95th percentile in a status.
class RecentLatencies {
 public:
  explicit RecentLatencies(std::size_t capacity = 100) : capacity_(capacity) {}
  void add(double ms);
  // Adds "<what> median ms", "<what> p95 ms" and the count to the status.
  void report(diagnostic_updater::DiagnosticStatusWrapper& status, const std::string& what) const;
  double p95() const;
  bool empty() const { return values_.empty(); }

 private:
  std::size_t capacity_;
  std::deque<double> values_;
};

class NodeDiagnostics {
 public:
  // hardware_id names what the node serves (the camera's source, the robot's name, "pipeline").
  NodeDiagnostics(ros::NodeHandle& nh, ros::NodeHandle& private_nh, const std::string& hardware_id);

  // A stream whose rate is reported as OK within [min_hz, max_hz] (10% tolerance), WARN outside; tick() per
  // message. The returned reference lives as long as this object.
  diagnostic_updater::HeaderlessTopicDiagnostic& addRate(const std::string& name, double min_hz, double max_hz);
  // A status of the node's own (latency, the facilitator in view, dropped frames).
  void add(const std::string& name, std::function<void(diagnostic_updater::DiagnosticStatusWrapper&)> task);
  // Publishes now (the timer does it once a period).
  void publish() { updater_.force_update(); }

 private:
  diagnostic_updater::Updater updater_;
  std::deque<double> bounds_;  // FrequencyStatusParam keeps pointers to its bounds
  std::vector<std::unique_ptr<diagnostic_updater::HeaderlessTopicDiagnostic>> rates_;
  ros::WallTimer timer_;
};

}  // namespace diffusion_facilitator
