#include "diffusion_facilitator/core/dataset/facilitator_track.h"

#include <cmath>
#include <string>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/pose/equirect_geometry.h"
#include "diffusion_facilitator/core/pose/keypoint_formats.h"

namespace diffusion_facilitator {
namespace {

// A Gaussian-weighted local linear fit at each frame (degree-1 LOESS): zero lag for steady motion even
// where masked frames make the window lopsided, which a plain weighted average is not.
void smooth(FacilitatorTrack& t, double sigma, const EquirectGeometry& g) {
  const int reach = static_cast<int>(std::ceil(3.0 * sigma));
  std::vector<double> w(static_cast<std::size_t>(reach) + 1);
  for (int d = 0; d <= reach; ++d) w[static_cast<std::size_t>(d)] = std::exp(-0.5 * d * d / (sigma * sigma));
  const std::vector<float> x0 = t.x, y0 = t.y;
  for (int j = 0; j < t.joints; ++j)
    for (std::int64_t f = 0; f < t.frames; ++f) {
      if (!t.valid[t.at(f, j)]) continue;
      double s0 = 0, s1 = 0, s2 = 0, tx0 = 0, tx1 = 0, ty0 = 0, ty1 = 0;
      for (int d = -reach; d <= reach; ++d) {
        const std::int64_t u = f + d;
        if (u < 0 || u >= t.frames || !t.valid[t.at(u, j)]) continue;
        const double wd = w[static_cast<std::size_t>(std::abs(d))];
        // Offsets from the centre frame, so a joint near the seam is not averaged across the frame width.
        const double x = g.wrappedDx(x0[t.at(f, j)], x0[t.at(u, j)]);
        const double y = y0[t.at(u, j)] - y0[t.at(f, j)];
        s0 += wd;
        s1 += wd * d;
        s2 += wd * d * d;
        tx0 += wd * x;
        tx1 += wd * d * x;
        ty0 += wd * y;
        ty1 += wd * d * y;
      }
      const double det = s0 * s2 - s1 * s1;
      const bool line = det > 1e-9 * s0 * s0;
      const double ax = line ? (s2 * tx0 - s1 * tx1) / det : tx0 / s0;
      const double ay = line ? (s2 * ty0 - s1 * ty1) / det : ty0 / s0;
      t.x[t.at(f, j)] = static_cast<float>(g.wrapX(x0[t.at(f, j)] + ax));
      t.y[t.at(f, j)] = static_cast<float>(y0[t.at(f, j)] + ay);
    }
}

}  // namespace

FacilitatorTrack facilitatorTrack(std::int64_t frames, const std::function<const PeopleFrame&(std::int64_t)>& frame,
                                  const std::vector<int>& joints, int frame_width,
                                  const FacilitatorTrackOptions& options) {
  for (int j : joints)
    if (j < 0 || j >= kBody25Count) throw InputError("joint index " + std::to_string(j) + " is not a BODY_25 index");
  FacilitatorTrack t;
  t.joints = static_cast<int>(joints.size());
  t.frames = frames;
  const std::size_t n = static_cast<std::size_t>(frames) * joints.size();
  t.x.assign(n, 0.f);
  t.y.assign(n, 0.f);
  t.valid.assign(n, 0);
  const EquirectGeometry g(frame_width, frame_width / 2 > 0 ? frame_width / 2 : 1);
  std::vector<std::int64_t> last_frame(joints.size(), -1);
  std::vector<double> last_x(joints.size()), last_y(joints.size());
  for (std::int64_t f = 0; f < frames; ++f) {
    const PeopleFrame& pf = frame(f);
    const Person* p = pf.facilitator();
    if (p == nullptr) continue;
    if (pf.image_width <= 0 || pf.image_height <= 0)
      throw InputError("frame " + std::to_string(f) + " has no image size");
    for (std::size_t i = 0; i < joints.size(); ++i) {
      const Keypoint& k = p->keypoints[static_cast<std::size_t>(joints[i])];
      if (!k.valid() || k.confidence < options.min_confidence || !std::isfinite(k.x) || !std::isfinite(k.y)) continue;
      if (options.max_step_px > 0.0 && last_frame[i] >= 0 && f - last_frame[i] <= options.max_gap_frames) {
        const double dx = g.wrappedDx(last_x[i], k.x), dy = k.y - last_y[i];
        if (std::hypot(dx, dy) > options.max_step_px * static_cast<double>(f - last_frame[i])) {
          ++t.failures;
          continue;
        }
      }
      last_frame[i] = f;
      last_x[i] = k.x;
      last_y[i] = k.y;
      const std::size_t a = t.at(f, static_cast<int>(i));
      t.x[a] = static_cast<float>(k.x);
      t.y[a] = static_cast<float>(k.y);
      t.valid[a] = 1;
    }
  }
  if (options.smoothing_sigma_frames > 0.0) smooth(t, options.smoothing_sigma_frames, g);
  return t;
}

int chunkTarget(const FacilitatorTrack& track, std::int64_t t, int horizon, int frame_width, std::vector<float>& values,
                std::vector<std::uint8_t>& mask, std::int64_t end) {
  if (end < 0 || end > track.frames) end = track.frames;
  const int J = track.joints;
  values.assign(static_cast<std::size_t>(2 * horizon * J), 0.f);
  mask.assign(static_cast<std::size_t>(horizon * J), 0);
  if (t < 0 || t >= track.frames) return 0;
  const EquirectGeometry g(frame_width, frame_width / 2 > 0 ? frame_width / 2 : 1);
  int valid = 0;
  for (int j = 0; j < J; ++j) {
    if (!track.valid[track.at(t, j)]) continue;
    const double x0 = track.x[track.at(t, j)], y0 = track.y[track.at(t, j)];
    for (int s = 0; s < horizon; ++s) {
      const std::int64_t u = t + s + 1;
      if (u >= end || !track.valid[track.at(u, j)]) continue;
      const std::size_t e = static_cast<std::size_t>(s * J + j);
      values[2 * e] = static_cast<float>(g.wrappedDx(x0, track.x[track.at(u, j)]));
      values[2 * e + 1] = static_cast<float>(track.y[track.at(u, j)] - y0);
      mask[e] = 1;
      ++valid;
    }
  }
  return valid;
}

}  // namespace diffusion_facilitator
