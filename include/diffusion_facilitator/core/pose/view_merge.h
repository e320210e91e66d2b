// Merging the people found in overlapping perspective sub-views of one equirectangular frame. A person
// near the edge of a view (or across the frame's seam) is found in two neighbouring views; both copies,
// mapped back to the frame, lie on the same viewing directions, so they are matched by the angular distance
// of their shared keypoints and fused into one person.
#pragma once

#include <vector>

#include "diffusion_facilitator/core/pose/equirect_geometry.h"
#include "diffusion_facilitator/core/pose/keypoint.h"

namespace diffusion_facilitator {

// One person as found in one view, keypoints already mapped to frame pixels.
struct ViewPerson {
  int view = 0;
  Body25Pose keypoints{};  // frame pixels
  // Per keypoint: how far inside its view it was found, 0 at the view's border, 1 at its centre (a keypoint
  // near a view's edge is more often cut off or distorted, so the more central copy wins).
  std::array<double, 25> centrality{};
  double score = 0.0;
};

struct ViewMergeOptions {
  // Two copies are one person when their shared keypoints lie within this fraction of the person's angular
  // size (the larger of the two copies' extents), median over the shared keypoints...
  double max_relative_distance = 0.25;
  // ...or within this absolute angle (radians), whichever is larger.
  double max_angle = 0.035;
  int min_shared_keypoints = 3;
};

struct MergedPerson {
  Body25Pose keypoints{};
  double score = 0.0;
  std::vector<int> views;  // the views it was found in
};

// Greedy agglomeration, most similar pair first; two copies from the same view are never merged (the
// network already told them apart). For every keypoint the copy with the highest confidence x centrality
// is kept.
std::vector<MergedPerson> mergeViewPeople(const EquirectGeometry& geometry, const std::vector<ViewPerson>& people,
                                          const ViewMergeOptions& options);

// Angular extent of a pose: the largest angle between two of its valid keypoints (radians); 0 if < 2 valid.
double angularExtent(const EquirectGeometry& geometry, const Body25Pose& pose);

}  // namespace diffusion_facilitator
