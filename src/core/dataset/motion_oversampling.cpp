#include "diffusion_facilitator/core/dataset/motion_oversampling.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "diffusion_facilitator/core/dataset/hdf5_dataset.h"
#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/pose/body_parts.h"

namespace diffusion_facilitator {

namespace {

// The farthest any joint whose column `counts` moves within the chunk (every joint when `counts` is empty).
double chunkTravelOf(const DatasetFrames& frames, std::int64_t t, int horizon, const std::vector<bool>& counts) {
  std::vector<float> values;
  std::vector<std::uint8_t> mask;
  frames.chunk(t, horizon, values, mask);
  const auto joints = static_cast<std::size_t>(frames.track.joints);
  double travel = 0.0;
  for (std::size_t e = 0; e < mask.size(); ++e)
    if (mask[e] && (counts.empty() || counts[e % joints]))
      travel = std::max(travel, std::hypot(static_cast<double>(values[2 * e]), static_cast<double>(values[2 * e + 1])));
  return travel;
}

std::vector<bool> headColumns(const DatasetFrames& frames, const std::vector<int>& joints) {
  if (joints.size() != static_cast<std::size_t>(frames.track.joints))
    throw ConfigError("motion oversampling by head travel: " + std::to_string(joints.size()) +
                      " joints given for a track of " + std::to_string(frames.track.joints));
  std::vector<bool> head;
  for (int j : joints) head.push_back(bodyPartOf(j) == BodyPart::kHead);
  return head;
}

}  // namespace

double chunkTravelPx(const DatasetFrames& frames, std::int64_t t, int horizon) {
  return chunkTravelOf(frames, t, horizon, {});
}

double chunkHeadTravelPx(const DatasetFrames& frames, std::int64_t t, int horizon, const std::vector<int>& joints) {
  const std::vector<bool> head = headColumns(frames, joints);
  if (std::find(head.begin(), head.end(), true) == head.end()) return 0.0;
  return chunkTravelOf(frames, t, horizon, head);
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
                                        double top_fraction, int repeats, ChunkScore score,
                                        const std::vector<int>& joints) {
  if (!(top_fraction >= 0.0 && top_fraction <= 1.0))
    throw ConfigError("motion oversampling: the fraction of rows must lie in [0, 1]; got " +
                      std::to_string(top_fraction));
  if (repeats < 1) throw ConfigError("motion oversampling: repeats must be 1 or more; got " + std::to_string(repeats));
  MotionOversampling out;
  out.rows = rows;
  const auto count = static_cast<std::size_t>(std::ceil(top_fraction * static_cast<double>(rows.size()) - 1e-9));
  if (count == 0 || repeats == 1) return out;
  std::vector<bool> head;
  if (score == ChunkScore::kHeadTravel) {
    head = headColumns(frames, joints);
    if (std::find(head.begin(), head.end(), true) == head.end())
      throw ConfigError("motion oversampling by head travel: none of the predicted joints is the head's");
  }
  std::vector<double> score_of(rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i)
    score_of[i] = score == ChunkScore::kTravel       ? chunkTravelPx(frames, rows[i], horizon)
                  : score == ChunkScore::kHeadTravel ? chunkTravelOf(frames, rows[i], horizon, head)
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
