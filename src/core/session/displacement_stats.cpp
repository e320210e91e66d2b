#include "diffusion_facilitator/core/session/displacement_stats.h"

#include <algorithm>
#include <cmath>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/pose/equirect_geometry.h"
#include "diffusion_facilitator/core/session/session.h"

namespace diffusion_facilitator {

DisplacementAccumulator::DisplacementAccumulator(int image_width, int joint)
    : image_width_(image_width), joint_(joint) {
  if (image_width <= 0) throw InputError("DisplacementAccumulator: image width must be positive");
  if (joint < 0 || joint >= kBody25Count) throw InputError("DisplacementAccumulator: joint must be a BODY_25 index");
}

void DisplacementAccumulator::add(const PeopleFrame& frame) {
  ++frames_;
  const Person* f = frame.facilitator();
  if (f == nullptr) {
    have_previous_ = false;
    return;
  }
  const Keypoint& k = f->keypoints[joint_];
  if (have_previous_ && previous_id_ == f->id && previous_.valid() && k.valid()) {
    // Seam-aware: a wrist that crosses x = 0 moves a few pixels, not a frame width.
    double dx = std::fmod(k.x - previous_.x, static_cast<double>(image_width_));
    if (dx > image_width_ / 2.0) dx -= image_width_;
    if (dx <= -image_width_ / 2.0) dx += image_width_;
    const double d = std::hypot(dx, k.y - previous_.y);
    ++n_;
    const double delta = d - mean_;
    mean_ += delta / static_cast<double>(n_);
    m2_ += delta * (d - mean_);
    min_ = n_ == 1 ? d : std::min(min_, d);
    max_ = n_ == 1 ? d : std::max(max_, d);
    displacements_.push_back(d);
    displacement_frames_.push_back(frames_ - 1);
  }
  have_previous_ = true;
  previous_id_ = f->id;
  previous_ = k;
}

DisplacementStats DisplacementAccumulator::stats() const {
  DisplacementStats s;
  s.frames = frames_;
  s.pairs = n_;
  s.mean = mean_;
  s.stddev = n_ > 1 ? std::sqrt(m2_ / static_cast<double>(n_ - 1)) : 0.0;
  s.min = min_;
  s.max = max_;
  if (!displacements_.empty()) {
    std::vector<double> sorted = displacements_;
    std::sort(sorted.begin(), sorted.end());
    const std::size_t half = sorted.size() / 2;
    s.median = sorted.size() % 2 == 1 ? sorted[half] : 0.5 * (sorted[half - 1] + sorted[half]);
    const auto still = std::lower_bound(sorted.begin(), sorted.end(), kStillPxPerFrame) - sorted.begin();
    s.still_share = static_cast<double>(still) / static_cast<double>(sorted.size());
  }
  return s;
}

DisplacementStats facilitatorDisplacementStats(const Session& session, int joint, bool ground_truth) {
  return facilitatorDisplacements(session, joint, ground_truth).stats();
}

DisplacementAccumulator facilitatorDisplacements(const Session& session, int joint, bool ground_truth) {
  DisplacementAccumulator acc(session.info().image_width, joint);
  bool any_facilitator = false;
  for (std::int64_t i = 0; i < session.frameCount(); ++i) {
    const PeopleFrame& f = ground_truth ? session.groundTruth(i) : session.keypoints(i);
    any_facilitator = any_facilitator || f.facilitator() != nullptr;
    acc.add(f);
  }
  if (!any_facilitator && session.frameCount() > 0) {
    const YAML::Node& extra = session.info().extra;
    if (extra && extra["facilitator"] && extra["facilitator"].as<std::string>("") == "robot")
      throw InputError(session.folder() +
                       ": a robot sits in the facilitator's seat (facilitator: robot), so no frame "
                       "has a facilitator; rollout_policy writes the robot's generated facilitator into a session "
                       "that has one");
    throw InputError(session.folder() +
                     ": no facilitator in any frame (set facilitator_id in session.yaml, or "
                     "give the role in the keypoint files)");
  }
  return acc;
}

}  // namespace diffusion_facilitator
