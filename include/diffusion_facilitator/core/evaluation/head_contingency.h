// Does the facilitator's head follow the discussion? Measured directly, from a session's keypoints and its
// speaking timeline: over the first second of every participant's turn, the angle between the facilitator's
// head direction and the direction of the participant who has just taken the floor, and whether the head
// turned toward them at all. A policy that ignores what it sees (no motion, a random training chunk) cannot
// do better than chance here, whatever its motion statistics.
//
// Geometry. The seats lie on a circle around the camera and everyone faces its centre, so from the
// facilitator's seat the bearing of a seat whose azimuth differs by d (radians, in (-pi, pi]) is
// sign(d) * (pi - |d|) / 2 from straight ahead (the inscribed angle; positive: toward the facilitator's left,
// which is the image's +x side as the camera sees them). The head direction is the retargeter's head pan
// (SkeletonMapper: the nose's sideways offset from the neck, in shoulder widths, through asin with the
// retargeting's head_yaw_ratio; 0 is straight ahead). It saturates at +-90 degrees, which the simulated
// bodies reach when they look at a neighbour, so the angle is an ordinal measure (smaller is nearer), and
// whether the head is turned to the speaker's side at all is the robust one.
//
// Turns counted: participants' turns (not the facilitator's own) that start at least `window_s` before the
// session ends, whose speaker is at least `min_bearing_rad` off straight ahead (a speaker straight across
// cannot be looked "toward"), and in whose window the head was measurable in at least half the frames.
//
// Being turned to the speaker's side has a chance level: a head held turned to one side, or wandering at
// random, is "toward" about half the new speakers (those on that side). How far the head turned toward the
// speaker over the window has none: its pan at the window's end (the mean over its last `edge_s`) minus
// that at the turn's onset (its first `edge_s`), signed + toward the side the speaker lies on from where the
// head started. It is linear in the motion, so a head that does not move scores 0 and one that moves at
// random 0 on average however much it moves (a distance such as "how much nearer" would score random motion
// below 0, the more the more it moves); the human, who looks at the previous speaker until the floor
// changes, turns toward the new one at most turns.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "diffusion_facilitator/core/evaluation/block_bootstrap.h"
#include "diffusion_facilitator/core/pose/equirect_geometry.h"
#include "diffusion_facilitator/core/pose/keypoint.h"
#include "diffusion_facilitator/core/retarget/retarget_config.h"

namespace diffusion_facilitator {

class Session;

// Bearing (radians, + toward the facilitator's left) of the seat at `speaker_azimuth` seen from the seat at
// `facilitator_azimuth`, both in EquirectGeometry's convention.
double seatBearing(double facilitator_azimuth, double speaker_azimuth);

struct HeadContingencyOptions {
  double window_s = 1.0;                // the first second of a turn
  double min_bearing_rad = 0.26;        // 15 degrees
  double toward_threshold_rad = 0.087;  // 5 degrees: a turn of the head smaller than this is no turn
  double edge_s = 0.15;                 // the window's start and end, over which the head's pan is averaged
};

// One counted turn.
struct TurnOnsetHead {
  int speaker = -1;
  double start_s = 0.0;
  double bearing = 0.0;        // radians
  double mean_head_pan = 0.0;  // radians, over the window's measured frames
  double angle_deg = 0.0;      // mean |head pan - bearing| over the window, degrees
  bool toward = false;         // mean_head_pan * sign(bearing) >= toward_threshold_rad
  // How far the head turned toward the speaker over the window, degrees (headApproachDeg of its pans at the
  // window's start and end; NaN when the head was not measured in either edge).
  double approach_deg = 0.0;
  bool turned_toward = false;  // approach_deg >= toward_threshold_rad, in degrees
  // The same head's turn toward the other participants: the mean of headApproachDeg toward each of
  // `decoy_bearings` (every participant's seat but the speaker's, off straight across; NaN when none or
  // when approach_deg is NaN). A head that only swings away from the previous speaker, or back to the middle,
  // turns toward them as much as toward the new speaker; approach_deg - decoy_approach_deg is what follows
  // the speaker.
  std::vector<double> decoy_bearings;
  double decoy_approach_deg = 0.0;
};

// The counted turns of `session` for its facilitator (Session::keypoints' role kFacilitator). Empty when the
// session has no speaking timeline or no seat list. Throws FormatError for a timeline speaker with no seat.
std::vector<TurnOnsetHead> headAtTurnOnsets(const Session& session, const SkeletonGeometry& geometry,
                                            const HeadContingencyOptions& options = {});

// What a facilitator whose head never leaves `head_pan` (radians; e.g. its rest pose's) scores on the same
// turns.
std::vector<TurnOnsetHead> stillHeadAtTurnOnsets(std::vector<TurnOnsetHead> turns, double head_pan,
                                                 const HeadContingencyOptions& options = {});

// How far a head that moved from `start_pan` to `end_pan` (radians) turned toward a speaker at `bearing`:
// the change in degrees, + toward the speaker's side of start_pan (0 when it started on the bearing).
double headApproachDeg(double start_pan, double end_pan, double bearing);
// Its mean over `bearings`; NaN for none.
double meanHeadApproachDeg(double start_pan, double end_pan, const std::vector<double>& bearings);

// The head pan of one pose (radians), as headAtTurnOnsets reads it; empty where it cannot be measured.
std::optional<double> headPanOf(const Body25Pose& pose, const EquirectGeometry& frame,
                                const SkeletonGeometry& geometry);

// Means over the turns with a 95% bootstrap interval (turns are resampled one by one: they lie seconds apart).
struct HeadContingency {
  Interval angle_deg;
  Interval toward_share;
  Interval approach_deg;
  Interval turned_share;         // of the turns whose approach was measured
  Interval speaker_minus_decoy;  // approach_deg - decoy_approach_deg, paired per turn
};
HeadContingency summarizeHeadContingency(const std::vector<TurnOnsetHead>& turns, int resamples = 2000,
                                         std::uint64_t seed = 0);

}  // namespace diffusion_facilitator
