#include "diffusion_facilitator/core/evaluation/head_plan.h"

#include <cmath>
#include <optional>
#include <string>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/policy/facilitator_policy.h"
#include "diffusion_facilitator/core/policy/observation_history.h"
#include "diffusion_facilitator/core/pose/equirect_geometry.h"
#include "diffusion_facilitator/core/session/session.h"

namespace diffusion_facilitator {

namespace {

// The head pan of the facilitator of `frame`, moved by the last step of `plan` (or unmoved without one).
std::optional<double> plannedPan(const Person& facilitator, const PeopleFrame& frame, const PolicyPrediction* plan,
                                 const SkeletonGeometry& geometry) {
  Body25Pose pose = facilitator.keypoints;
  if (plan && plan->steps() > 0) {
    const int last = plan->steps() - 1;
    for (std::size_t c = 0; c < plan->joints.size(); ++c) {
      Keypoint& k = pose[static_cast<std::size_t>(plan->joints[c])];
      if (!k.valid()) continue;
      k.x += plan->dx(last, static_cast<Eigen::Index>(c));
      k.y += plan->dy(last, static_cast<Eigen::Index>(c));
    }
  }
  return headPanOf(pose, EquirectGeometry(frame.image_width, frame.image_height), geometry);
}

}  // namespace

std::string planHistoryName(PlanHistory history) {
  return history == PlanHistory::kHeldAtOnset ? "held_at_onset" : "live";
}

PlanHistory parsePlanHistory(const std::string& name, const std::string& what) {
  if (name == "live") return PlanHistory::kLive;
  if (name == "held_at_onset") return PlanHistory::kHeldAtOnset;
  throw ConfigError(what + " must be live or held_at_onset, got '" + name + "'");
}

std::vector<TurnHeadPlan> planHeadAtTurnOnsets(const Session& session, FacilitatorPolicy& policy,
                                               const SkeletonGeometry& geometry, int samples, double delay_s,
                                               PlanHistory own_history, const HeadContingencyOptions& options) {
  if (samples < 1)
    throw InputError("planHeadAtTurnOnsets needs at least one plan per turn, got " + std::to_string(samples));
  if (!(delay_s >= 0.0)) throw InputError("planHeadAtTurnOnsets: the delay must be 0 or more seconds");
  const ObservationSpec& spec = policy.spec();
  const int lookback = spec.lookbackFrames();
  const double fps = session.info().fps;
  std::vector<TurnHeadPlan> out;
  for (const TurnOnsetHead& turn : headAtTurnOnsets(session, geometry, options)) {
    const auto onset = static_cast<std::int64_t>(std::ceil((turn.start_s + delay_s) * fps));
    if (onset < lookback || onset >= session.frameCount()) continue;
    const PeopleFrame& now = session.keypoints(onset);
    // The pose the plan starts from: the human's now, or held since the turn's onset.
    const Person* facilitator =
        own_history == PlanHistory::kHeldAtOnset
            ? session.keypoints(static_cast<std::int64_t>(std::ceil(turn.start_s * fps))).facilitator()
            : now.facilitator();
    if (!facilitator || !now.facilitator()) continue;
    const std::optional<double> start_pan = plannedPan(*facilitator, now, nullptr, geometry);
    if (!start_pan) continue;

    ObservationHistory history(spec);
    for (std::int64_t i = onset - lookback; i <= onset; ++i)
      history.push(ObservedFrame{cv::Mat(), own_history == PlanHistory::kHeldAtOnset
                                                ? withFacilitator(session.keypoints(i), facilitator)
                                                : session.keypoints(i)});
    double sum = 0.0, decoy_sum = 0.0;
    int measured = 0;
    for (const PolicyPrediction& plan : policy.predictSamples(history.observation(), samples))
      if (const std::optional<double> pan = plannedPan(*facilitator, now, &plan, geometry)) {
        sum += headApproachDeg(*start_pan, *pan, turn.bearing);
        decoy_sum += meanHeadApproachDeg(*start_pan, *pan, turn.decoy_bearings);
        ++measured;
      }
    TurnHeadPlan p;
    p.turn = turn;
    p.planned_approach_deg = measured > 0 ? sum / measured : std::nan("");
    p.planned_decoy_deg = measured > 0 ? decoy_sum / measured : std::nan("");
    // The human's pose as many frames on as the plan's last step looks ahead.
    p.truth_approach_deg = p.truth_decoy_deg = std::nan("");
    const std::int64_t end = onset + spec.horizon;
    if (end < session.frameCount())
      if (const Person* later = session.keypoints(end).facilitator())
        if (const std::optional<double> pan = plannedPan(*later, session.keypoints(end), nullptr, geometry)) {
          p.truth_approach_deg = headApproachDeg(*start_pan, *pan, turn.bearing);
          p.truth_decoy_deg = meanHeadApproachDeg(*start_pan, *pan, turn.decoy_bearings);
        }
    out.push_back(p);
  }
  return out;
}

HeadPlanSummary summarizeHeadPlans(const std::vector<TurnHeadPlan>& plans, int resamples, std::uint64_t seed) {
  std::vector<double> planned, truth, planned_decoy, truth_decoy;
  std::vector<std::int64_t> ids;
  for (const TurnHeadPlan& p : plans) {
    planned.push_back(p.planned_approach_deg);
    truth.push_back(p.truth_approach_deg);
    planned_decoy.push_back(p.planned_decoy_deg);
    truth_decoy.push_back(p.truth_decoy_deg);
    ids.push_back(static_cast<std::int64_t>(ids.size()));
  }
  return {blockBootstrapMean(planned, ids, resamples, seed), blockBootstrapMean(truth, ids, resamples, seed),
          pairedBlockBootstrapDifference(planned, truth, ids, resamples, seed),
          pairedBlockBootstrapDifference(planned, planned_decoy, ids, resamples, seed),
          pairedBlockBootstrapDifference(truth, truth_decoy, ids, resamples, seed)};
}

PairedPlanDifference pairedPlanDifference(const std::vector<TurnHeadPlan>& a, const std::vector<TurnHeadPlan>& b,
                                          int resamples, std::uint64_t seed) {
  const auto same = [](const TurnHeadPlan& x, const TurnHeadPlan& y) {
    return x.turn.speaker == y.turn.speaker && std::abs(x.turn.start_s - y.turn.start_s) < 1e-6;
  };
  if (a.size() != b.size())
    throw InputError("the two policies' head plans are on different turns (" + std::to_string(a.size()) + " and " +
                     std::to_string(b.size()) + "): their histories differ, or the sessions do");
  std::vector<double> x, y, x_specific, y_specific;
  std::vector<std::int64_t> ids;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!same(a[i], b[i]))
      throw InputError("the two policies' head plans are on different turns (turn " + std::to_string(i) + ")");
    x.push_back(a[i].planned_approach_deg);
    y.push_back(b[i].planned_approach_deg);
    x_specific.push_back(a[i].planned_approach_deg - a[i].planned_decoy_deg);
    y_specific.push_back(b[i].planned_approach_deg - b[i].planned_decoy_deg);
    ids.push_back(static_cast<std::int64_t>(i));
  }
  return {pairedBlockBootstrapDifference(x, y, ids, resamples, seed),
          pairedBlockBootstrapDifference(x_specific, y_specific, ids, resamples, seed)};
}

}  // namespace diffusion_facilitator
