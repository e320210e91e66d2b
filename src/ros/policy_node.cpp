#include "ros/policy_node.h"

#include <algorithm>
#include <cmath>

#include <diffusion_facilitator/FacilitatorAction.h>
#include <std_msgs/Float32.h>

#include "diffusion_facilitator/core/config/config_node.h"
#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/learning/policy/diffusion_policy.h"
#include "diffusion_facilitator/learning/policy/policy_factory.h"
#include "diffusion_facilitator/ros/action_conversions.h"
#include "diffusion_facilitator/ros/image_codec.h"
#include "diffusion_facilitator/ros/latency_stats.h"
#include "diffusion_facilitator/ros/people_conversions.h"

namespace diffusion_facilitator {

PolicyNode::PolicyNode(ros::NodeHandle& nh, ros::NodeHandle& private_nh) {
  std::string checkpoint;
  if (!private_nh.getParam("checkpoint", checkpoint) || checkpoint.empty())
    throw ConfigError("parameter ~checkpoint is required: a checkpoint folder or 'no_motion'");
  const Conditioning conditioning = parseConditioning(private_nh.param<std::string>("conditioning", "plotted"));
  // ~inference: auto (the Eigen denoiser when the checkpoint allows it), eigen or libtorch.
  const std::string inference =
      checkInferenceName(private_nh.param<std::string>("inference", "auto"), "parameter ~inference");
  PolicyLoadOptions load;
  load.threads = private_nh.param("threads", 0);
  load.inference = inference;
  // ~guidance_scale: classifier-free guidance w instead of the checkpoint's (negative keeps it); see
  // PolicyLoadOptions::guidance_scale.
  load.guidance_scale = private_nh.param("guidance_scale", -1.0);
  // ~mean_scale: the factor on a model.mean_residual checkpoint's regressed mean (0..1; negative keeps 1); see
  // PolicyLoadOptions::mean_scale.
  load.mean_scale = private_nh.param("mean_scale", -1.0);
  // ~invitation_decision: a model.invitation_decision checkpoint's decision (drawn, shared, invite, wait); see
  // PolicyLoadOptions::invitation_decision.
  load.invitation_decision = private_nh.param<std::string>("invitation_decision", "drawn");
  policy_ = makeFacilitatorPolicy(checkpoint, load, conditioning);
  ROS_INFO("policy_node: checkpoint %s, %s conditioning, %zu joints, %s", checkpoint.c_str(),
           conditioningName(policy_->conditioning()).c_str(), policy_->joints().size(), policy_->name().c_str());
  setUp(nh, private_nh, [&] { return restPoseOf(checkpoint); });
}

PolicyNode::PolicyNode(ros::NodeHandle& nh, ros::NodeHandle& private_nh, std::unique_ptr<FacilitatorPolicy> policy,
                       std::optional<RestPose> rest)
    : policy_(std::move(policy)) {
  if (!policy_) throw ConfigError("PolicyNode needs a policy");
  setUp(nh, private_nh, [&] {
    if (!rest) throw ConfigError("facilitator_source generated needs a rest pose for the given policy");
    return *rest;
  });
}

void PolicyNode::setUp(ros::NodeHandle& nh, ros::NodeHandle& private_nh, const std::function<RestPose()>& rest_pose) {
  if (policy_->spec().discussion_context != DiscussionContext::kNone)
    throw ConfigError("this policy observes the discussion context " +
                      discussionContextName(policy_->spec().discussion_context) +
                      ", which only a simulated session's timeline gives (an offline experiment's upper bound); "
                      "serve a policy trained with dataset.discussion_context none");
  transport_ = imageTransportParam(private_nh, ImageTransport::kRaw);
  const double expected_rate = private_nh.param("expected_rate", 29.97);
  if (!(expected_rate > 0.0)) throw ConfigError("parameter ~expected_rate must be positive");
  step_period_ = private_nh.param("step_period", 1.0 / 29.97);
  if (!(step_period_ > 0.0)) throw ConfigError("parameter ~step_period must be positive");
  image_cache_ = static_cast<std::size_t>(std::max(1, private_nh.param("image_cache", 15)));
  history_ = std::make_unique<ObservationHistory>(policy_->spec());
  const int execute_steps = private_nh.param("execute_steps", policy_->spec().execute_steps);
  if (execute_steps < 1 || execute_steps > policy_->spec().horizon)
    throw ConfigError("parameter ~execute_steps must be in 1.." + std::to_string(policy_->spec().horizon) + ", got " +
                      std::to_string(execute_steps));
  const DecisionThread decisions =
      parseDecisionThread(private_nh.param<std::string>("decisions", "worker"), "parameter ~decisions");
  const std::string source = private_nh.param<std::string>("facilitator_source", "observed");
  if (source == "generated") {
    const std::string file = private_nh.param<std::string>("closed_loop_config", "");
    const ConfigNode config = file.empty() ? ConfigNode() : ConfigNode::loadFile(file);
    ClosedLoopOptions options =
        ClosedLoopOptions::fromConfig(config.has("closed_loop") ? config.child("closed_loop") : config);
    options.seat_azimuth = nh.param("facilitator_seat_azimuth", 0.0);
    if (private_nh.hasParam("execute_steps")) options.execute_steps = execute_steps;
    rollout_ = std::make_unique<ClosedLoopRollout>(*policy_, rest_pose(), options, decisions);
    ROS_INFO("policy_node: closed loop, the robot's generated facilitator at azimuth %.1f deg, %d steps per decision",
             options.seat_azimuth * 180.0 / M_PI, rollout_->executeSteps());
  } else if (source == "observed") {
    scheduler_ = std::make_unique<ChunkScheduler>(
        [this](const PolicyObservation& observation) { return policy_->predict(observation); }, execute_steps,
        decisions);
  } else {
    throw ConfigError("parameter ~facilitator_source must be observed or generated, got '" + source + "'");
  }
  ROS_INFO("policy_node: decisions %s", decisionThreadName(decisions).c_str());
  const double report_period = private_nh.param("report_period", 10.0);
  // Small by default: a slow policy should predict from the newest observation, not work through a
  // backlog; replays that must process every frame raise it.
  const int queue_size = std::max(1, private_nh.param("queue_size", 2));

  action_pub_ = nh.advertise<FacilitatorAction>("facilitator_action", 10);
  latency_pub_ = private_nh.advertise<std_msgs::Float32>("latency_ms", 10);
  people_sub_ = nh.subscribe("people", queue_size, &PolicyNode::onPeople, this);
  if (policy_->conditioning() == Conditioning::kRaw) {
    ImageCallbacks callbacks;
    callbacks.raw = [this](const sensor_msgs::ImageConstPtr& m) { onImage(m); };
    callbacks.compressed = [this](const sensor_msgs::CompressedImageConstPtr& m) { onCompressed(m); };
    image_sub_ = subscribeImage(nh, "image_raw", transport_, queue_size, callbacks);
  }
  diagnostics_ = std::make_unique<NodeDiagnostics>(nh, private_nh, policy_->name());
  actions_out_ = &diagnostics_->addRate("actions out", 0.95 * expected_rate, 1.05 * expected_rate);
  diagnostics_->add("policy", [this](diagnostic_updater::DiagnosticStatusWrapper& st) { status(st); });
  if (report_period > 0.0)
    report_timer_ = nh.createWallTimer(ros::WallDuration(report_period), &PolicyNode::report, this);
}

void PolicyNode::onImage(const sensor_msgs::ImageConstPtr& msg) {
  images_.push_back({msg->header.stamp, msg, nullptr});
  while (images_.size() > image_cache_) images_.pop_front();
  tryPending();
}

void PolicyNode::onCompressed(const sensor_msgs::CompressedImageConstPtr& msg) {
  images_.push_back({msg->header.stamp, nullptr, msg});
  while (images_.size() > image_cache_) images_.pop_front();
  tryPending();
}

void PolicyNode::onPeople(const PeopleConstPtr& msg) {
  const ros::WallTime arrival = ros::WallTime::now();
  people_gaps_.observe(msg->header.seq);
  if (policy_->conditioning() != Conditioning::kRaw) {  // plotted and keypoints need the people alone
    predictAndPublish(*msg, cv::Mat(), arrival);
    return;
  }
  pending_people_.emplace_back(msg, arrival);
  while (pending_people_.size() > image_cache_) {
    ROS_WARN_THROTTLE(5.0, "policy_node: no frame with the stamp of people message %u; dropped",
                      pending_people_.front().first->header.seq);
    ++dropped_;
    pending_people_.pop_front();
  }
  tryPending();
}

void PolicyNode::tryPending() {
  while (!pending_people_.empty()) {
    const auto [people, arrival] = pending_people_.front();
    const auto it = std::find_if(images_.begin(), images_.end(),
                                 [&](const CachedImage& c) { return c.stamp == people->header.stamp; });
    if (it == images_.end()) {
      // Frames arrive before the people computed from them; an older frame that is gone never will.
      if (!images_.empty() && images_.front().stamp > people->header.stamp) {
        ROS_WARN_THROTTLE(5.0, "policy_node: frame of people message %u no longer cached; dropped", people->header.seq);
        ++dropped_;
        pending_people_.pop_front();
        continue;
      }
      return;
    }
    cv::Mat image;
    try {
      // The observation is image_size square: a JPEG is decoded at the smallest DCT scale that keeps that
      // (1/4 of 1920x960 for 128), not whole; pose_node decodes the full frame.
      image = it->raw ? decodeImage(*it->raw)
                      : decodeCompressedImage(*it->compressed, jpegReductionFor(static_cast<int>(people->image_width),
                                                                                static_cast<int>(people->image_height),
                                                                                policy_->spec().image_size));
    } catch (const Error& e) {
      ROS_WARN_THROTTLE(2.0, "policy_node: frame skipped: %s", e.what());
      ++dropped_;
    }
    images_.erase(images_.begin(), it + 1);
    pending_people_.pop_front();
    if (!image.empty()) predictAndPublish(*people, image, arrival);
  }
}

void PolicyNode::predictAndPublish(const People& people_msg, const cv::Mat& image, const ros::WallTime& arrival) {
  try {
    ObservedFrame frame;
    frame.people = fromPeopleMsg(people_msg);
    frame.image = image;
    if (frame.people.image_width <= 0 || frame.people.image_height <= 0)
      throw InputError("people message has no image size");
    FacilitatorAction action;
    if (rollout_) {
      // Closed loop: the generated facilitator takes the seat in the observation and executes the chunk.
      if (frame.people.facilitator()) ++seat_detections_;
      const ClosedLoopStep step = rollout_->step(frame.people);
      noteDecision(step.decided, step.decision_ms, step.lag_frames, step.waited);
      action = toActionMsg(step.remaining, step.observation, people_msg.header, step_period_);
      action.source = "generated";
    } else {
      const PeopleFrame people = frame.people;
      if (people.facilitator()) ++facilitator_seen_;
      history_->push(std::move(frame));
      // Receding horizon: a decision every execute_steps frames; in between the rest of the chunk is sent.
      const ScheduledStep step = scheduler_->step([this] { return history_->observation(); });
      noteDecision(step.decided, step.decision_ms, step.lag_frames, step.waited);
      action = toActionMsg(step.remaining, people, people_msg.header, step_period_);
      action.source = "observed";
    }
    action_pub_.publish(action);
    actions_out_->tick();
    ++decided_;
    const double ms = (ros::WallTime::now() - arrival).toSec() * 1e3;
    latencies_ms_.push_back(ms);
    recent_ms_.add(ms);
    std_msgs::Float32 latency;
    latency.data = static_cast<float>(ms);
    latency_pub_.publish(latency);
  } catch (const Error& e) {
    ++dropped_;
    ROS_WARN_THROTTLE(2.0, "policy_node: frame %u skipped: %s", people_msg.header.seq, e.what());
  } catch (const std::exception& e) {
    ++dropped_;
    ROS_WARN_THROTTLE(2.0, "policy_node: frame %u skipped: policy failed: %s", people_msg.header.seq, e.what());
  }
}

void PolicyNode::noteDecision(bool decided, double ms, int lag_frames, bool waited) {
  if (waited) ++waited_frames_;
  if (!decided) return;
  decision_ms_.push_back(ms);
  decision_lag_frames_.push_back(lag_frames);
}

void PolicyNode::status(diagnostic_updater::DiagnosticStatusWrapper& st) {
  using diagnostic_msgs::DiagnosticStatus;
  const std::uint64_t dropped = dropped_ + people_gaps_.missing();
  if (decided_ == 0)
    st.summary(DiagnosticStatus::WARN, "no action published yet");
  else if (dropped > 0)
    st.summary(DiagnosticStatus::WARN, "frames dropped");
  else
    st.summary(DiagnosticStatus::OK,
               rollout_ ? "closed loop: driving the robot's generated facilitator" : "moving the observed facilitator");
  st.add("policy", policy_->name());
  st.add("facilitator source", rollout_ ? "generated" : "observed");
  st.add("actions published", decided_);
  if (rollout_) {
    // The robot sits in the seat: a detection there is the robot itself or someone standing in front of it.
    st.add("frames with someone detected at the robot's seat", seat_detections_);
  } else {
    st.addf("share with the facilitator in view", "%.3f",
            decided_ > 0 ? static_cast<double>(facilitator_seen_) / static_cast<double>(decided_) : 0.0);
  }
  st.add("people messages dropped before policy_node (header.seq gaps)", people_gaps_.missing());
  st.add("frames dropped here (no frame, bad frame, failed prediction)", dropped_);
  recent_ms_.report(st, "latency");
}

void PolicyNode::report(const ros::WallTimerEvent&) {
  if (latencies_ms_.empty()) return;
  const LatencySummary s = summarizeLatencies(latencies_ms_);
  ROS_INFO("policy_node: %zu predictions, latency median %.2f ms, p95 %.2f ms, max %.2f ms", s.count, s.median, s.p95,
           s.max);
  latencies_ms_.clear();
  if (decision_ms_.empty()) return;
  const LatencySummary d = summarizeLatencies(decision_ms_);
  const LatencySummary lag = summarizeLatencies(decision_lag_frames_);
  ROS_INFO(
      "policy_node: %zu decisions, median %.2f ms, p95 %.2f ms; chunks entered %.0f frames late (median, max %.0f); "
      "%llu frames waited for a decision",
      d.count, d.median, d.p95, lag.median, lag.max, static_cast<unsigned long long>(waited_frames_));
  decision_ms_.clear();
  decision_lag_frames_.clear();
  waited_frames_ = 0;
}

}  // namespace diffusion_facilitator
