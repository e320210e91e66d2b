#include "diffusion_facilitator/core/dataset/motion_oversampling.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "diffusion_facilitator/core/dataset/hdf5_dataset.h"
#include "diffusion_facilitator/core/errors.h"

namespace diffusion_facilitator {

double chunkTravelPx(const DatasetFrames& frames, std::int64_t t, int horizon) {
  std::vector<float> values;
  std::vector<std::uint8_t> mask;
  frames.chunk(t, horizon, values, mask);
  double travel = 0.0;
  for (std::size_t e = 0; e < mask.size(); ++e)
    if (mask[e])
      travel = std::max(travel, std::hypot(static_cast<double>(values[2 * e]), static_cast<double>(values[2 * e + 1])));
  return travel;
}

double chunkUnexplainedTravelPx(const DatasetFrames& frames, std::int64_t t, int horizon) {
  // The velocity is the mean over the last kVelocityFrames frames: one frame's difference is mostly the
  // estimator's jitter, which extrapolated over a 1 s chunk would outscore every real onset (measured: a
  // threshold of 287 px for the top 5% of the teacher's rows).
  constexpr int kVelocityFrames = 10;
  std::vector<float> values, past;
  std::vector<std::uint8_t> mask, past_mask;
  frames.chunk(t, horizon, values, mask);
  if (t >= kVelocityFrames) frames.chunk(t - kVelocityFrames, kVelocityFrames, past, past_mask);
  const std::size_t joints = static_cast<std::size_t>(frames.track.joints);
  const std::size_t last_step = static_cast<std::size_t>(kVelocityFrames - 1) * joints;  // t - 10 -> t
  double unexplained = 0.0;
  for (std::size_t e = 0; e < mask.size(); ++e) {
    if (!mask[e]) continue;
    const std::size_t j = e % joints;
    const double steps = static_cast<double>(e / joints + 1);
    // Invalid where either end is, or where t - 10 lies in another session (the chunk is masked there).
    const bool known = last_step + j < past_mask.size() && past_mask[last_step + j];
    const double vx = known ? past[2 * (last_step + j)] / kVelocityFrames : 0.0;
    const double vy = known ? past[2 * (last_step + j) + 1] / kVelocityFrames : 0.0;
    unexplained = std::max(unexplained, std::hypot(values[2 * e] - steps * vx, values[2 * e + 1] - steps * vy));
  }
  return unexplained;
}

MotionOversampling oversampleMovingRows(const DatasetFrames& frames, const std::vector<std::int64_t>& rows, int horizon,
                                        double top_fraction, int repeats, ChunkScore score) {
  if (!(top_fraction >= 0.0 && top_fraction <= 1.0))
    throw ConfigError("motion oversampling: the fraction of rows must lie in [0, 1]; got " +
                      std::to_string(top_fraction));
  if (repeats < 1) throw ConfigError("motion oversampling: repeats must be 1 or more; got " + std::to_string(repeats));
  MotionOversampling out;
  out.rows = rows;
  const auto count = static_cast<std::size_t>(std::ceil(top_fraction * static_cast<double>(rows.size()) - 1e-9));
  if (count == 0 || repeats == 1) return out;
  std::vector<double> score_of(rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i)
    score_of[i] = score == ChunkScore::kTravel ? chunkTravelPx(frames, rows[i], horizon)
                                               : chunkUnexplainedTravelPx(frames, rows[i], horizon);
  std::vector<std::size_t> order(rows.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return score_of[a] > score_of[b]; });
  order.resize(count);
  out.threshold_px = score_of[order.back()];
  std::sort(order.begin(), order.end());  // listed in row order, so the shuffle alone decides the batches
  for (int r = 1; r < repeats; ++r)
    for (std::size_t i : order) out.rows.push_back(rows[i]);
  out.oversampled = static_cast<std::int64_t>(count);
  return out;
}

}  // namespace diffusion_facilitator
