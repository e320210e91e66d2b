# Settings of the group-discussion simulator (tools/simulate_session). Override any key on the command line
# with --set key=value, e.g. --set style=musician --set duration_s=300 --set render=false.
# The values below are the built-in defaults; the style blocks are calibrated to Table II of the paper
# (see docs/simulator.md): change them and the calibration test (sim_calibration_test) tells you.
style: teacher          # teacher | musician | music_teacher
duration_s: 60
fps: 29.97
image_width: 1920       # equirectangular: width = 2 x height
image_height: 960
seed: 1
render: true            # false: keypoints only (no frames/), a 5-minute session in about a second
facilitator: human      # human | robot: robot leaves the facilitator's seat empty and out of the keypoints
jpeg_quality: 85

scene:
  camera_height: 0.98   # metres above the floor (lens of the 360-degree camera on the table)
  table_height: 0.72
  table_radius: 0.62
  seat_distance: 1.15   # camera axis to each sitter's hip centre
  # One seat per person, azimuth in degrees (0 = straight ahead, 180 = the image seam). The default puts the
  # facilitator in front and one participant across the seam. Exactly one facilitator; seats at least
  # 17 degrees apart.
  seat_azimuths_deg: [0, 60, 120, 180, -120, -60]
  seat_roles: [facilitator, participant, participant, participant, participant, participant]

discussion:
  turn_median_s: 6.0    # log-normal turn length
  turn_sigma: 0.6
  pause_mean_s: 1.0     # exponential pause between turns
  long_pause_s: 3.0     # the facilitator invites a quiet participant after this silence
  invite_pause_prob: 0.2
  long_turn_s: 6.0      # the facilitator nods in turns longer than this
  # Counterfactual copies (evaluate_modes): invitation number force_invite_index (0-based; -1: none) goes to
  # candidate force_invite_candidate (0: the quietest, 1: the second) with hand force_invite_hand (0 right,
  # 1 left); the coin flips are still drawn, so the rest of the session is unchanged.
  force_invite_index: -1
  force_invite_candidate: 0
  force_invite_hand: 0

estimator:              # how the simulated pose estimator errs (all people)
  jitter_px: 0.7
  jitter_motion_gain: 0.04
  drift_px: 0.5
  dropout_rate: 0.002
  small_outlier_rate: 0.0006
  outlier_motion_gain: 0.001
  small_outlier_min_px: 8.0
  small_outlier_max_px: 45.0
  large_interval_min_s: 120.0
  large_interval_max_s: 240.0
  min_confidence: 0.35
  max_confidence: 0.92

styles:
  teacher:
    speak_share: 0.35
    speak_gesture_rate: 25.0
    listen_gesture_rate: 15.0
    gesture_min_m: 0.10
    gesture_max_m: 0.40
    stroke_min_s: 0.25
    stroke_max_s: 0.45
    strokes_min: 1
    strokes_max: 3
    invite_reach_m: 0.38
    idle_drift_m: 0.004
    sway_m: 0.0
    nod_amplitude_rad: 0.10
    rhythm_rate: 0.0
    rhythm_amplitude_m: 0.05
    rhythm_hz: 1.5
    outlier_max_px: 176.0
  musician:
    speak_share: 0.35
    speak_gesture_rate: 25.0
    listen_gesture_rate: 20.0
    gesture_min_m: 0.12
    gesture_max_m: 0.55
    stroke_min_s: 0.18
    stroke_max_s: 0.32
    strokes_min: 2
    strokes_max: 4
    invite_reach_m: 0.32
    idle_drift_m: 0.006
    sway_m: 0.02
    nod_amplitude_rad: 0.14
    rhythm_rate: 3.0
    rhythm_amplitude_m: 0.06
    rhythm_hz: 2.0
    outlier_max_px: 90.0
  music_teacher:
    speak_share: 0.35
    speak_gesture_rate: 35.0
    listen_gesture_rate: 34.0
    gesture_min_m: 0.30
    gesture_max_m: 0.70
    stroke_min_s: 0.18
    stroke_max_s: 0.32
    strokes_min: 3
    strokes_max: 6
    invite_reach_m: 0.42
    idle_drift_m: 0.006
    sway_m: 0.015
    nod_amplitude_rad: 0.16
    rhythm_rate: 6.0
    rhythm_amplitude_m: 0.10
    rhythm_hz: 1.6
    outlier_max_px: 125.0
