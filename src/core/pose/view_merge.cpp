#include "diffusion_facilitator/core/pose/view_merge.h"

#include <algorithm>
#include <limits>
#include <set>

namespace diffusion_facilitator {
namespace {

Eigen::Vector2d xy(const Keypoint& k) { return {k.x, k.y}; }

struct Cluster {
  ViewPerson fused;  // fused keypoints; centrality/score of the winning copies
  std::set<int> views;
  double extent = 0.0;
};

// Median angle between the shared keypoints of two poses; +inf if fewer than `min_shared` are shared.
double sharedDistance(const EquirectGeometry& g, const Body25Pose& a, const Body25Pose& b, int min_shared) {
  std::vector<double> d;
  for (int k = 0; k < 25; ++k)
    if (a[k].valid() && b[k].valid()) d.push_back(g.angularDistance(xy(a[k]), xy(b[k])));
  if (static_cast<int>(d.size()) < min_shared) return std::numeric_limits<double>::infinity();
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  return d[d.size() / 2];
}

}  // namespace

double angularExtent(const EquirectGeometry& geometry, const Body25Pose& pose) {
  double extent = 0.0;
  for (int i = 0; i < 25; ++i)
    for (int j = i + 1; j < 25; ++j)
      if (pose[i].valid() && pose[j].valid())
        extent = std::max(extent, geometry.angularDistance(xy(pose[i]), xy(pose[j])));
  return extent;
}

std::vector<MergedPerson> mergeViewPeople(const EquirectGeometry& geometry, const std::vector<ViewPerson>& people,
                                          const ViewMergeOptions& options) {
  std::vector<Cluster> clusters;
  for (const ViewPerson& p : people) {
    if (std::none_of(p.keypoints.begin(), p.keypoints.end(), [](const Keypoint& k) { return k.valid(); })) continue;
    Cluster c;
    c.fused = p;
    c.views = {p.view};
    c.extent = angularExtent(geometry, p.keypoints);
    clusters.push_back(c);
  }
  // Repeatedly merge the closest compatible pair.
  while (true) {
    double best = std::numeric_limits<double>::infinity();
    int best_i = -1, best_j = -1;
    for (std::size_t i = 0; i < clusters.size(); ++i)
      for (std::size_t j = i + 1; j < clusters.size(); ++j) {
        bool disjoint = true;
        for (int v : clusters[j].views)
          if (clusters[i].views.count(v)) disjoint = false;
        if (!disjoint) continue;
        const double d = sharedDistance(geometry, clusters[i].fused.keypoints, clusters[j].fused.keypoints,
                                        options.min_shared_keypoints);
        const double limit = std::max(options.max_angle,
                                      options.max_relative_distance * std::max(clusters[i].extent, clusters[j].extent));
        if (d <= limit && d / limit < best) {
          best = d / limit;
          best_i = static_cast<int>(i);
          best_j = static_cast<int>(j);
        }
      }
    if (best_i < 0) break;
    Cluster& a = clusters[best_i];
    const Cluster& b = clusters[best_j];
    for (int k = 0; k < 25; ++k) {
      const double qa = a.fused.keypoints[k].confidence * a.fused.centrality[k];
      const double qb = b.fused.keypoints[k].confidence * b.fused.centrality[k];
      if (b.fused.keypoints[k].valid() && (!a.fused.keypoints[k].valid() || qb > qa)) {
        a.fused.keypoints[k] = b.fused.keypoints[k];
        a.fused.centrality[k] = b.fused.centrality[k];
      }
    }
    a.fused.score = std::max(a.fused.score, b.fused.score);
    a.views.insert(b.views.begin(), b.views.end());
    a.extent = angularExtent(geometry, a.fused.keypoints);
    clusters.erase(clusters.begin() + best_j);
  }
  std::vector<MergedPerson> out;
  for (const Cluster& c : clusters) {
    MergedPerson m;
    m.keypoints = c.fused.keypoints;
    m.score = c.fused.score;
    m.views.assign(c.views.begin(), c.views.end());
    out.push_back(m);
  }
  return out;
}

}  // namespace diffusion_facilitator
