#include "diffusion_facilitator/core/policy/rest_deadband.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/pose/keypoint_formats.h"

namespace diffusion_facilitator {

PolicyPrediction holdSmallMotion(const PolicyPrediction& chunk, const RestDeadbands& deadbands, int window_steps) {
  for (const double px : {deadbands.head_px, deadbands.body_px})
    if (!std::isfinite(px) || px < 0.0)
      throw InputError("holdSmallMotion: a deadband must be a finite number >= 0, got " + std::to_string(px));
  if (window_steps < 1)
    throw InputError("holdSmallMotion: the window must be >= 1 step, got " + std::to_string(window_steps));
  if ((deadbands.head_px == 0.0 && deadbands.body_px == 0.0) || chunk.steps() < 1) return chunk;
  const Eigen::Index window = std::min<Eigen::Index>(window_steps, chunk.steps());
  constexpr std::size_t kParts = static_cast<std::size_t>(BodyPart::kLowerBody) + 1;  // the last part
  std::array<double, kParts> peak{};  // each part's largest planned offset over the window
  const Eigen::Index columns = static_cast<Eigen::Index>(chunk.joints.size());
  auto partIndex = [&](Eigen::Index c) { return static_cast<std::size_t>(bodyPartOf(chunk.joints[c])); };
  for (Eigen::Index c = 0; c < columns; ++c) {
    const Eigen::ArrayXf offset =
        (chunk.dx.col(c).head(window).array().square() + chunk.dy.col(c).head(window).array().square()).sqrt();
    // A non-finite offset is no evidence of rest: the part is passed on for the skeleton to refuse.
    const double largest = offset.allFinite() ? offset.maxCoeff() : std::numeric_limits<double>::infinity();
    peak[partIndex(c)] = std::max(peak[partIndex(c)], largest);
  }
  PolicyPrediction out = chunk;
  const Eigen::Index later = chunk.steps() - window;
  for (Eigen::Index c = 0; c < columns; ++c) {
    if (peak[partIndex(c)] >= deadbands.of(bodyPartOf(chunk.joints[c]))) continue;
    for (Eigen::MatrixXf* track : {&out.dx, &out.dy}) {
      const float held = (*track)(window - 1, c);
      track->col(c).tail(later).array() -= held;
      track->col(c).head(window).setZero();
    }
  }
  return out;
}

}  // namespace diffusion_facilitator
