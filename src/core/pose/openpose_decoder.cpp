#include "diffusion_facilitator/core/pose/openpose_decoder.h"

#include <algorithm>
#include <cmath>
#include <tuple>

#include "diffusion_facilitator/core/errors.h"

namespace diffusion_facilitator {
namespace {

struct Peak {
  double x, y, score;
};

struct Candidate {
  std::vector<int> part_peak;  // per part: index into peaks[part], -1 if missing
  double score = 0.0;
  int count = 0;
};

OpenPoseLayout makeLayout(KeypointFormat format) {
  OpenPoseLayout l;
  l.format = format;
  std::vector<int> idx;
  if (format == KeypointFormat::kBody25) {
    l.parts = 25;
    l.limbs = {{1, 8},   {1, 2},  {1, 5},   {2, 3},   {3, 4},   {5, 6},   {6, 7},   {8, 9},  {9, 10},
               {10, 11}, {8, 12}, {12, 13}, {13, 14}, {1, 0},   {0, 15},  {15, 17}, {0, 16}, {16, 18},
               {2, 17},  {5, 18}, {14, 19}, {19, 20}, {14, 21}, {11, 22}, {22, 23}, {11, 24}};
    idx = {0,  1,  14, 15, 22, 23, 16, 17, 18, 19, 24, 25, 26, 27, 6,  7,  2,  3,  4,  5,  8,  9,  10, 11, 12, 13,
           30, 31, 32, 33, 36, 37, 34, 35, 38, 39, 20, 21, 28, 29, 40, 41, 42, 43, 44, 45, 46, 47, 48, 49, 50, 51};
  } else {
    l.parts = 18;
    l.limbs = {{1, 2},   {1, 5},   {2, 3}, {3, 4},  {5, 6},   {6, 7},  {1, 8},   {8, 9},  {9, 10}, {1, 11},
               {11, 12}, {12, 13}, {1, 0}, {0, 14}, {14, 16}, {0, 15}, {15, 17}, {2, 16}, {5, 17}};
    idx = {12, 13, 20, 21, 14, 15, 16, 17, 22, 23, 24, 25, 0,  1,  2,  3,  4,  5,  6,
           7,  8,  9,  10, 11, 28, 29, 30, 31, 34, 35, 32, 33, 36, 37, 18, 19, 26, 27};
  }
  for (std::size_t i = 0; i + 1 < idx.size(); i += 2) l.paf_channels.push_back({idx[i], idx[i + 1]});
  return l;
}

std::vector<Peak> findPeaks(const cv::Mat& map, double threshold) {
  std::vector<Peak> peaks;
  for (int y = 0; y < map.rows; ++y) {
    const float* row = map.ptr<float>(y);
    for (int x = 0; x < map.cols; ++x) {
      const float v = row[x];
      if (v < threshold) continue;
      bool is_max = true;
      for (int dy = -1; dy <= 1 && is_max; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          if (!dx && !dy) continue;
          const int yy = y + dy, xx = x + dx;
          if (yy < 0 || xx < 0 || yy >= map.rows || xx >= map.cols) continue;
          const float w = map.at<float>(yy, xx);
          // Ties go to the first pixel in scan order, so a flat top gives one peak.
          if (w > v || (w == v && (dy < 0 || (dy == 0 && dx < 0)))) {
            is_max = false;
            break;
          }
        }
      if (!is_max) continue;
      // Sub-pixel position: centroid of the 3x3 neighbourhood.
      double sx = 0, sy = 0, sw = 0;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const int yy = y + dy, xx = x + dx;
          if (yy < 0 || xx < 0 || yy >= map.rows || xx >= map.cols) continue;
          const double w = std::max(0.0f, map.at<float>(yy, xx));
          sx += w * xx;
          sy += w * yy;
          sw += w;
        }
      peaks.push_back({sw > 0 ? sx / sw : x, sw > 0 ? sy / sw : y, v});
    }
  }
  return peaks;
}

}  // namespace

const OpenPoseLayout& openPoseLayout(KeypointFormat format) {
  static const OpenPoseLayout body25 = makeLayout(KeypointFormat::kBody25);
  static const OpenPoseLayout coco18 = makeLayout(KeypointFormat::kCoco18);
  if (format == KeypointFormat::kBody25) return body25;
  if (format == KeypointFormat::kCoco18) return coco18;
  throw ConfigError("OpenPose models are BODY_25 or COCO (18 parts), got " + formatInfo(format).name);
}

std::vector<DetectedPose> decodeOpenPose(const std::vector<cv::Mat>& maps, const OpenPoseLayout& layout, double scale_x,
                                         double scale_y, const OpenPoseDecoderOptions& o) {
  if (static_cast<int>(maps.size()) != layout.channelCount())
    throw InputError("OpenPose decoder: a " + formatInfo(layout.format).name + " model has " +
                     std::to_string(layout.channelCount()) + " output channels, got " + std::to_string(maps.size()));
  for (const cv::Mat& m : maps)
    if (m.type() != CV_32FC1 || m.size() != maps.front().size() || m.empty())
      throw InputError("OpenPose decoder: every channel must be a non-empty CV_32FC1 map of one size");
  const int rows = maps.front().rows, cols = maps.front().cols;

  std::vector<std::vector<Peak>> peaks(layout.parts);
  for (int p = 0; p < layout.parts; ++p) peaks[p] = findPeaks(maps[p], o.peak_threshold);

  const int paf0 = layout.parts + 1;
  const int samples = std::max(2, o.paf_samples);
  std::vector<Candidate> people;
  for (std::size_t l = 0; l < layout.limbs.size(); ++l) {
    const auto [a, b] = layout.limbs[l];
    const cv::Mat& paf_x = maps[paf0 + layout.paf_channels[l].first];
    const cv::Mat& paf_y = maps[paf0 + layout.paf_channels[l].second];
    // Score every candidate connection by the PAF's agreement with its direction.
    std::vector<std::tuple<double, int, int>> connections;  // score, peak in a, peak in b
    for (int i = 0; i < static_cast<int>(peaks[a].size()); ++i)
      for (int j = 0; j < static_cast<int>(peaks[b].size()); ++j) {
        const Peak &pa = peaks[a][i], &pb = peaks[b][j];
        const double dx = pb.x - pa.x, dy = pb.y - pa.y;
        const double norm = std::hypot(dx, dy);
        if (norm < 1e-6) continue;
        const double ux = dx / norm, uy = dy / norm;
        double sum = 0.0;
        int passed = 0;
        for (int s = 0; s < samples; ++s) {
          const double t = double(s) / (samples - 1);
          const int sx = std::clamp(int(std::lround(pa.x + t * dx)), 0, cols - 1);
          const int sy = std::clamp(int(std::lround(pa.y + t * dy)), 0, rows - 1);
          const double v = paf_x.at<float>(sy, sx) * ux + paf_y.at<float>(sy, sx) * uy;
          sum += v;
          if (v > o.paf_threshold) ++passed;
        }
        // Long connections are penalised (a limb is rarely longer than half the image).
        const double score = sum / samples + std::min(0.0, 0.5 * rows / norm - 1.0);
        if (passed >= o.min_sample_fraction * samples && score > 0.0) connections.emplace_back(score, i, j);
      }
    std::sort(connections.begin(), connections.end(),
              [](const auto& x, const auto& y) { return std::get<0>(x) > std::get<0>(y); });
    std::vector<bool> used_a(peaks[a].size(), false), used_b(peaks[b].size(), false);
    for (const auto& [score, i, j] : connections) {
      if (used_a[i] || used_b[j]) continue;
      used_a[i] = used_b[j] = true;
      // Join into the people that already hold either end.
      int with_a = -1, with_b = -1;
      for (int p = 0; p < static_cast<int>(people.size()); ++p) {
        if (people[p].part_peak[a] == i) with_a = p;
        if (people[p].part_peak[b] == j) with_b = p;
      }
      if (with_a >= 0 && with_b >= 0 && with_a != with_b) {
        Candidate& x = people[with_a];
        Candidate& y = people[with_b];
        bool disjoint = true;
        for (int p = 0; p < layout.parts; ++p)
          if (x.part_peak[p] >= 0 && y.part_peak[p] >= 0) disjoint = false;
        if (disjoint) {
          for (int p = 0; p < layout.parts; ++p)
            if (y.part_peak[p] >= 0) x.part_peak[p] = y.part_peak[p];
          x.score += y.score + score;
          x.count += y.count;
          people.erase(people.begin() + with_b);
        }
      } else if (with_a >= 0 || with_b >= 0) {
        Candidate& x = people[with_a >= 0 ? with_a : with_b];
        if (x.part_peak[a] < 0) {
          x.part_peak[a] = i;
          x.score += peaks[a][i].score;
          ++x.count;
        }
        if (x.part_peak[b] < 0) {
          x.part_peak[b] = j;
          x.score += peaks[b][j].score;
          ++x.count;
        }
        x.score += score;
      } else {
        Candidate c;
        c.part_peak.assign(layout.parts, -1);
        c.part_peak[a] = i;
        c.part_peak[b] = j;
        c.score = peaks[a][i].score + peaks[b][j].score + score;
        c.count = 2;
        people.push_back(c);
      }
    }
  }

  std::vector<DetectedPose> out;
  for (const Candidate& c : people) {
    if (c.count < o.min_parts || c.score / c.count < o.min_mean_score) continue;
    std::vector<Keypoint> points(layout.parts);
    for (int p = 0; p < layout.parts; ++p)
      if (c.part_peak[p] >= 0) {
        const Peak& k = peaks[p][c.part_peak[p]];
        points[p] = {k.x * scale_x, k.y * scale_y, std::clamp(k.score, 1e-3, 1.0)};
      }
    DetectedPose d;
    d.keypoints = toBody25(layout.format, points);
    d.score = std::min(1.0, c.score / (2.0 * layout.parts));
    out.push_back(d);
  }
  return out;
}

}  // namespace diffusion_facilitator
