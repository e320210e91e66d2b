#include "diffusion_facilitator/core/evaluation/mode_coverage.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/pose/keypoint_formats.h"

namespace diffusion_facilitator {
namespace {

constexpr int kWrists[2] = {kRWrist, kLWrist};

int columnOf(const PolicyPrediction& p, int joint) {
  for (std::size_t c = 0; c < p.joints.size(); ++c)
    if (p.joints[c] == joint) return static_cast<int>(c);
  throw InputError("mode coverage: the policy does not predict the " +
                   formatInfo(KeypointFormat::kBody25).joint_names[static_cast<std::size_t>(joint)]);
}

double wrapped(double dx, int width) {
  if (width <= 0) return dx;
  return dx - std::round(dx / width) * width;
}

}  // namespace

WristTrack wristTrack(const PolicyPrediction& prediction) {
  WristTrack t(prediction.steps(), 4);
  for (int w = 0; w < 2; ++w) {
    const int c = columnOf(prediction, kWrists[w]);
    t.col(2 * w) = prediction.dx.col(c).cast<double>();
    t.col(2 * w + 1) = prediction.dy.col(c).cast<double>();
  }
  return t;
}

WristTrack wristTrack(const Body25Pose& current, const std::vector<Body25Pose>& future, int image_width) {
  WristTrack t(static_cast<Eigen::Index>(future.size()), 4);
  for (int w = 0; w < 2; ++w) {
    const Keypoint& from = current[static_cast<std::size_t>(kWrists[w])];
    if (!from.valid()) throw InputError("mode coverage: a wrist is missing in the current pose");
    for (std::size_t s = 0; s < future.size(); ++s) {
      const Keypoint& to = future[s][static_cast<std::size_t>(kWrists[w])];
      if (!to.valid()) throw InputError("mode coverage: a wrist is missing " + std::to_string(s + 1) + " frames ahead");
      t(static_cast<Eigen::Index>(s), 2 * w) = wrapped(to.x - from.x, image_width);
      t(static_cast<Eigen::Index>(s), 2 * w + 1) = to.y - from.y;
    }
  }
  return t;
}

double trackDistance(const WristTrack& a, const WristTrack& b) {
  if (a.rows() != b.rows() || a.cols() != 4 || b.cols() != 4 || a.rows() == 0)
    throw InputError("mode coverage: wrist tracks of " + std::to_string(a.rows()) + " and " + std::to_string(b.rows()) +
                     " steps cannot be compared");
  const WristTrack d = a - b;
  double sum = 0.0;
  for (Eigen::Index s = 0; s < d.rows(); ++s) sum += std::hypot(d(s, 0), d(s, 1)) + std::hypot(d(s, 2), d(s, 3));
  return sum / (2.0 * static_cast<double>(d.rows()));
}

ModeCoverage modeCoverage(const std::vector<WristTrack>& samples, const std::array<WristTrack, kCoverageModes>& modes) {
  if (samples.empty()) throw InputError("mode coverage: no samples");
  ModeCoverage out;
  // Each mode's reach: half the way to its nearest other mode.
  std::array<double, kCoverageModes> radius{};
  out.separation = std::numeric_limits<double>::infinity();
  for (int m = 0; m < kCoverageModes; ++m) {
    radius[m] = std::numeric_limits<double>::infinity();
    for (int n = 0; n < kCoverageModes; ++n)
      if (n != m) radius[m] = std::min(radius[m], trackDistance(modes[m], modes[n]));
    out.separation = std::min(out.separation, radius[m]);
    radius[m] *= 0.5;
  }
  int between = 0, right = 0, assigned = 0;
  for (const WristTrack& sample : samples) {
    int nearest = 0;
    double best = std::numeric_limits<double>::infinity();
    for (int m = 0; m < kCoverageModes; ++m) {
      const double d = trackDistance(sample, modes[m]);
      if (d < best) best = d, nearest = m;
    }
    if (best < radius[nearest]) {
      ++out.reached[nearest];
      ++assigned;
      if (nearest % 2 == 0) ++right;
    } else {
      ++between;
    }
  }
  out.coverage =
      static_cast<double>(std::count_if(out.reached.begin(), out.reached.end(), [](int n) { return n > 0; })) /
      kCoverageModes;
  out.between_share = static_cast<double>(between) / static_cast<double>(samples.size());
  if (assigned > 0) out.right_hand_share = static_cast<double>(right) / assigned;
  return out;
}

}  // namespace diffusion_facilitator
