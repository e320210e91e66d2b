#include "diffusion_facilitator/core/dataset/facilitator_lag.h"

#include <algorithm>
#include <string>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/observation/discussion_context.h"
#include "diffusion_facilitator/core/observation/keypoint_features.h"

namespace diffusion_facilitator {

std::vector<int> lagFacilitator(DatasetBatch& batch, const DatasetFrames& frames,
                                const std::vector<std::int64_t>& segment_start, const ObservationSpec& spec,
                                const std::vector<int>& lags) {
  if (isImageConditioning(spec.conditioning))
    throw InputError("the facilitator lag needs the keypoints conditioning, not " +
                     conditioningName(spec.conditioning));
  if (lags.size() != batch.samples.size())
    throw InputError("the facilitator lag has " + std::to_string(lags.size()) + " lags for " +
                     std::to_string(batch.samples.size()) + " rows");
  const auto frame_dim = static_cast<std::size_t>(keypointFrameFeatureDim(spec));
  const auto row_features = static_cast<std::size_t>(observationFeatureDim(spec));  // the history, then any context
  const auto row_actions = static_cast<std::size_t>(spec.actionDim());
  const auto row_valid = row_actions / 2;
  std::vector<float> values;
  std::vector<std::uint8_t> mask;
  std::vector<int> applied(lags.size(), 0);
  for (std::size_t k = 0; k < lags.size(); ++k) {
    if (lags[k] < 0) throw InputError("the facilitator lag must be 0 or more frames, got " + std::to_string(lags[k]));
    const std::int64_t t = batch.samples[k];
    const std::int64_t start = segment_start[static_cast<std::size_t>(t)];
    const std::int64_t lag = std::min<std::int64_t>(lags[k], t - start);
    if (lag <= 0) continue;
    applied[k] = static_cast<int>(lag);
    const std::vector<std::int64_t> history = historyFrames(t, start, spec);
    for (std::size_t h = 0; h < history.size(); ++h) {
      const PeopleFrame then = frames.people(std::max(start, history[h] - lag));
      const std::vector<float> f =
          keypointFrameFeatures(withFacilitator(frames.people(history[h]), then.facilitator()), spec);
      std::copy(f.begin(), f.end(),
                batch.features.begin() + static_cast<std::ptrdiff_t>(k * row_features + h * frame_dim));
    }
    // The chunk of t - lag over lag + H steps; its last H steps run from the lagged pose to t + 1 .. t + H.
    frames.chunk(t - lag, spec.horizon + static_cast<int>(lag), values, mask);
    const auto skip = static_cast<std::size_t>(lag) * spec.joints.size();  // the first lag steps
    std::copy(values.begin() + static_cast<std::ptrdiff_t>(2 * skip), values.end(),
              batch.actions.begin() + static_cast<std::ptrdiff_t>(k * row_actions));
    std::copy(mask.begin() + static_cast<std::ptrdiff_t>(skip), mask.end(),
              batch.action_valid.begin() + static_cast<std::ptrdiff_t>(k * row_valid));
  }
  return applied;
}

std::vector<int> drawFacilitatorLags(std::size_t rows, double share, int max_frames, std::mt19937_64& rng) {
  std::vector<int> lags(rows, 0);
  for (int& lag : lags)
    if (std::uniform_real_distribution<double>(0.0, 1.0)(rng) < share)
      lag = std::uniform_int_distribution<int>(1, max_frames)(rng);
  return lags;
}

std::vector<float> laggedRowFlags(const std::vector<int>& applied) {
  std::vector<float> flags(applied.size());
  for (std::size_t k = 0; k < applied.size(); ++k) flags[k] = applied[k] > 0 ? 1.0f : 0.0f;
  return flags;
}

}  // namespace diffusion_facilitator
