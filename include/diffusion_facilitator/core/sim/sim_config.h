// Settings of the group-discussion simulator, read from config/simulator.yaml through ConfigNode.
// Every number that shapes a session is here, so that session.yaml can record the whole of it.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "diffusion_facilitator/core/config/config_node.h"
#include "diffusion_facilitator/core/pose/frame_size.h"
#include "diffusion_facilitator/core/pose/keypoint.h"

namespace diffusion_facilitator {

enum class FacilitatorStyle { kTeacher, kMusician, kMusicTeacher };

std::string styleName(FacilitatorStyle style);  // "teacher", "musician", "music_teacher"
// Throws ConfigError listing the allowed names.
FacilitatorStyle parseFacilitatorStyle(const std::string& name);
const std::vector<std::string>& styleNames();

// Who takes the facilitator's seat. kRobot: the simulated facilitator still acts (so the discussion, the
// participants and every random stream are those of the human session with the same seed), but it is neither
// drawn nor written to the keypoints; the seat is left to the robot.
enum class FacilitatorSeat { kHuman, kRobot };

std::string facilitatorSeatName(FacilitatorSeat seat);  // "human", "robot"
// Throws ConfigError listing the allowed names.
FacilitatorSeat parseFacilitatorSeat(const std::string& name);
const std::vector<std::string>& facilitatorSeatNames();

struct SeatSpec {
  int id = -1;
  Role role = Role::kParticipant;
  double azimuth = 0.0;  // radians, EquirectGeometry's convention (0 straight ahead, +-pi at the seam)
};

struct SceneParams {
  double camera_height = 0.98;  // metres above the floor (a small tripod on the table)
  double table_height = 0.72;
  double table_radius = 0.62;
  double seat_distance = 1.15;  // camera axis to the sitter's hip centre
  std::vector<SeatSpec> seats;
};

// How one facilitator style moves. Gesture sizes are metres of wrist travel; rates are per minute.
struct StyleParams {
  double speak_share = 0.2;          // share of turns the facilitator takes
  double speak_gesture_rate = 10.0;  // gestures per minute while the facilitator speaks
  double listen_gesture_rate = 2.0;  // small gestures (adjusting, touching the chin) per minute otherwise
  double gesture_min_m = 0.08;       // wrist travel of one stroke
  double gesture_max_m = 0.30;
  double stroke_min_s = 0.25;  // duration of one stroke
  double stroke_max_s = 0.6;
  int strokes_min = 1;  // strokes per gesture (beats repeat)
  int strokes_max = 3;
  double invite_reach_m = 0.35;  // how far the arm extends toward an invited participant
  double idle_drift_m = 0.006;   // slow drift of a resting hand
  double sway_m = 0.0;           // rhythmic torso sway (musicians)
  double nod_amplitude_rad = 0.12;
  double rhythm_rate = 0.0;          // episodes per minute of beating time with the right hand
  double rhythm_amplitude_m = 0.05;  // wrist travel of one beat
  double rhythm_hz = 1.5;            // beats per second
  double outlier_max_px = 150.0;     // size of the rare large estimator failure on this recording
};

// How the pose estimator errs (applied to every person; the large failures take their size per style).
struct EstimatorNoiseParams {
  double jitter_px = 0.7;              // per-coordinate white noise, standard deviation
  double jitter_motion_gain = 0.04;    // extra jitter per pixel/frame of true motion (motion blur)
  double drift_px = 0.5;               // slowly varying offset (AR(1)), standard deviation
  double dropout_rate = 0.002;         // per joint and frame: the point goes missing for a few frames
  double small_outlier_rate = 0.0006;  // per joint and frame: a jump of small_outlier_px for 1-2 frames
  double outlier_motion_gain = 0.001;  // extra small-outlier rate per pixel/frame of true motion (blur)
  double small_outlier_min_px = 8.0;
  double small_outlier_max_px = 45.0;
  double large_interval_min_s = 120.0;  // a large failure per limb end happens every [min, max] seconds
  double large_interval_max_s = 240.0;
  double min_confidence = 0.35;
  double max_confidence = 0.92;
};

struct DiscussionParams {
  double turn_median_s = 6.0;  // log-normal turn length
  double turn_sigma = 0.6;
  double pause_mean_s = 1.0;       // exponential pause between turns
  double long_pause_s = 3.0;       // the facilitator invites a quiet participant after this silence
  double invite_pause_prob = 0.2;  // share of pauses that grow long (nobody takes the floor)
  double long_turn_s = 6.0;        // the facilitator nods in turns longer than this
  // Counterfactual copies of a session (the experiment's mode coverage): invitation number
  // force_invite_index (0-based; -1: none) goes to candidate force_invite_candidate (0: the quietest
  // participant, 1: the second quietest) with hand force_invite_hand (0 right, 1 left) instead of the coin
  // flips. The flips are still drawn, so everything else in the session follows the same random stream.
  int force_invite_index = -1;
  int force_invite_candidate = 0;
  int force_invite_hand = 0;
};

struct SimulatorConfig {
  FacilitatorStyle style = FacilitatorStyle::kTeacher;
  double duration_s = 60.0;
  double fps = 29.97;
  int image_width = kDefaultFrameWidth;
  int image_height = kDefaultFrameHeight;
  std::uint64_t seed = 1;
  bool render = true;
  FacilitatorSeat facilitator = FacilitatorSeat::kHuman;
  int jpeg_quality = 85;
  SceneParams scene;
  DiscussionParams discussion;
  EstimatorNoiseParams estimator;
  StyleParams style_params;  // of `style`
  YAML::Node resolved;       // the whole configuration as used, for session.yaml

  std::int64_t frameCount() const;
};

// The default scene: 6 seats 60 degrees apart, the facilitator straight ahead, one participant at the seam.
std::vector<SeatSpec> defaultSeats();
StyleParams defaultStyleParams(FacilitatorStyle style);

// Reads the `simulator` settings (the mapping itself, not its parent). Throws ConfigError for an unknown
// key, an unknown style or an impossible seat layout (see validateSeats).
SimulatorConfig loadSimulatorConfig(const ConfigNode& node);
// Exactly one facilitator, unique ids, at least two seats, no two seats closer than `min_separation` radians
// of azimuth (people would overlap). Throws ConfigError saying which seats conflict.
void validateSeats(const std::vector<SeatSpec>& seats, double min_separation = 0.3);

}  // namespace diffusion_facilitator
