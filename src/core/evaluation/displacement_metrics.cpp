#include "diffusion_facilitator/core/evaluation/displacement_metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "diffusion_facilitator/core/errors.h"

namespace diffusion_facilitator {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string shapeText(Eigen::Index rows, Eigen::Index cols) {
  return std::to_string(rows) + " x " + std::to_string(cols);
}

void checkChunk(const Chunk& chunk, const char* what) {
  if (chunk.dx.rows() != chunk.dy.rows() || chunk.dx.cols() != chunk.dy.cols())
    throw InputError(std::string(what) + ": dx is " + shapeText(chunk.dx.rows(), chunk.dx.cols()) + " but dy is " +
                     shapeText(chunk.dy.rows(), chunk.dy.cols()) + " (both must be steps x joints)");
}

void checkSameShape(const Chunk& chunk, const Chunk& reference, const char* what, const char* reference_what) {
  checkChunk(chunk, what);
  if (chunk.dx.rows() != reference.dx.rows() || chunk.dx.cols() != reference.dx.cols())
    throw InputError(std::string(what) + " is " + shapeText(chunk.dx.rows(), chunk.dx.cols()) + " but " +
                     reference_what + " is " + shapeText(reference.dx.rows(), reference.dx.cols()) +
                     " (steps x joints must match)");
}

void checkSteps(int steps, Eigen::Index rows, const char* what) {
  if (steps < 1 || steps > rows)
    throw InputError(std::string(what) + " must be in 1.." + std::to_string(rows) + " (the chunk's steps), got " +
                     std::to_string(steps));
}

void checkInputs(const Chunk& predicted, const Chunk& truth, const ChunkMask& mask) {
  checkChunk(truth, "truth chunk");
  checkSameShape(predicted, truth, "predicted chunk", "the truth chunk");
  if (mask.rows() != truth.dx.rows() || mask.cols() != truth.dx.cols())
    throw InputError("mask is " + shapeText(mask.rows(), mask.cols()) + " but the truth chunk is " +
                     shapeText(truth.dx.rows(), truth.dx.cols()) + " (steps x joints must match)");
}

// Mean Euclidean error over the valid entries of rows [first_row, last_row]; NaN if none is valid.
double meanError(const Chunk& predicted, const Chunk& truth, const ChunkMask& mask, Eigen::Index first_row,
                 Eigen::Index last_row) {
  double sum = 0.0;
  std::int64_t count = 0;
  for (Eigen::Index r = first_row; r <= last_row; ++r) {
    for (Eigen::Index j = 0; j < truth.dx.cols(); ++j) {
      if (mask(r, j) == 0) continue;
      const double tx = truth.dx(r, j), ty = truth.dy(r, j);
      if (!std::isfinite(tx) || !std::isfinite(ty))
        throw InputError("truth chunk has a non-finite value at step " + std::to_string(r + 1) + ", joint " +
                         std::to_string(j) + " that the mask marks valid (mask it out instead)");
      const double ex = static_cast<double>(predicted.dx(r, j)) - tx;
      const double ey = static_cast<double>(predicted.dy(r, j)) - ty;
      sum += std::sqrt(ex * ex + ey * ey);
      ++count;
    }
  }
  return count == 0 ? kNaN : sum / static_cast<double>(count);
}

// Minimum over the samples; NaN propagates (a diverged sample is a result, not something to skip).
template <typename Metric>
double bestOf(const std::vector<Chunk>& samples, Metric metric) {
  if (samples.empty()) throw InputError("best-of-K needs at least one sample, got none");
  double best = std::numeric_limits<double>::infinity();
  for (const Chunk& sample : samples) {
    const double value = metric(sample);
    if (std::isnan(value)) return kNaN;
    best = std::min(best, value);
  }
  return best;
}

}  // namespace

double averageDisplacementError(const Chunk& predicted, const Chunk& truth, const ChunkMask& mask, int steps) {
  checkInputs(predicted, truth, mask);
  checkSteps(steps, truth.dx.rows(), "ADE steps");
  return meanError(predicted, truth, mask, 0, steps - 1);
}

double finalDisplacementError(const Chunk& predicted, const Chunk& truth, const ChunkMask& mask, int step) {
  checkInputs(predicted, truth, mask);
  checkSteps(step, truth.dx.rows(), "FDE step");
  return meanError(predicted, truth, mask, step - 1, step - 1);
}

double nextFrameError(const Chunk& predicted, const Chunk& truth, const ChunkMask& mask) {
  return finalDisplacementError(predicted, truth, mask, 1);
}

double bestOfKAde(const std::vector<Chunk>& samples, const Chunk& truth, const ChunkMask& mask, int steps) {
  return bestOf(samples, [&](const Chunk& s) { return averageDisplacementError(s, truth, mask, steps); });
}

double bestOfKFde(const std::vector<Chunk>& samples, const Chunk& truth, const ChunkMask& mask, int step) {
  return bestOf(samples, [&](const Chunk& s) { return finalDisplacementError(s, truth, mask, step); });
}

double averagePairwiseDistance(const std::vector<Chunk>& samples, int steps) {
  if (samples.empty()) throw InputError("APD needs at least one sample, got none");
  checkChunk(samples.front(), "sample 0");
  for (std::size_t i = 1; i < samples.size(); ++i)
    checkSameShape(samples[i], samples.front(), ("sample " + std::to_string(i)).c_str(), "sample 0");
  const Eigen::Index joints = samples.front().dx.cols();
  checkSteps(steps, samples.front().dx.rows(), "APD steps");
  if (samples.size() == 1) return 0.0;
  if (joints == 0) return kNaN;  // no entry to compare
  double pair_sum = 0.0;
  std::int64_t pairs = 0;
  for (std::size_t a = 0; a < samples.size(); ++a) {
    for (std::size_t b = a + 1; b < samples.size(); ++b) {
      double sum = 0.0;
      for (Eigen::Index r = 0; r < steps; ++r) {
        for (Eigen::Index j = 0; j < joints; ++j) {
          const double ex = static_cast<double>(samples[a].dx(r, j)) - samples[b].dx(r, j);
          const double ey = static_cast<double>(samples[a].dy(r, j)) - samples[b].dy(r, j);
          sum += std::sqrt(ex * ex + ey * ey);
        }
      }
      pair_sum += sum / static_cast<double>(steps * joints);
      ++pairs;
    }
  }
  return pair_sum / static_cast<double>(pairs);
}

Chunk meanChunk(const std::vector<Chunk>& samples) {
  if (samples.empty()) throw InputError("meanChunk needs at least one sample, got none");
  checkChunk(samples.front(), "sample 0");
  for (std::size_t i = 1; i < samples.size(); ++i)
    checkSameShape(samples[i], samples.front(), ("sample " + std::to_string(i)).c_str(), "sample 0");
  const Eigen::Index rows = samples.front().dx.rows(), cols = samples.front().dx.cols();
  Eigen::MatrixXd sum_x = Eigen::MatrixXd::Zero(rows, cols), sum_y = Eigen::MatrixXd::Zero(rows, cols);
  for (const Chunk& s : samples) {
    sum_x += s.dx.cast<double>();
    sum_y += s.dy.cast<double>();
  }
  const double n = static_cast<double>(samples.size());
  Chunk mean;
  mean.dx = (sum_x / n).cast<float>();
  mean.dy = (sum_y / n).cast<float>();
  return mean;
}

}  // namespace diffusion_facilitator
