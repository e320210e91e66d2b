#include "diffusion_facilitator/core/pose/posenet_decoder.h"

#include <algorithm>
#include <cmath>

#include "diffusion_facilitator/core/errors.h"

namespace diffusion_facilitator {
namespace {

// COCO-17 indices.
enum : int {
  kNoseP,
  kLEyeP,
  kREyeP,
  kLEarP,
  kREarP,
  kLShoulderP,
  kRShoulderP,
  kLElbowP,
  kRElbowP,
  kLWristP,
  kRWristP,
  kLHipP,
  kRHipP,
  kLKneeP,
  kRKneeP,
  kLAnkleP,
  kRAnkleP
};

struct Seed {
  double score;
  int part, y, x;
};

class Maps {
 public:
  explicit Maps(const PoseNetMaps& m) : m_(m), plane_(m.height * m.width) {}
  double score(int part, int y, int x) const {
    return 1.0 / (1.0 + std::exp(-m_.heatmaps[part * plane_ + y * m_.width + x]));
  }
  double offsetY(int part, int y, int x) const { return m_.offsets[part * plane_ + y * m_.width + x]; }
  double offsetX(int part, int y, int x) const {
    return m_.offsets[(part + kPoseNetParts) * plane_ + y * m_.width + x];
  }
  double dispY(bool fwd, int edge, int y, int x) const { return field(fwd)[edge * plane_ + y * m_.width + x]; }
  double dispX(bool fwd, int edge, int y, int x) const {
    return field(fwd)[(edge + kPoseNetEdges) * plane_ + y * m_.width + x];
  }
  int height() const { return m_.height; }
  int width() const { return m_.width; }

 private:
  const float* field(bool fwd) const { return fwd ? m_.displacement_fwd : m_.displacement_bwd; }
  PoseNetMaps m_;
  int plane_;
};

int clampi(int v, int lo, int hi) { return std::max(lo, std::min(hi, v)); }

// The heatmap cell nearest to an image point.
void toCell(const Maps& maps, int stride, double y, double x, int& cy, int& cx) {
  cy = clampi(static_cast<int>(std::lround(y / stride)), 0, maps.height() - 1);
  cx = clampi(static_cast<int>(std::lround(x / stride)), 0, maps.width() - 1);
}

// Follows edge `edge` from the source part's position to the target part.
Keypoint traverse(const Maps& maps, const PoseNetDecoderOptions& o, bool fwd, int edge, int target_part,
                  const Keypoint& source) {
  int sy, sx;
  toCell(maps, o.output_stride, source.y, source.x, sy, sx);
  double ty = source.y + maps.dispY(fwd, edge, sy, sx);
  double tx = source.x + maps.dispX(fwd, edge, sy, sx);
  int cy = 0, cx = 0;
  for (int i = 0; i < std::max(1, o.refine_steps); ++i) {
    toCell(maps, o.output_stride, ty, tx, cy, cx);
    ty = cy * o.output_stride + maps.offsetY(target_part, cy, cx);
    tx = cx * o.output_stride + maps.offsetX(target_part, cy, cx);
  }
  toCell(maps, o.output_stride, ty, tx, cy, cx);
  return {tx, ty, maps.score(target_part, cy, cx)};
}

}  // namespace

const std::array<std::pair<int, int>, kPoseNetEdges>& poseNetPartTree() {
  static const std::array<std::pair<int, int>, kPoseNetEdges> tree = {{
      {kNoseP, kLEyeP},
      {kLEyeP, kLEarP},
      {kNoseP, kREyeP},
      {kREyeP, kREarP},
      {kNoseP, kLShoulderP},
      {kLShoulderP, kLElbowP},
      {kLElbowP, kLWristP},
      {kLShoulderP, kLHipP},
      {kLHipP, kLKneeP},
      {kLKneeP, kLAnkleP},
      {kNoseP, kRShoulderP},
      {kRShoulderP, kRElbowP},
      {kRElbowP, kRWristP},
      {kRShoulderP, kRHipP},
      {kRHipP, kRKneeP},
      {kRKneeP, kRAnkleP},
  }};
  return tree;
}

std::vector<PoseNetPose> decodePoseNetPoses(const PoseNetMaps& input, const PoseNetDecoderOptions& o) {
  if (input.height <= 0 || input.width <= 0)
    throw InputError("PoseNet decoder: output grid must be positive, got " + std::to_string(input.width) + "x" +
                     std::to_string(input.height));
  if (!input.heatmaps || !input.offsets || !input.displacement_fwd || !input.displacement_bwd)
    throw InputError("PoseNet decoder: heatmaps, offsets and both displacement fields are required");
  if (o.output_stride <= 0) throw InputError("PoseNet decoder: output_stride must be positive");
  const Maps maps(input);
  const int r = std::max(0, o.local_maximum_radius);

  // Seeds: parts whose score passes the threshold and is the maximum of its neighbourhood.
  std::vector<Seed> seeds;
  for (int part = 0; part < kPoseNetParts; ++part)
    for (int y = 0; y < maps.height(); ++y)
      for (int x = 0; x < maps.width(); ++x) {
        const double s = maps.score(part, y, x);
        if (s < o.part_score_threshold) continue;
        bool is_max = true;
        for (int dy = -r; dy <= r && is_max; ++dy)
          for (int dx = -r; dx <= r; ++dx) {
            const int yy = y + dy, xx = x + dx;
            if (yy < 0 || xx < 0 || yy >= maps.height() || xx >= maps.width()) continue;
            if (maps.score(part, yy, xx) > s) {
              is_max = false;
              break;
            }
          }
        if (is_max) seeds.push_back({s, part, y, x});
      }
  std::stable_sort(seeds.begin(), seeds.end(), [](const Seed& a, const Seed& b) { return a.score > b.score; });

  const double nms2 = o.nms_radius * o.nms_radius;
  auto claimed = [&](const std::vector<PoseNetPose>& poses, int part, double x, double y) {
    for (const auto& p : poses) {
      const double dx = p.keypoints[part].x - x, dy = p.keypoints[part].y - y;
      if (dx * dx + dy * dy <= nms2) return true;
    }
    return false;
  };

  std::vector<PoseNetPose> poses;
  const auto& tree = poseNetPartTree();
  for (const Seed& seed : seeds) {
    if (static_cast<int>(poses.size()) >= o.max_poses) break;
    const double root_y = seed.y * o.output_stride + maps.offsetY(seed.part, seed.y, seed.x);
    const double root_x = seed.x * o.output_stride + maps.offsetX(seed.part, seed.y, seed.x);
    if (claimed(poses, seed.part, root_x, root_y)) continue;

    PoseNetPose pose;
    pose.keypoints[seed.part] = {root_x, root_y, seed.score};
    // Towards the root of the tree first (child -> parent), then out to the leaves.
    for (int e = kPoseNetEdges - 1; e >= 0; --e) {
      const auto [parent, child] = tree[e];
      if (pose.keypoints[child].valid() && !pose.keypoints[parent].valid())
        pose.keypoints[parent] = traverse(maps, o, false, e, parent, pose.keypoints[child]);
    }
    for (int e = 0; e < kPoseNetEdges; ++e) {
      const auto [parent, child] = tree[e];
      if (pose.keypoints[parent].valid() && !pose.keypoints[child].valid())
        pose.keypoints[child] = traverse(maps, o, true, e, child, pose.keypoints[parent]);
    }
    // Score: parts that another (stronger) pose already has count as nothing.
    double sum = 0.0;
    for (int part = 0; part < kPoseNetParts; ++part)
      if (!claimed(poses, part, pose.keypoints[part].x, pose.keypoints[part].y)) sum += pose.keypoints[part].confidence;
    pose.score = sum / kPoseNetParts;
    if (pose.score >= o.min_pose_score) poses.push_back(pose);
  }
  return poses;
}

}  // namespace diffusion_facilitator
