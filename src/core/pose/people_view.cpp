#include "diffusion_facilitator/core/pose/people_view.h"

#include <cmath>

#include <opencv2/imgproc.hpp>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/pose/equirect_geometry.h"
#include "diffusion_facilitator/core/pose/keypoint_formats.h"
#include "diffusion_facilitator/core/pose/pose_plot.h"
#include "diffusion_facilitator/core/pose/pose_tracker.h"

namespace diffusion_facilitator {
namespace {

// Keys of people without a track id, and of the generated facilitator: far above any track id a session gets.
constexpr int kUntrackedKeyBase = 1000000;
constexpr int kGeneratedFacilitatorKey = 2000000;

}  // namespace

ShownKind shownKind(const Person& person) {
  switch (person.role) {
    case Role::kFacilitator:
      return ShownKind::kObservedFacilitator;
    case Role::kParticipant:
      return ShownKind::kParticipant;
    case Role::kUnknown:
      break;
  }
  return ShownKind::kUnknown;
}

std::string shownLabel(const Person& person, ShownKind kind) {
  switch (kind) {
    case ShownKind::kGeneratedFacilitator:
      return "generated facilitator";
    case ShownKind::kObservedFacilitator:
      return person.id >= 0 ? "facilitator " + std::to_string(person.id) : "facilitator";
    case ShownKind::kParticipant:
    case ShownKind::kUnknown:
      break;
  }
  const std::string what = kind == ShownKind::kParticipant ? "participant" : "person";
  return person.id >= 0 ? what + " " + std::to_string(person.id) : "untracked " + what;
}

std::array<float, 3> shownColour(ShownKind kind) {
  switch (kind) {
    case ShownKind::kParticipant:
      return {0.20f, 0.55f, 1.00f};  // blue
    case ShownKind::kObservedFacilitator:
      return {1.00f, 0.55f, 0.00f};  // orange
    case ShownKind::kGeneratedFacilitator:
      return {0.90f, 0.10f, 0.80f};  // magenta
    case ShownKind::kUnknown:
      break;
  }
  return {0.6f, 0.6f, 0.6f};
}

SphereSkeleton skeletonOnSphere(const Person& person, const EquirectGeometry& frame, double radius) {
  if (!(radius > 0.0)) throw InputError("the skeleton sphere's radius must be positive");
  SphereSkeleton s;
  std::array<int, kBody25Count> index{};
  index.fill(-1);
  Eigen::Vector3d top = Eigen::Vector3d::Zero();
  double top_z = -1e300;
  for (int j = 0; j < kBody25Count; ++j) {
    const Keypoint& k = person.keypoints[static_cast<std::size_t>(j)];
    if (!k.valid()) continue;
    index[static_cast<std::size_t>(j)] = static_cast<int>(s.joints.size());
    s.joints.push_back(frame.pixelToDirection(k.x, k.y) * radius);
    if (s.joints.back().z() > top_z) {
      top_z = s.joints.back().z();
      top = s.joints.back();
    }
  }
  for (const LimbPair& limb : body25DrawnLimbs()) {
    const int a = index[static_cast<std::size_t>(limb.first)];
    const int b = index[static_cast<std::size_t>(limb.second)];
    if (a >= 0 && b >= 0) s.bones.emplace_back(a, b);
  }
  // The label floats a little above the highest point (10% of the radius).
  if (!s.joints.empty()) s.label_position = top + Eigen::Vector3d(0.0, 0.0, 0.1 * radius);
  return s;
}

int shownKey(const Person& person, ShownKind kind, int untracked_index) {
  if (kind == ShownKind::kGeneratedFacilitator) return kGeneratedFacilitatorKey;
  if (person.id >= 0 && person.id < kUntrackedKeyBase) return person.id;
  return kUntrackedKeyBase + untracked_index;
}

std::vector<int> ShownLedger::update(const std::set<int>& shown_now) {
  std::vector<int> gone;
  for (int key : shown_)
    if (shown_now.count(key) == 0) gone.push_back(key);
  shown_ = shown_now;
  return gone;
}

cv::Mat annotatePeople(const cv::Mat& frame_bgr, const PeopleFrame& people, int width) {
  if (frame_bgr.empty() || frame_bgr.type() != CV_8UC3) throw InputError("the annotated view needs a BGR frame");
  if (width <= 0) throw InputError("the annotated view's width must be positive");
  cv::Mat view;
  cv::resize(frame_bgr, view, cv::Size(width, std::max(1, width / 2)), 0.0, 0.0, cv::INTER_AREA);
  PeopleFrame scaled = people;
  if (scaled.image_width <= 0 || scaled.image_height <= 0) {
    scaled.image_width = frame_bgr.cols;
    scaled.image_height = frame_bgr.rows;
  }
  PosePlotOptions options;
  options.limb_thickness = std::max(1, width / 320);
  options.joint_radius = std::max(1, width / 320);
  drawPeople(view, scaled, options);
  const EquirectGeometry geometry(scaled.image_width, scaled.image_height);
  const double sx = static_cast<double>(view.cols) / scaled.image_width;
  const double sy = static_cast<double>(view.rows) / scaled.image_height;
  const double font_scale = std::max(0.3, width / 1600.0);
  for (const Person& p : scaled.people) {
    const auto centre = personCentre(geometry, p.keypoints);
    if (!centre) continue;
    const Eigen::Vector2d px = geometry.directionToPixel(*centre);
    const ShownKind kind = shownKind(p);
    const std::array<float, 3> rgb = shownColour(kind);
    const cv::Scalar colour(255.0 * rgb[2], 255.0 * rgb[1], 255.0 * rgb[0]);
    const cv::Point at(static_cast<int>(std::lround(px.x() * sx)), static_cast<int>(std::lround(px.y() * sy)));
    cv::putText(view, shownLabel(p, kind), at, cv::FONT_HERSHEY_SIMPLEX, font_scale, cv::Scalar(0, 0, 0), 3,
                cv::LINE_AA);
    cv::putText(view, shownLabel(p, kind), at, cv::FONT_HERSHEY_SIMPLEX, font_scale, colour, 1, cv::LINE_AA);
  }
  return view;
}

}  // namespace diffusion_facilitator
