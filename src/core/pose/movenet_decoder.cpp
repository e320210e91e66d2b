#include "diffusion_facilitator/core/pose/movenet_decoder.h"

#include <algorithm>
#include <cmath>

#include "diffusion_facilitator/core/errors.h"

namespace diffusion_facilitator {
namespace {

// The graph's constants (movenet-multipose.json): the centre NMS window, the keypoint score below which a
// keypoint does not count towards the person's score, and the Gaussian's width as a share of the grid's
// shorter side.
constexpr int kCenterWindow = 5;
constexpr double kKeypointScoreFloor = 0.126953125;
constexpr double kGaussianShare = 0.300048828125;

double sigmoid(double v) { return 1.0 / (1.0 + std::exp(-v)); }

struct Center {
  int y, x;
  double score;
};

// Person centres: cells that are the maximum of their 5 x 5 window, strongest first (at most max_poses).
std::vector<Center> findCenters(const MoveNetMaps& m, int max_poses) {
  const int h = m.height, w = m.width, r = kCenterWindow / 2;
  std::vector<float> score(static_cast<std::size_t>(h) * w);
  for (std::size_t i = 0; i < score.size(); ++i) score[i] = static_cast<float>(sigmoid(m.centers[i]));
  std::vector<Center> centers;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const float s = score[y * w + x];
      bool peak = true;
      for (int yy = std::max(0, y - r); peak && yy <= std::min(h - 1, y + r); ++yy)
        for (int xx = std::max(0, x - r); xx <= std::min(w - 1, x + r); ++xx)
          if (score[yy * w + xx] > s) {
            peak = false;
            break;
          }
      if (peak) centers.push_back({y, x, s});
    }
  const std::size_t keep = std::min<std::size_t>(centers.size(), static_cast<std::size_t>(max_poses));
  std::partial_sort(centers.begin(), centers.begin() + keep, centers.end(),
                    [](const Center& a, const Center& b) { return a.score > b.score; });
  centers.resize(keep);
  return centers;
}

struct Candidate {
  std::array<double, 2 * kMoveNetKeypoints> regressed;  // y, x per keypoint, cells
  double y_min, x_min, y_max, x_max;                    // box, cells, clipped to the grid
  bool inBox(int y, int x) const { return y >= y_min && y < y_max && x >= x_min && x < x_max; }
};

Candidate candidateAt(const MoveNetMaps& m, const Center& c) {
  const std::size_t plane = static_cast<std::size_t>(m.height) * m.width;
  const std::size_t at = static_cast<std::size_t>(c.y) * m.width + c.x;
  Candidate k{};
  for (int j = 0; j < kMoveNetKeypoints; ++j) {
    k.regressed[2 * j] = c.y + m.regress[(2 * j) * plane + at];
    k.regressed[2 * j + 1] = c.x + m.regress[(2 * j + 1) * plane + at];
  }
  const double box_h = std::max(0.0f, m.box_scale[at]), box_w = std::max(0.0f, m.box_scale[plane + at]);
  const double cy = c.y + m.box_offset[at], cx = c.x + m.box_offset[plane + at];
  k.y_min = std::clamp(cy - box_h / 2, 0.0, double(m.height));
  k.y_max = std::clamp(cy + box_h / 2, 0.0, double(m.height));
  k.x_min = std::clamp(cx - box_w / 2, 0.0, double(m.width));
  k.x_max = std::clamp(cx + box_w / 2, 0.0, double(m.width));
  return k;
}

}  // namespace

std::vector<MoveNetPose> decodeMoveNetPoses(const MoveNetMaps& m, const MoveNetDecoderOptions& options) {
  if (m.height <= 0 || m.width <= 0 || m.stride <= 0) throw InputError("MoveNet decoder: non-positive grid");
  if (!m.centers || !m.regress || !m.heatmaps || !m.offsets || !m.box_scale || !m.box_offset)
    throw InputError("MoveNet decoder: a head is missing");
  const std::size_t plane = static_cast<std::size_t>(m.height) * m.width;
  const double sigma = std::min(m.height, m.width) * kGaussianShare;
  const std::vector<Center> centers = findCenters(m, options.max_poses);
  std::vector<Candidate> candidates;
  candidates.reserve(centers.size());
  for (const Center& c : centers) candidates.push_back(candidateAt(m, c));

  // The keypoint heatmaps' scores, computed once per cell a box covers.
  std::vector<float> heat(plane * kMoveNetKeypoints, -1.0f);
  const auto heatAt = [&](int j, std::size_t at) {
    float& h = heat[j * plane + at];
    if (h < 0.0f) h = static_cast<float>(sigmoid(m.heatmaps[j * plane + at]));
    return static_cast<double>(h);
  };
  // A cell's heatmap score weighted by candidate q's Gaussian around its regressed keypoint j, 0 outside
  // q's box.
  const auto weighted = [&](const Candidate& q, int j, int y, int x) {
    if (!q.inBox(y, x)) return 0.0;
    const double dy = y - q.regressed[2 * j], dx = x - q.regressed[2 * j + 1];
    return heatAt(j, static_cast<std::size_t>(y) * m.width + x) * std::exp(-(dy * dy + dx * dx) / sigma);
  };

  std::vector<MoveNetPose> poses;
  for (std::size_t p = 0; p < candidates.size(); ++p) {
    const Candidate& c = candidates[p];
    MoveNetPose pose;
    double score_sum = 0.0;
    int counted = 0;
    for (int j = 0; j < kMoveNetKeypoints; ++j) {
      // The best cell in the box; the first cell of the grid if the box is empty (as the graph's argmax).
      int best_y = 0, best_x = 0;
      double best = -1.0;
      for (int y = int(std::ceil(c.y_min)); y < c.y_max; ++y)
        for (int x = int(std::ceil(c.x_min)); x < c.x_max; ++x) {
          const double v = weighted(c, j, y, x);
          if (v > best) {
            best = v;
            best_y = y;
            best_x = x;
          }
        }
      // The graph scores the cell by the best of all candidates' weighted scores there.
      double score = 0.0;
      for (const Candidate& q : candidates) score = std::max(score, weighted(q, j, best_y, best_x));
      if (score <= kKeypointScoreFloor) score = 0.0;
      const std::size_t at = static_cast<std::size_t>(best_y) * m.width + best_x;
      Keypoint& k = pose.keypoints[j];
      k.y = (best_y + m.offsets[(2 * j) * plane + at]) * m.stride;
      k.x = (best_x + m.offsets[(2 * j + 1) * plane + at]) * m.stride;
      k.confidence = score;
      if (score > 0.0) {
        score_sum += score;
        ++counted;
      }
    }
    pose.score = centers[p].score * score_sum / std::max(counted, 1);
    poses.push_back(pose);
  }
  return poses;
}

}  // namespace diffusion_facilitator
