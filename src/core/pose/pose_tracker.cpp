#include "diffusion_facilitator/core/pose/pose_tracker.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>

#include "diffusion_facilitator/core/config/field_table.h"
#include "diffusion_facilitator/core/errors.h"

namespace diffusion_facilitator {

std::optional<Eigen::Vector3d> personCentre(const EquirectGeometry& geometry, const Body25Pose& pose) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int n = 0;
  for (const Keypoint& k : pose)
    if (k.valid()) {
      sum += geometry.pixelToDirection(k.x, k.y);
      ++n;
    }
  if (n == 0 || sum.norm() < 1e-9) return std::nullopt;
  return sum.normalized();
}

PoseTracker::PoseTracker(const PoseTrackerOptions& options) : options_(options) {
  if (options.facilitator_azimuth && options.facilitator_id)
    throw ConfigError("tracking: set the facilitator by seat azimuth or by id, not both");
  if (!(options.max_match_angle > 0.0)) throw ConfigError("tracking: max_match_angle must be positive");
  if (!(options.max_gap >= 0.0)) throw ConfigError("tracking: max_gap must be >= 0 seconds");
  if (!(options.facilitator_azimuth_tolerance > 0.0))
    throw ConfigError("tracking: facilitator_azimuth_tolerance must be positive");
}

void PoseTracker::reset() {
  tracks_.clear();
  next_id_ = 0;
  facilitator_track_ = -1;
  last_stamp_ = -1e300;
}

double PoseTracker::matchCost(const EquirectGeometry& g, const Track& track, const Person& person,
                              const Eigen::Vector3d& centre) const {
  const double centre_angle = std::acos(std::clamp(track.centre.dot(centre), -1.0, 1.0));
  double skeleton = 0.0;
  int shared = 0;
  for (int k = 0; k < 25; ++k)
    if (track.keypoints[k].valid() && person.keypoints[k].valid()) {
      skeleton += g.angularDistance({track.keypoints[k].x, track.keypoints[k].y},
                                    {person.keypoints[k].x, person.keypoints[k].y});
      ++shared;
    }
  // Without shared keypoints only the centres speak.
  return shared > 0 ? (centre_angle + options_.skeleton_weight * skeleton / shared) / (1.0 + options_.skeleton_weight)
                    : centre_angle;
}

PeopleFrame PoseTracker::update(PeopleFrame frame) {
  if (frame.stamp < last_stamp_)
    throw InputError("tracking: frame stamps must not decrease (" + std::to_string(frame.stamp) + " after " +
                     std::to_string(last_stamp_) + ")");
  if (frame.image_width <= 0 || frame.image_height <= 0) throw InputError("tracking: the frame has no image size");
  if (frame.image_width != width_ || frame.image_height != height_) {
    reset();
    width_ = frame.image_width;
    height_ = frame.image_height;
  }
  last_stamp_ = frame.stamp;
  const EquirectGeometry g(width_, height_);

  // Tracks unseen for too long are gone (and with them a facilitator role, which is then re-assigned).
  tracks_.erase(std::remove_if(tracks_.begin(), tracks_.end(),
                               [&](const Track& t) { return frame.stamp - t.last_seen > options_.max_gap; }),
                tracks_.end());
  if (std::none_of(tracks_.begin(), tracks_.end(), [&](const Track& t) { return t.id == facilitator_track_; }))
    facilitator_track_ = -1;

  std::vector<std::optional<Eigen::Vector3d>> centres;
  for (const Person& p : frame.people) centres.push_back(personCentre(g, p.keypoints));

  // Greedy assignment, cheapest pair first.
  std::vector<std::tuple<double, int, int>> pairs;  // cost, track, person
  for (std::size_t t = 0; t < tracks_.size(); ++t)
    for (std::size_t p = 0; p < frame.people.size(); ++p) {
      if (!centres[p]) continue;
      const double cost = matchCost(g, tracks_[t], frame.people[p], *centres[p]);
      if (cost <= options_.max_match_angle) pairs.emplace_back(cost, int(t), int(p));
    }
  std::sort(pairs.begin(), pairs.end());
  std::vector<int> person_track(frame.people.size(), -1);
  std::vector<bool> track_used(tracks_.size(), false);
  for (const auto& [cost, t, p] : pairs) {
    if (track_used[t] || person_track[p] >= 0) continue;
    track_used[t] = true;
    person_track[p] = t;
  }
  for (std::size_t p = 0; p < frame.people.size(); ++p) {
    if (!centres[p]) continue;
    if (person_track[p] < 0) {
      Track t;
      t.id = next_id_++;
      tracks_.push_back(t);
      person_track[p] = static_cast<int>(tracks_.size()) - 1;
    }
    Track& t = tracks_[person_track[p]];
    t.keypoints = frame.people[p].keypoints;
    t.centre = *centres[p];
    t.last_seen = frame.stamp;
    frame.people[p].id = t.id;
  }

  // The facilitator role: kept by its track for as long as the track lives.
  if (facilitator_track_ < 0) {
    if (options_.facilitator_id) {
      for (const Track& t : tracks_)
        if (t.id == *options_.facilitator_id) facilitator_track_ = t.id;
    } else if (options_.facilitator_azimuth) {
      const double seat = *options_.facilitator_azimuth;
      double best = options_.facilitator_azimuth_tolerance;
      for (std::size_t p = 0; p < frame.people.size(); ++p) {
        if (!centres[p]) continue;
        const double azimuth = std::atan2(-centres[p]->y(), centres[p]->x());
        const double off = std::abs(std::remainder(azimuth - seat, 2.0 * M_PI));
        if (off <= best) {
          best = off;
          facilitator_track_ = frame.people[p].id;
        }
      }
    }
  }
  const bool roles_known = options_.facilitator_id || options_.facilitator_azimuth;
  for (Person& p : frame.people) {
    if (p.id < 0) continue;
    p.role = p.id == facilitator_track_ ? Role::kFacilitator : (roles_known ? Role::kParticipant : Role::kUnknown);
  }
  return frame;
}

namespace {

// The facilitator's identification: by seat or by id (optional each, not both); angles in degrees.
const FieldTable<PoseTrackerOptions>& facilitatorFields() {
  using O = PoseTrackerOptions;
  constexpr double kDeg = M_PI / 180.0;
  static const auto table = FieldTable<O>()
                                .custom(
                                    "seat_azimuth_deg",
                                    [](const ConfigNode& f, O& o) {
                                      if (f.has("seat_azimuth_deg"))
                                        o.facilitator_azimuth =
                                            f.getDouble("seat_azimuth_deg", 0.0, -360.0, 360.0) * kDeg;
                                    },
                                    [](const O& o, YAML::Node& out) {
                                      if (o.facilitator_azimuth)
                                        out["seat_azimuth_deg"] = *o.facilitator_azimuth / kDeg;
                                    })
                                .custom(
                                    "id",
                                    [](const ConfigNode& f, O& o) {
                                      if (f.has("id"))
                                        o.facilitator_id = static_cast<int>(f.getInt("id", 0, 0, 1 << 30));
                                    },
                                    [](const O& o, YAML::Node& out) {
                                      if (o.facilitator_id) out["id"] = *o.facilitator_id;
                                    })
                                .angleDegrees("seat_tolerance_deg", &O::facilitator_azimuth_tolerance, 0.1, 180.0);
  return table;
}

// The `tracking` section; `enabled` is its caller's (the default depends on the backend).
const FieldTable<PoseTrackerOptions>& trackingFields() {
  using O = PoseTrackerOptions;
  static const auto table =
      FieldTable<O>()
          .known("enabled")
          .angleDegrees("max_match_angle_deg", &O::max_match_angle, 0.1, 180.0)
          .number("skeleton_weight", &O::skeleton_weight, 0.0, 100.0)
          .number("max_gap_s", &O::max_gap, 0.0, 3600.0)
          .custom(
              "facilitator", [](const ConfigNode& t, O& o) { facilitatorFields().readInto(t.child("facilitator"), o); },
              [](const O& o, YAML::Node& out) { out["facilitator"] = facilitatorFields().dump(o); });
  return table;
}

}  // namespace

PoseTrackerOptions trackerOptionsFromConfig(const ConfigNode& t) {
  const PoseTrackerOptions o = trackingFields().read(t);
  if (o.facilitator_azimuth && o.facilitator_id)
    throw ConfigError(t.child("facilitator").path() +
                      ": set either seat_azimuth_deg or id for the facilitator, not both");
  return o;
}

}  // namespace diffusion_facilitator
