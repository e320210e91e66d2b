#include "diffusion_facilitator/core/policy/chunk_smoothing.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "diffusion_facilitator/core/errors.h"

namespace diffusion_facilitator {
namespace {

// One column (a joint's dx or dy over the steps), smoothed. Index -1 is the decided pose, offset 0.
Eigen::VectorXf smoothTrack(const Eigen::VectorXf& track, const std::vector<double>& kernel) {
  const int n = static_cast<int>(track.size());
  const int radius = static_cast<int>(kernel.size()) - 1;
  // The value at any index: inside, the track; before it, point-reflected about (-1, 0); after it,
  // point-reflected about (n - 1, track[n - 1]). A reflection that lands outside again is clamped.
  auto at = [&](int i) -> double {
    if (i == -1) return 0.0;
    if (i < -1) {
      const int mirrored = std::min(-2 - i, n - 1);
      return -static_cast<double>(track[mirrored]);
    }
    if (i >= n) {
      const int mirrored = std::max(2 * (n - 1) - i, -1);
      return 2.0 * track[n - 1] - (mirrored < 0 ? 0.0 : static_cast<double>(track[mirrored]));
    }
    return track[i];
  };
  Eigen::VectorXf out(n);
  for (int i = 0; i < n; ++i) {
    double sum = kernel[0] * at(i);
    for (int k = 1; k <= radius; ++k) sum += kernel[k] * (at(i - k) + at(i + k));
    out[i] = static_cast<float>(sum);
  }
  return out;
}

}  // namespace

PolicyPrediction smoothChunk(const PolicyPrediction& chunk, double sigma_steps) {
  if (!std::isfinite(sigma_steps) || sigma_steps < 0.0)
    throw InputError("smoothChunk: sigma must be a finite number >= 0, got " + std::to_string(sigma_steps));
  if (sigma_steps == 0.0 || chunk.steps() < 2) return chunk;
  // Half of a kernel of radius 3 sigma, normalised to sum 1 over both halves.
  const int radius = std::max(1, static_cast<int>(std::ceil(3.0 * sigma_steps)));
  std::vector<double> kernel(static_cast<std::size_t>(radius) + 1);
  double total = 0.0;
  for (int k = 0; k <= radius; ++k) {
    kernel[k] = std::exp(-0.5 * (k / sigma_steps) * (k / sigma_steps));
    total += k == 0 ? kernel[k] : 2.0 * kernel[k];
  }
  for (double& w : kernel) w /= total;
  PolicyPrediction out = chunk;
  for (Eigen::Index j = 0; j < chunk.dx.cols(); ++j) {
    out.dx.col(j) = smoothTrack(chunk.dx.col(j), kernel);
    out.dy.col(j) = smoothTrack(chunk.dy.col(j), kernel);
  }
  return out;
}

}  // namespace diffusion_facilitator
