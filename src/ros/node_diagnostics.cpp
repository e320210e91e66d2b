#include "diffusion_facilitator/ros/node_diagnostics.h"

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/ros/latency_stats.h"

namespace diffusion_facilitator {

void SequenceGaps::observe(std::uint32_t seq) {
  ++seen_;
  // A restarted publisher (or a looped bag) starts again from a lower number: not a gap.
  if (started_ && seq > last_) missing_ += seq - last_ - 1;
  started_ = true;
  last_ = seq;
}

void RecentLatencies::add(double ms) {
  values_.push_back(ms);
  while (values_.size() > capacity_) values_.pop_front();
}

double RecentLatencies::p95() const {
  return summarizeLatencies(std::vector<double>(values_.begin(), values_.end())).p95;
}

void RecentLatencies::report(diagnostic_updater::DiagnosticStatusWrapper& status, const std::string& what) const {
  const LatencySummary s = summarizeLatencies(std::vector<double>(values_.begin(), values_.end()));
  status.addf(what + " median ms", "%.2f", s.median);
  status.addf(what + " p95 ms", "%.2f", s.p95);
  status.add(what + " over last", s.count);
}

NodeDiagnostics::NodeDiagnostics(ros::NodeHandle& nh, ros::NodeHandle& private_nh, const std::string& hardware_id)
    : updater_(nh, private_nh) {
  updater_.setHardwareID(hardware_id);
  const double period = private_nh.param("diagnostic_period", 1.0);
  if (!(period > 0.0)) throw ConfigError("parameter ~diagnostic_period must be positive");
  timer_ =
      nh.createWallTimer(ros::WallDuration(period), [this](const ros::WallTimerEvent&) { updater_.force_update(); });
}

diagnostic_updater::HeaderlessTopicDiagnostic& NodeDiagnostics::addRate(const std::string& name, double min_hz,
                                                                        double max_hz) {
  bounds_.push_back(min_hz);
  double* min = &bounds_.back();
  bounds_.push_back(max_hz);
  double* max = &bounds_.back();
  rates_.push_back(std::make_unique<diagnostic_updater::HeaderlessTopicDiagnostic>(
      name, updater_, diagnostic_updater::FrequencyStatusParam(min, max, 0.1, 10)));
  return *rates_.back();
}

void NodeDiagnostics::add(const std::string& name,
                          std::function<void(diagnostic_updater::DiagnosticStatusWrapper&)> task) {
  updater_.add(name, std::move(task));
}

}  // namespace diffusion_facilitator
