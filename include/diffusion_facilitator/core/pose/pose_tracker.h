// Stable ids for the people of successive frames, and the facilitator role. People sit around the camera,
// so a person's azimuth changes little between frames: detections are matched to tracks by the angle
// between their centres plus the mean angle between their shared keypoints (skeleton distance), greedily,
// closest pair first. A track survives `max_gap` seconds without a detection, so a person missed for a few
// frames keeps the id and the role.
#pragma once

#include <optional>
#include <vector>

#include "diffusion_facilitator/core/config/config_node.h"
#include "diffusion_facilitator/core/pose/equirect_geometry.h"
#include "diffusion_facilitator/core/pose/keypoint.h"

namespace diffusion_facilitator {

struct PoseTrackerOptions {
  double max_match_angle = 0.35;  // radians: a detection further than this from every track starts a new one
  double skeleton_weight = 1.0;   // weight of the skeleton distance against the centre distance
  double max_gap = 1.0;           // seconds a track is kept without detections
  // The facilitator: by seat (azimuth of where they sit, radians) or by track id; at most one is set.
  std::optional<double> facilitator_azimuth;
  double facilitator_azimuth_tolerance = 0.5;  // radians around the seat
  std::optional<int> facilitator_id;
};

class PoseTracker {
 public:
  // Throws ConfigError if both facilitator_azimuth and facilitator_id are set or a value is out of range.
  explicit PoseTracker(const PoseTrackerOptions& options);

  // Assigns ids and roles to frame.people (in place) and returns the frame. Stamps must not decrease
  // (InputError); a frame of another image size resets the tracks.
  PeopleFrame update(PeopleFrame frame);
  void reset();

  struct Track {
    int id = -1;
    Body25Pose keypoints{};
    Eigen::Vector3d centre = Eigen::Vector3d::UnitX();  // mean viewing direction of the valid keypoints
    double last_seen = 0.0;
  };
  const std::vector<Track>& tracks() const { return tracks_; }
  // The facilitator's track id, or -1 while nobody has the role.
  int facilitatorId() const { return facilitator_track_; }

 private:
  double matchCost(const EquirectGeometry& g, const Track& track, const Person& person,
                   const Eigen::Vector3d& centre) const;

  PoseTrackerOptions options_;
  std::vector<Track> tracks_;
  int next_id_ = 0;
  int facilitator_track_ = -1;
  double last_stamp_ = -1e300;
  int width_ = 0, height_ = 0;
};

// Mean viewing direction of a person's valid keypoints (unit); nullopt if none is valid.
std::optional<Eigen::Vector3d> personCentre(const EquirectGeometry& geometry, const Body25Pose& pose);

// The `tracking` section of the pose configuration (enabled is read by the caller). Unknown keys and bad
// values are ConfigErrors naming the key.
PoseTrackerOptions trackerOptionsFromConfig(const ConfigNode& tracking);

}  // namespace diffusion_facilitator
