// policy_node: the facilitator's next movements. Takes the observation its policy was trained on — the
// `people` message alone (plotted and keypoints conditioning) or `people` plus the frame with the same stamp
// (raw conditioning) — and publishes a FacilitatorAction on `facilitator_action` with the frame's header.
// Whose pose the movements start from (~facilitator_source):
//   observed   the facilitator the camera sees (a recorded session with its human facilitator);
//   generated  closed loop (closed_loop_rollout.h): the robot in the facilitator's seat; the policy drives a
//              generated facilitator, starting at the checkpoint's rest pose, and sees it in its next
//              observation in place of whoever the camera sees at the seat.
// A chunked policy decides every execute_steps frames, by default on a worker thread (chunk_scheduler.h):
// the frames in between, and those during a decision, execute the current chunk without waiting.
// Its own latency (people arrival to publish, ms) goes to `~latency_ms`; a median / 95th percentile summary,
// with the decisions' times, to the log. Diagnostics: actions per second, the latency, whether the
// facilitator whose pose is moved is in view (observed) or the robot's seat is clear of detections
// (generated), and people messages dropped (header.seq gaps, frames no longer cached, failed predictions).
#pragma once

#include <deque>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <diffusion_facilitator/People.h>
#include <ros/ros.h>
#include <sensor_msgs/CompressedImage.h>
#include <sensor_msgs/Image.h>

#include "diffusion_facilitator/core/policy/chunk_scheduler.h"
#include "diffusion_facilitator/core/policy/closed_loop_rollout.h"
#include "diffusion_facilitator/core/policy/facilitator_policy.h"
#include "diffusion_facilitator/core/policy/observation_history.h"
#include "diffusion_facilitator/ros/node_diagnostics.h"
#include "ros/image_topics.h"

namespace diffusion_facilitator {

class PolicyNode {
 public:
  // Parameters (private, read once):
  //   ~checkpoint       a checkpoint folder or "no_motion" (required).
  //   ~conditioning     raw | plotted | keypoints, for no_motion only (plotted).
  //   ~facilitator_source  observed | generated (observed). generated needs a trained plotted or keypoints
  //                     checkpoint with a rest pose.
  //   ~closed_loop_config  YAML with a closed_loop section (config/closed_loop.yaml); "" = built-in defaults.
  //   facilitator_seat_azimuth  (shared with pose_node and retarget_node, not private) radians at which the
  //                     camera sees the robot's (= the facilitator's) seat (0).
  //   ~image_transport  raw | compressed: how raw-conditioned policies read `image_raw` (raw; image_topics.h).
  //   ~expected_rate    Hz of the frames (29.97): the action rate the diagnostics hold the node to.
  //   ~step_period      seconds between predicted steps (1 / 29.97).
  //   ~image_cache      frames kept to match people by stamp (15).   ~report_period  s between log summaries (10).
  //   ~queue_size       subscriber queues (2: a slow policy predicts from the newest observation).
  //   ~execute_steps    steps of each predicted chunk executed before the next decision (the checkpoint's).
  //   ~decisions        worker | inline (worker): where a decision runs; inline makes the frame that is due
  //                     wait for it (the offline tools' way).
  // Throws diffusion_facilitator::Error when the policy cannot be loaded or cannot close the loop.
  PolicyNode(ros::NodeHandle& nh, ros::NodeHandle& private_nh);
  // With a given policy; `rest` is its rest pose for the generated mode (nullopt: observed only).
  PolicyNode(ros::NodeHandle& nh, ros::NodeHandle& private_nh, std::unique_ptr<FacilitatorPolicy> policy,
             std::optional<RestPose> rest = std::nullopt);

 private:
  void setUp(ros::NodeHandle& nh, ros::NodeHandle& private_nh, const std::function<RestPose()>& rest_pose);
  void onPeople(const PeopleConstPtr& msg);
  void onImage(const sensor_msgs::ImageConstPtr& msg);
  void onCompressed(const sensor_msgs::CompressedImageConstPtr& msg);
  void tryPending();
  void predictAndPublish(const People& people, const cv::Mat& image, const ros::WallTime& arrival);
  void noteDecision(bool decided, double ms, int lag_frames, bool waited);
  void report(const ros::WallTimerEvent& event);
  void status(diagnostic_updater::DiagnosticStatusWrapper& status);

  struct CachedImage {
    ros::Time stamp;
    sensor_msgs::ImageConstPtr raw;
    sensor_msgs::CompressedImageConstPtr compressed;
  };

  std::unique_ptr<FacilitatorPolicy> policy_;
  std::unique_ptr<ObservationHistory> history_;
  std::unique_ptr<ChunkScheduler> scheduler_;   // observed mode; the closed loop has its own
  std::unique_ptr<ClosedLoopRollout> rollout_;  // generated mode only
  ImageTransport transport_ = ImageTransport::kRaw;
  std::unique_ptr<NodeDiagnostics> diagnostics_;
  diagnostic_updater::HeaderlessTopicDiagnostic* actions_out_ = nullptr;
  SequenceGaps people_gaps_;
  RecentLatencies recent_ms_;
  std::uint64_t dropped_ = 0;
  std::uint64_t decided_ = 0;
  std::uint64_t facilitator_seen_ = 0;
  std::uint64_t seat_detections_ = 0;  // generated mode: frames with someone detected at the robot's seat
  double step_period_ = 1.0 / 29.97;
  std::size_t image_cache_ = 15;
  std::deque<CachedImage> images_;
  std::deque<std::pair<PeopleConstPtr, ros::WallTime>> pending_people_;
  std::vector<double> latencies_ms_;
  std::vector<double> decision_ms_;  // since the last report, with the frames each chunk was entered late
  std::vector<double> decision_lag_frames_;
  std::uint64_t waited_frames_ = 0;  // frames that waited for a decision (no chunk step left)
  ros::Subscriber people_sub_;
  ros::Subscriber image_sub_;
  ros::Publisher action_pub_;
  ros::Publisher latency_pub_;
  ros::WallTimer report_timer_;
};

}  // namespace diffusion_facilitator
