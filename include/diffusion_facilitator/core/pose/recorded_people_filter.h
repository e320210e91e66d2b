// Keypoints that arrive already extracted, as People messages (a keypoints topic in a bag, or another
// pose system's output), checked and tidied the way the pose backends' own output is, so that the policy
// and the retargeting cannot tell them apart: a frame in another pixel space than equirectangular is
// refused, non-finite or out-of-frame keypoints become missing, x is wrapped across the seam, people with
// no keypoint left are dropped, a second "facilitator" becomes a participant, and ids and roles are kept
// (or, if asked, re-tracked: a recording made without roles).
#pragma once

#include <optional>

#include "diffusion_facilitator/core/config/config_node.h"
#include "diffusion_facilitator/core/pose/equirect_geometry.h"
#include "diffusion_facilitator/core/pose/frame_size.h"
#include "diffusion_facilitator/core/pose/keypoint.h"
#include "diffusion_facilitator/core/pose/pose_tracker.h"

namespace diffusion_facilitator {

// What checkRecordedKeypoint did to one keypoint.
enum class KeypointCheck { kKept, kWrapped, kDropped };

// The one rule for keypoints that did not come from our own pose backends (People messages online, OpenPose
// JSON files offline through Session::open), so that a single absurd number cannot reach the models. In
// place, for a keypoint of `frame`'s pixel space:
//  - dropped (becomes Keypoint{}, i.e. missing): a non-finite coordinate or confidence, a confidence
//    outside [0, 1] beyond rounding, y outside the frame ([-0.5, H - 0.5)), or x more than one frame width
//    beyond it (outside [-W, 2W));
//  - wrapped: x outside [0, W) but within that reach, brought back across the seam (a detector on a
//    sub-view straddling the seam reports such points);
//  - kept: everything else, including a missing keypoint (confidence 0, or negative by rounding only).
KeypointCheck checkRecordedKeypoint(Keypoint& k, const EquirectGeometry& frame);

struct RecordedPeopleOptions {
  int default_width = kDefaultFrameWidth;  // pixel space of a frame that does not say its own (image size 0)
  int default_height = kDefaultFrameHeight;
  bool require_equirect = true;                // refuse frames whose width is not twice their height
  std::optional<PoseTrackerOptions> tracking;  // set: ids and roles are reassigned by the tracker

  // From a pose configuration's root (config/pose.yaml): its `tracking` section, off unless
  // `tracking.enabled` is true (recorded keypoints come with their ids and roles).
  static RecordedPeopleOptions fromPoseConfig(const ConfigNode& pose_config);
};

// What the last filter() call changed, for the caller's warnings.
struct RecordedPeopleReport {
  int dropped_keypoints = 0;     // checkRecordedKeypoint: non-finite, confidence outside [0, 1], outside the frame
  int wrapped_keypoints = 0;     // x outside [0, W) brought back across the seam
  int dropped_people = 0;        // nobody left after the checks
  int demoted_facilitators = 0;  // more than one person said to be the facilitator
  bool default_size = false;     // the frame had no image size; the default was used
};

class RecordedPeopleFilter {
 public:
  // Throws ConfigError for a default size that is not positive or tracker options out of range.
  explicit RecordedPeopleFilter(const RecordedPeopleOptions& options);

  // The frame to pass on. Throws InputError for a frame that cannot be used (a pixel space that is not
  // equirectangular, a non-finite stamp); the caller skips it. A stamp earlier than the last one (a bag
  // played in a loop) restarts the tracks.
  PeopleFrame filter(PeopleFrame frame);
  const RecordedPeopleReport& lastReport() const { return report_; }

 private:
  RecordedPeopleOptions options_;
  std::optional<PoseTracker> tracker_;
  double last_stamp_ = -1e300;
  RecordedPeopleReport report_;
};

}  // namespace diffusion_facilitator
