// What a person looks like to someone watching the pipeline (rviz markers, the annotated 360-degree view, the
// tf frame of each person): where a person is seen, their label and colour, their skeleton on a sphere
// around the camera, and which shown people have left. No ROS here: the ROS layer turns these into messages.
// Where a person is, as one direction, is pose_tracker.h's personCentre (seam-safe: a mean of directions).
#pragma once

#include <array>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "diffusion_facilitator/core/pose/keypoint.h"

namespace diffusion_facilitator {

class EquirectGeometry;

// Whose skeleton is shown: the pose estimator's people by role, and the policy's generated facilitator (the
// robot's own pose in closed loop), which is nobody the camera sees.
enum class ShownKind { kParticipant, kUnknown, kObservedFacilitator, kGeneratedFacilitator };

ShownKind shownKind(const Person& person);
// "participant 3", "facilitator", "generated facilitator", "untracked"
std::string shownLabel(const Person& person, ShownKind kind);
// RGB in 0..1; the facilitator, observed or generated, has its own colour.
std::array<float, 3> shownColour(ShownKind kind);

// A skeleton as points on a sphere of `radius` metres around the camera (camera frame: x forward at azimuth
// 0, y left, z up; equirect_geometry.h), one per valid keypoint, the bones as pairs of indices into them.
struct SphereSkeleton {
  std::vector<Eigen::Vector3d> joints;
  std::vector<std::pair<int, int>> bones;
  Eigen::Vector3d label_position = Eigen::Vector3d::Zero();  // above the head
};
SphereSkeleton skeletonOnSphere(const Person& person, const EquirectGeometry& frame, double radius);

// The marker key of a shown person: a tracked person keeps theirs (its track id); an untracked one gets the
// next free key of the frame from a range no track id uses; the generated facilitator has its own.
int shownKey(const Person& person, ShownKind kind, int untracked_index);

// The keys shown last time and not now: what a viewer must delete. update() returns them and remembers the
// current set.
class ShownLedger {
 public:
  std::vector<int> update(const std::set<int>& shown_now);
  const std::set<int>& shown() const { return shown_; }

 private:
  std::set<int> shown_;
};

// The frame downscaled to `width` (height width / 2) with everyone's skeleton drawn over it and their label
// beside their anchor. Throws InputError if the frame is empty or not BGR, or the width is not positive.
cv::Mat annotatePeople(const cv::Mat& frame_bgr, const PeopleFrame& people, int width);

}  // namespace diffusion_facilitator
