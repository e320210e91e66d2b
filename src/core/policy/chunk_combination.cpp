#include "diffusion_facilitator/core/policy/chunk_combination.h"

#include <limits>

#include "diffusion_facilitator/core/errors.h"

namespace diffusion_facilitator {
namespace {

PolicyPrediction meanOf(const std::vector<PolicyPrediction>& samples) {
  PolicyPrediction mean = samples.front();
  for (std::size_t k = 1; k < samples.size(); ++k) {
    mean.dx += samples[k].dx;
    mean.dy += samples[k].dy;
  }
  mean.dx /= static_cast<float>(samples.size());
  mean.dy /= static_cast<float>(samples.size());
  return mean;
}

// The sample nearest to `target` over the rows both have; the first of equals.
const PolicyPrediction& nearestTo(const std::vector<PolicyPrediction>& samples, const PolicyPrediction& target) {
  const Eigen::Index rows = std::min<Eigen::Index>(samples.front().dx.rows(), target.dx.rows());
  std::size_t best = 0;
  double best_distance = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const double d = chunkDistance(samples[k], target, rows);
    if (d < best_distance) {
      best_distance = d;
      best = k;
    }
  }
  return samples[best];
}

}  // namespace

const EnumNames<ChunkCombination>& chunkCombinationNames() {
  static const EnumNames<ChunkCombination> names = {{"mean", ChunkCombination::kMean},
                                                    {"coherent", ChunkCombination::kCoherent}};
  return names;
}

double chunkDistance(const PolicyPrediction& a, const PolicyPrediction& b, Eigen::Index rows) {
  return static_cast<double>((a.dx.topRows(rows) - b.dx.topRows(rows)).squaredNorm() +
                             (a.dy.topRows(rows) - b.dy.topRows(rows)).squaredNorm());
}

PolicyPrediction combineChunks(const std::vector<PolicyPrediction>& samples, ChunkCombination combination,
                               const PolicyPrediction* previous_plan) {
  if (samples.empty()) throw InputError("combineChunks: no samples");
  const PolicyPrediction& first = samples.front();
  for (const PolicyPrediction& s : samples)
    if (s.joints != first.joints || s.dx.rows() != first.dx.rows() || s.dx.cols() != first.dx.cols() ||
        s.dy.rows() != s.dx.rows() || s.dy.cols() != s.dx.cols())
      throw InputError("combineChunks: the samples differ in joints or steps");
  if (samples.size() == 1) return first;
  if (combination == ChunkCombination::kMean) return meanOf(samples);
  if (previous_plan != nullptr && previous_plan->dx.rows() > 0) {
    if (previous_plan->joints != first.joints || previous_plan->dy.rows() != previous_plan->dx.rows())
      throw InputError("combineChunks: the previous plan is of other joints");
    return nearestTo(samples, *previous_plan);
  }
  return nearestTo(samples, meanOf(samples));
}

}  // namespace diffusion_facilitator
