#include "diffusion_facilitator/core/policy/closed_loop_rollout.h"

#include <algorithm>
#include <cmath>

#include "diffusion_facilitator/core/config/config_node.h"
#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/policy/chunk_smoothing.h"
#include "diffusion_facilitator/core/pose/pose_tracker.h"

namespace diffusion_facilitator {
namespace {

constexpr double kDeg = M_PI / 180.0;

// The chunk in pixels of a W x H camera frame instead of the training frame's.
void rescale(PolicyPrediction& chunk, const ObservationSpec& spec, int width, int height) {
  if (width == spec.frame_width && height == spec.frame_height) return;
  chunk.dx *= static_cast<float>(static_cast<double>(width) / spec.frame_width);
  chunk.dy *= static_cast<float>(static_cast<double>(height) / spec.frame_height);
}

// What `remaining` (a chunk re-based to this frame) plans from the next frame on, re-based to it; nullopt
// when this frame's step was its last.
std::optional<PolicyPrediction> planFromNextFrame(const PolicyPrediction& remaining) {
  const Eigen::Index rows = remaining.dx.rows() - 1;
  if (rows < 1) return std::nullopt;
  PolicyPrediction plan;
  plan.joints = remaining.joints;
  plan.dx = remaining.dx.bottomRows(rows).rowwise() - remaining.dx.row(0);
  plan.dy = remaining.dy.bottomRows(rows).rowwise() - remaining.dy.row(0);
  return plan;
}

}  // namespace

std::string closedLoopUnsupportedReason(Conditioning conditioning) {
  if (conditioning != Conditioning::kRaw) return "";
  return "raw conditioning cannot close the loop: the policy would have to see the robot's generated pose in "
         "the camera frame, which needs the robot rendered into it; use a plotted or keypoints checkpoint, or "
         "facilitator_source observed";
}

ClosedLoopOptions ClosedLoopOptions::fromConfig(const ConfigNode& c) {
  c.rejectUnknownKeys({"self_radius_deg", "execute_steps", "samples", "combine", "smoothing_sigma_frames",
                       "rest_deadband_px", "head_rest_deadband_px", "rest_pull_time_s", "max_root_offset_deg",
                       "bone_min_ratio", "bone_max_ratio"});
  ClosedLoopOptions o;
  o.self_radius = c.getDouble("self_radius_deg", o.self_radius / kDeg, 0.0, 90.0) * kDeg;
  o.execute_steps = static_cast<int>(c.getInt("execute_steps", o.execute_steps, 0, 600));
  o.samples = static_cast<int>(c.getInt("samples", o.samples, 1, 256));
  o.combine = c.getEnum("combine", chunkCombinationNames(), o.combine);
  o.smoothing_sigma_frames = c.getDouble("smoothing_sigma_frames", o.smoothing_sigma_frames, 0.0, 30.0);
  o.rest_deadbands.body_px = c.getDouble("rest_deadband_px", o.rest_deadbands.body_px, 0.0, 1000.0);
  o.rest_deadbands.head_px = c.getDouble("head_rest_deadband_px", o.rest_deadbands.head_px, 0.0, 1000.0);
  o.bounds.rest_pull_time_s = c.getDouble("rest_pull_time_s", o.bounds.rest_pull_time_s, 0.0, 1e6);
  o.bounds.max_root_offset = c.getDouble("max_root_offset_deg", o.bounds.max_root_offset / kDeg, 1e-3, 90.0) * kDeg;
  o.bounds.bone_min_ratio = c.getDouble("bone_min_ratio", o.bounds.bone_min_ratio, 1e-3, 1.0);
  o.bounds.bone_max_ratio = c.getDouble("bone_max_ratio", o.bounds.bone_max_ratio, 1.0, 10.0);
  o.bounds.validate();
  return o;
}

ClosedLoopRollout::ClosedLoopRollout(FacilitatorPolicy& policy, RestPose rest, ClosedLoopOptions options,
                                     DecisionThread decisions)
    : policy_(policy),
      rest_(rest),
      options_(options),
      execute_steps_(options.execute_steps > 0 ? options.execute_steps : policy.spec().execute_steps),
      history_(policy.spec()),
      scheduler_([this](const PolicyObservation& observation) { return decide(observation); },
                 std::max(1, execute_steps_), decisions) {
  const std::string reason = closedLoopUnsupportedReason(policy.conditioning());
  if (!reason.empty()) throw ConfigError(reason);
  if (rest_.empty()) throw ConfigError("closed loop: the rest pose has no joints");
  if (execute_steps_ < 1 || execute_steps_ > policy.spec().horizon)
    throw ConfigError("closed loop: execute_steps must be in 1.." + std::to_string(policy.spec().horizon) + ", got " +
                      std::to_string(execute_steps_));
  if (!std::isfinite(options_.seat_azimuth)) throw ConfigError("closed loop: the seat azimuth is not finite");
  if (options_.samples < 1) throw ConfigError("closed loop: samples must be >= 1");
  options_.bounds.validate();
}

void ClosedLoopRollout::reset() {
  if (skeleton_) skeleton_->reset();
  history_.reset();
  scheduler_.reset();
  executing_.reset();
  const std::lock_guard<std::mutex> lock(plan_mutex_);
  plan_.reset();
}

std::optional<Person> ClosedLoopRollout::facilitator() const {
  if (!skeleton_) return std::nullopt;
  Person p;
  p.id = options_.facilitator_id;
  p.role = Role::kFacilitator;
  p.keypoints = skeleton_->pose();
  return p;
}

// Runs on the scheduler's thread: it touches only the policy, the (fixed) options and plan_ (under its mutex).
PolicyPrediction ClosedLoopRollout::decide(const PolicyObservation& observation) {
  const PeopleFrame& now = observation.current().people;
  std::vector<PolicyPrediction> samples;
  if (options_.samples <= 1)
    samples.push_back(policy_.predict(observation));
  else
    samples = policy_.predictSamples(observation, options_.samples);
  // In the camera's pixels, like the plan they are compared with.
  for (PolicyPrediction& chunk : samples) rescale(chunk, policy_.spec(), now.image_width, now.image_height);
  std::optional<PolicyPrediction> plan;
  if (options_.combine == ChunkCombination::kCoherent) {
    const std::lock_guard<std::mutex> lock(plan_mutex_);
    plan = plan_;
  }
  // Smoothed first, so the deadband judges the motion without the sampler's frame-to-frame noise; it looks
  // at the steps executed before the next decision.
  const PolicyPrediction smoothed =
      smoothChunk(combineChunks(samples, options_.combine, plan ? &*plan : nullptr), options_.smoothing_sigma_frames);
  return holdSmallMotion(smoothed, options_.rest_deadbands, execute_steps_);
}

PeopleFrame ClosedLoopRollout::compose(const PeopleFrame& camera, const Person& generated, int& dropped) const {
  const EquirectGeometry& g = skeleton_->frame();
  PeopleFrame out = camera;
  out.people.clear();
  out.people.push_back(generated);
  dropped = 0;
  for (Person p : camera.people) {
    Body25Pose usable{};
    for (std::size_t j = 0; j < usable.size(); ++j)
      if (p.keypoints[j].valid() && std::isfinite(p.keypoints[j].x) && std::isfinite(p.keypoints[j].y))
        usable[j] = p.keypoints[j];
    if (const auto centre = personCentre(g, usable)) {
      const double azimuth = std::atan2(-centre->y(), centre->x());
      if (std::abs(std::remainder(azimuth - options_.seat_azimuth, 2.0 * M_PI)) < options_.self_radius) {
        ++dropped;  // the robot itself (or the human whose seat it takes)
        continue;
      }
    }
    if (p.role == Role::kFacilitator) p.role = Role::kParticipant;
    out.people.push_back(p);
  }
  return out;
}

ClosedLoopStep ClosedLoopRollout::step(const PeopleFrame& camera, const std::optional<DiscussionMoment>& discussion) {
  if (camera.image_width <= 0 || camera.image_height <= 0)
    throw InputError("closed loop: people frame " + std::to_string(camera.frame_index) + " has no image size");
  if (!skeleton_ || skeleton_->frame().width() != camera.image_width ||
      skeleton_->frame().height() != camera.image_height) {
    skeleton_ = std::make_unique<GeneratedSkeleton>(rest_, EquirectGeometry(camera.image_width, camera.image_height),
                                                    options_.seat_azimuth, policy_.spec().fps, options_.bounds);
    history_.reset();
    scheduler_.reset();
    executing_.reset();
  }
  ClosedLoopStep out;
  out.facilitator = *facilitator();
  out.observation = compose(camera, out.facilitator, out.dropped);
  history_.push(ObservedFrame{cv::Mat(), out.observation});
  ScheduledStep scheduled = scheduler_.step([this, &discussion] {
    std::optional<PolicyPrediction> plan = executing_ ? planFromNextFrame(*executing_) : std::nullopt;
    const std::lock_guard<std::mutex> lock(plan_mutex_);
    plan_ = std::move(plan);
    PolicyObservation o = history_.observation();
    o.discussion = discussion;
    return o;
  });
  out.remaining = std::move(scheduled.remaining);
  out.decided = scheduled.decided;
  out.lag_frames = scheduled.lag_frames;
  out.decision_ms = scheduled.decision_ms;
  out.waited = scheduled.waited;
  executing_ = out.remaining;
  skeleton_->step(out.remaining.joints, out.remaining.dx.row(0).transpose(), out.remaining.dy.row(0).transpose());
  return out;
}

}  // namespace diffusion_facilitator
