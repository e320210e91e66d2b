// The robot as the facilitator: the policy drives its own generated pose in closed loop. On a robot no
// human facilitator is in view, so the observation the policy was trained on (everyone, the facilitator
// included) is composed each frame from the camera's people and the robot's own generated skeleton:
//   1. detections whose centre lies within self_radius of the robot's seat are dropped (that is the robot,
//      or a human facilitator of a recording replayed "as the robot would have done"), and anyone else the
//      pose tracker called the facilitator becomes a participant;
//   2. the generated facilitator (generated_skeleton.h) is added at the seat, with role facilitator;
//   3. every execute_steps frames the policy decides a chunk from the history of such observations
//      (receding horizon, chunk_scheduler.h: inline, or on a worker thread); each frame the skeleton
//      executes the chunk's next step.
// Plotted and keypoints conditioning close the loop; raw conditioning would need the robot rendered into
// the camera frame and is refused. No ROS here: policy_node and the rollout_policy tool drive it.
#pragma once

#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "diffusion_facilitator/core/policy/chunk_combination.h"
#include "diffusion_facilitator/core/policy/chunk_scheduler.h"
#include "diffusion_facilitator/core/policy/facilitator_policy.h"
#include "diffusion_facilitator/core/policy/generated_skeleton.h"
#include "diffusion_facilitator/core/policy/observation_history.h"
#include "diffusion_facilitator/core/policy/rest_deadband.h"
#include "diffusion_facilitator/core/policy/rest_pose.h"

namespace diffusion_facilitator {

class ConfigNode;

struct ClosedLoopOptions {
  double seat_azimuth = 0.0;  // radians, camera convention: where the camera sees the robot's seat
  double self_radius = 0.35;  // radians (20 degrees): a detection centred this close to the seat is the robot
  int execute_steps = 0;      // steps of each chunk executed before the next decision; 0: the checkpoint's
  int samples = 4;            // chunks drawn per decision (one batch)
  ChunkCombination combine = ChunkCombination::kMean;  // how they become the executed chunk (chunk_combination.h)
  double smoothing_sigma_frames = 0.0;  // the executed chunk's temporal low-pass (chunk_smoothing.h); 0: none
  RestDeadbands rest_deadbands;         // a body part planned to move less than these holds still (rest_deadband.h)
  int facilitator_id = 0;               // person id of the generated facilitator
  SkeletonBounds bounds;

  // The `closed_loop:` keys (config/closed_loop.yaml): self_radius_deg, execute_steps, samples, combine,
  // smoothing_sigma_frames, rest_deadband_px (the body's), head_rest_deadband_px, rest_pull_time_s,
  // max_root_offset_deg, bone_min_ratio, bone_max_ratio. The seat azimuth and id are the caller's (one parameter
  // shared with the pose tracker and the retargeter). Throws ConfigError for an unknown key or a value out of range.
  static ClosedLoopOptions fromConfig(const ConfigNode& section);
};

// One frame of the closed loop.
struct ClosedLoopStep {
  PeopleFrame observation;     // what the policy saw: the camera's people without the robot, plus `facilitator`
  Person facilitator;          // the generated facilitator at this frame, before this frame's step
  PolicyPrediction remaining;  // the rest of the current chunk, cumulative from `facilitator` (pixels)
  bool decided = false;        // a new chunk was entered at this frame (inline: predicted at this frame)
  int lag_frames = 0;          // for a new chunk: frames since the observation it was decided from
  double decision_ms = 0.0;    // for a new chunk: how long its decision took
  bool waited = false;         // this frame waited for a decision (no step of a chunk was left)
  int dropped = 0;             // detections dropped as the robot itself
};

class ClosedLoopRollout {
 public:
  // `policy` must outlive the rollout; with DecisionThread::kWorker nothing else may call it meanwhile.
  // Throws ConfigError for raw conditioning, an empty rest pose or invalid options.
  ClosedLoopRollout(FacilitatorPolicy& policy, RestPose rest, ClosedLoopOptions options,
                    DecisionThread decisions = DecisionThread::kInline);

  // One camera frame (its people, possibly none). Throws InputError for a frame without a positive image
  // size; what the policy throws passes through (the frame stays in the history; the skeleton does not move). A change
  // of frame size starts the loop again from the rest pose.
  // `discussion`: the discussion at this frame, for a policy that observes a discussion context (a simulated
  // session's; discussion_context.h).
  ClosedLoopStep step(const PeopleFrame& camera, const std::optional<DiscussionMoment>& discussion = std::nullopt);
  // Back to the rest pose with an empty history.
  void reset();

  // The generated facilitator now (the pose the next step() starts from); nullopt before the first frame.
  std::optional<Person> facilitator() const;
  const ClosedLoopOptions& options() const { return options_; }
  int executeSteps() const { return execute_steps_; }
  DecisionThread decisions() const { return scheduler_.thread(); }

 private:
  PeopleFrame compose(const PeopleFrame& camera, const Person& generated, int& dropped) const;
  PolicyPrediction decide(const PolicyObservation& observation);

  FacilitatorPolicy& policy_;
  RestPose rest_;
  ClosedLoopOptions options_;
  int execute_steps_ = 1;
  std::unique_ptr<GeneratedSkeleton> skeleton_;  // made at the first frame, for its size
  ObservationHistory history_;
  // What the chunk being executed still plans, for the coherent combination: `executing_` is this frame's
  // remaining chunk (main thread only); `plan_` is the plan from the frame of the latest observation the
  // scheduler asked for, written then and copied by the decision made from it. A decision left running on
  // the worker by a reset may still read it when the next one is asked for, hence the mutex (what such a
  // stale decision returns is discarded).
  std::optional<PolicyPrediction> executing_;
  std::mutex plan_mutex_;
  std::optional<PolicyPrediction> plan_;
  ChunkScheduler scheduler_;  // last: its worker stops before the members its decisions use go
};

// Why the policy of `conditioning` cannot close the loop, or "" when it can.
std::string closedLoopUnsupportedReason(Conditioning conditioning);

}  // namespace diffusion_facilitator
