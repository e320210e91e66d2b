#include "diffusion_facilitator/core/pose/recorded_people_filter.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/pose/equirect_geometry.h"
#include "diffusion_facilitator/core/pose/pose_tracker.h"

namespace diffusion_facilitator {

KeypointCheck checkRecordedKeypoint(Keypoint& k, const EquirectGeometry& frame) {
  if (k.confidence == 0.0) return KeypointCheck::kKept;  // missing, whatever its coordinates say
  // Confidences are probabilities; a writer's float rounding may step just past 0 or 1.
  constexpr double kRounding = 1e-6;
  if (std::isfinite(k.confidence) && k.confidence < 0.0 && k.confidence >= -kRounding) {
    k = Keypoint{};
    return KeypointCheck::kKept;
  }
  const double w = frame.width(), h = frame.height();
  // Pixel centres are at integers, so the frame covers [-0.5, H - 0.5) vertically.
  const bool usable = std::isfinite(k.x) && std::isfinite(k.y) && std::isfinite(k.confidence) && k.confidence > 0.0 &&
                      k.confidence <= 1.0 + kRounding && k.y >= -0.5 && k.y < h - 0.5 && k.x >= -w && k.x < 2.0 * w;
  if (!usable) {
    k = Keypoint{};
    return KeypointCheck::kDropped;
  }
  if (k.x < 0.0 || k.x >= w) {
    // A keypoint just past the seam, as a detector on a sub-view straddling it may report.
    k.x = frame.wrapX(k.x);
    return KeypointCheck::kWrapped;
  }
  return KeypointCheck::kKept;
}

RecordedPeopleOptions RecordedPeopleOptions::fromPoseConfig(const ConfigNode& pose_config) {
  RecordedPeopleOptions o;
  const ConfigNode tracking = pose_config.child("tracking");
  if (tracking.getBool("enabled", false)) o.tracking = trackerOptionsFromConfig(tracking);
  return o;
}

RecordedPeopleFilter::RecordedPeopleFilter(const RecordedPeopleOptions& options) : options_(options) {
  if (options_.default_width <= 0 || options_.default_height <= 0)
    throw ConfigError("recorded people: the default image size must be positive, got " +
                      std::to_string(options_.default_width) + "x" + std::to_string(options_.default_height));
  if (options_.tracking) tracker_.emplace(*options_.tracking);
}

PeopleFrame RecordedPeopleFilter::filter(PeopleFrame frame) {
  report_ = {};
  if (!std::isfinite(frame.stamp)) throw InputError("recorded people: the frame's stamp is not finite");
  if (frame.image_width <= 0 || frame.image_height <= 0) {
    frame.image_width = options_.default_width;
    frame.image_height = options_.default_height;
    report_.default_size = true;
  }
  const int w = frame.image_width, h = frame.image_height;
  if (options_.require_equirect && std::abs(w - 2 * h) > 2)
    throw InputError("recorded people: keypoints in a " + std::to_string(w) + "x" + std::to_string(h) +
                     " frame, but an equirectangular frame is twice as wide as high");
  const EquirectGeometry geometry(w, h);

  for (Person& person : frame.people) {
    for (Keypoint& k : person.keypoints) {
      const KeypointCheck c = checkRecordedKeypoint(k, geometry);
      if (c == KeypointCheck::kDropped) ++report_.dropped_keypoints;
      if (c == KeypointCheck::kWrapped) ++report_.wrapped_keypoints;
    }
  }
  const auto before = frame.people.size();
  frame.people.erase(
      std::remove_if(frame.people.begin(), frame.people.end(), [](const Person& p) { return p.validCount() == 0; }),
      frame.people.end());
  report_.dropped_people = static_cast<int>(before - frame.people.size());

  if (tracker_) {
    if (frame.stamp < last_stamp_) tracker_->reset();
    frame = tracker_->update(std::move(frame));
  } else {
    bool seen = false;
    for (Person& p : frame.people) {
      if (p.role != Role::kFacilitator) continue;
      if (seen) {
        p.role = Role::kParticipant;
        ++report_.demoted_facilitators;
      }
      seen = true;
    }
  }
  last_stamp_ = frame.stamp;
  return frame;
}

}  // namespace diffusion_facilitator
