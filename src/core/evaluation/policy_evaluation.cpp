#include "diffusion_facilitator/core/evaluation/policy_evaluation.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "diffusion_facilitator/core/dataset/discussion_timeline.h"
#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/evaluation/displacement_metrics.h"
#include "diffusion_facilitator/core/pose/keypoint.h"
#include "diffusion_facilitator/core/session/session.h"

namespace diffusion_facilitator {
namespace {

Chunk toChunk(const PolicyPrediction& p) { return {p.dx, p.dy}; }

std::string horizonName(const char* prefix, double seconds) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%s@%.1fs", prefix, seconds);
  return buf;
}

}  // namespace

int EvaluationResult::metricIndex(const std::string& name) const {
  for (std::size_t i = 0; i < metric_names.size(); ++i)
    if (metric_names[i] == name) return static_cast<int>(i);
  throw InputError("no metric named '" + name + "'");
}

EvaluationResult evaluatePolicies(const std::vector<FacilitatorPolicy*>& policies, const DatasetReader& dataset,
                                  const Session& session, const EvaluationOptions& options,
                                  const EvaluationProgress& progress) {
  const ObservationSpec& spec = dataset.spec();
  // The observations are replayed from the session frame by frame, so the dataset's frames must be one
  // session's; a dataset of several sessions serves training and the chunk baselines, not this.
  if (dataset.metadata().session_folders.size() != 1)
    throw InputError(dataset.path() + " holds " + std::to_string(dataset.metadata().session_folders.size()) +
                     " sessions; evaluate a dataset of one session (e.g. a held-out session's, built with "
                     "eval_fraction 1)");
  if (session.info().image_width != spec.frame_width || session.info().image_height != spec.frame_height)
    throw InputError("the session's frames are " + std::to_string(session.info().image_width) + "x" +
                     std::to_string(session.info().image_height) + " but the dataset was built from " +
                     std::to_string(spec.frame_width) + "x" + std::to_string(spec.frame_height));
  if (session.frameCount() < dataset.frames().count)
    throw InputError(session.folder() +
                     " has fewer frames than the dataset; is it the session the dataset was built from?");
  for (FacilitatorPolicy* p : policies) p->spec().requireSame(spec, "policy " + p->name(), "dataset " + dataset.path());
  if (options.samples < 1) throw ConfigError("evaluation.samples must be >= 1");

  if (options.facilitator_lag_frames < 0)
    throw ConfigError("evaluation.facilitator_lag_frames must be 0 or more, got " +
                      std::to_string(options.facilitator_lag_frames));
  std::vector<std::int64_t> segment_start;
  if (options.facilitator_lag_frames > 0) {
    if (isImageConditioning(spec.conditioning))
      throw ConfigError("evaluation.facilitator_lag_frames needs the keypoints conditioning, not " +
                        conditioningName(spec.conditioning) + " (an image has no facilitator slot to lag)");
    if (options.shuffled_observations)
      throw ConfigError("evaluation.facilitator_lag_frames and shuffled_observations are two controls; set one");
    segment_start = segmentStarts(dataset.frames());
  }

  std::vector<std::int64_t> samples = dataset.samples(options.split);
  if (samples.empty()) throw InputError(dataset.path() + ": the dataset has no sample in the evaluated split");
  if (options.max_samples > 0 && static_cast<std::int64_t>(samples.size()) > options.max_samples) {
    std::vector<std::int64_t> picked;
    for (std::int64_t k = 0; k < options.max_samples; ++k)
      picked.push_back(
          samples[static_cast<std::size_t>(k * static_cast<std::int64_t>(samples.size()) / options.max_samples)]);
    samples = picked;
  }

  EvaluationResult r;
  std::vector<int> horizon_steps;
  std::vector<double> horizon_seconds;
  for (double h : options.horizons_s) {
    const int steps = static_cast<int>(std::lround(h * spec.fps));
    if (steps < 1 || steps > spec.horizon) continue;
    horizon_steps.push_back(steps);
    horizon_seconds.push_back(h);
  }
  r.metric_names.push_back("next_frame");
  for (double h : horizon_seconds)
    for (const char* m : {"ade", "fde", "mean_ade", "mean_fde", "best_ade", "best_fde", "apd"})
      r.metric_names.push_back(horizonName(m, h));
  // Where each row's observation comes from: the row itself, or (the control) the row half the rows away,
  // which lies in another time block (the rows are in time order).
  std::vector<std::int64_t> observed = samples;
  if (options.shuffled_observations) {
    std::rotate(observed.begin(), observed.begin() + static_cast<std::ptrdiff_t>(samples.size() / 2), observed.end());
    const auto& block = dataset.frames().block;
    for (std::size_t i = 0; i < samples.size(); ++i)
      if (block[static_cast<std::size_t>(samples[i])] == block[static_cast<std::size_t>(observed[i])])
        throw InputError(dataset.path() +
                         ": the evaluated rows lie in one time block; shuffled observations need two or more");
  }
  for (FacilitatorPolicy* p : policies) {
    PolicyScores s;
    s.name = (options.shuffled_observations ? "shuffled:" : "") + p->name();
    s.network_calls = p->networkCallsPerDecision();
    s.metrics.assign(r.metric_names.size(), {});
    r.policies.push_back(std::move(s));
  }

  // The discussion context's oracle, for policies that observe it: the session's own timeline.
  const std::vector<DiscussionMoment> discussion = spec.discussion_context == DiscussionContext::kOracle
                                                       ? discussionMoments(session)
                                                       : std::vector<DiscussionMoment>();
  const Eigen::Index J = static_cast<Eigen::Index>(spec.joints.size());
  std::vector<float> values;
  std::vector<std::uint8_t> valid;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const std::int64_t t = samples[i];
    r.frames.push_back(t);
    r.blocks.push_back(dataset.frames().block[static_cast<std::size_t>(t)]);
    // The facilitator lag of this row (0 without it), shortened at its segment's start as in training.
    const std::int64_t lag =
        segment_start.empty()
            ? 0
            : std::min<std::int64_t>(options.facilitator_lag_frames, t - segment_start[static_cast<std::size_t>(t)]);
    // The target chunk straight from the track (dataset.read would also load the sample's images); lagged,
    // the chunk of t - lag over lag + H steps, whose last H steps run from the lagged pose to t + 1 .. t + H.
    dataset.frames().chunk(t - lag, spec.horizon + static_cast<int>(lag), values, valid);
    const std::size_t skip = static_cast<std::size_t>(lag) * spec.joints.size();
    values.erase(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(2 * skip));
    valid.erase(valid.begin(), valid.begin() + static_cast<std::ptrdiff_t>(skip));
    Chunk truth{Eigen::MatrixXf(spec.horizon, J), Eigen::MatrixXf(spec.horizon, J)};
    ChunkMask mask(spec.horizon, J);
    for (int st = 0; st < spec.horizon; ++st)
      for (Eigen::Index j = 0; j < J; ++j) {
        const std::size_t e = static_cast<std::size_t>(st * J + j);
        truth.dx(st, j) = values[2 * e];
        truth.dy(st, j) = values[2 * e + 1];
        mask(st, j) = valid[e];
      }
    // What a node would have seen: the real history (reaching before a held-out block is fine: it is
    // observation, not target), padded at the start of the session.
    PolicyObservation observation;
    const std::int64_t seen = observed[i];
    if (!discussion.empty()) observation.discussion = discussion[static_cast<std::size_t>(seen)];
    for (int k = 0; k < spec.history; ++k) {
      const std::int64_t f = std::max<std::int64_t>(0, seen - static_cast<std::int64_t>(k) * spec.history_stride);
      ObservedFrame frame;
      frame.people = session.keypoints(f);
      if (lag > 0) {
        const PeopleFrame then =
            session.keypoints(std::max(segment_start[static_cast<std::size_t>(t)], f - static_cast<std::int64_t>(lag)));
        frame.people = withFacilitator(std::move(frame.people), then.facilitator());
      }
      if (spec.conditioning == Conditioning::kRaw) frame.image = session.image(f);
      observation.frames.push_back(std::move(frame));
    }
    for (std::size_t pi = 0; pi < policies.size(); ++pi) {
      FacilitatorPolicy& policy = *policies[pi];
      PolicyScores& s = r.policies[pi];
      const auto start = std::chrono::steady_clock::now();
      const PolicyPrediction one = policy.predict(observation);
      s.ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
      std::vector<Chunk> k_samples;
      for (const PolicyPrediction& p : policy.predictSamples(observation, options.samples))
        k_samples.push_back(toChunk(p));
      const Chunk single = toChunk(one);
      const Chunk mean = meanChunk(k_samples);
      std::size_t m = 0;
      s.metrics[m++].push_back(nextFrameError(single, truth, mask));
      for (int steps : horizon_steps) {
        s.metrics[m++].push_back(averageDisplacementError(single, truth, mask, steps));
        s.metrics[m++].push_back(finalDisplacementError(single, truth, mask, steps));
        s.metrics[m++].push_back(averageDisplacementError(mean, truth, mask, steps));
        s.metrics[m++].push_back(finalDisplacementError(mean, truth, mask, steps));
        s.metrics[m++].push_back(bestOfKAde(k_samples, truth, mask, steps));
        s.metrics[m++].push_back(bestOfKFde(k_samples, truth, mask, steps));
        s.metrics[m++].push_back(averagePairwiseDistance(k_samples, steps));
      }
    }
    if (progress) progress(i + 1, samples.size());
  }
  return r;
}

}  // namespace diffusion_facilitator
