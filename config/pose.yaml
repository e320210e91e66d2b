# Pose extraction on 360-degree frames (docs/pose.md explains every key).
backend: movenet          # movenet (default) | posenet (both from scripts/install-models.sh) | openpose | recorded
model_dir: ""             # MoveNet/PoseNet cache; empty: ${DF_MODEL_DIR} or ${XDG_CACHE_HOME:-~/.cache}/diffusion_facilitator/models

movenet:                  # MoveNet MultiPose Lightning
  layout: equirect        # equirect: the whole frame in one network call; views: the perspective views below
  input_width: 480        # multiples of 32. equirect: the frame's width in the network + 2 x wrap_pad
  input_height: 128       # equirect: the band of rows around band_elevation_deg; views: each view's size
  wrap_pad: 32            # equirect: network columns copied from across the seam onto each side
  band_elevation_deg: 0   # equirect: elevation of the band's centre (0: the horizon)
  min_pose_score: 0.2
  max_poses: 10
  keypoint_threshold: 0.15

posenet:
  input_width: 289        # each side k*16+1; the views are rendered at this size
  input_height: 289
  part_score_threshold: 0.5
  nms_radius: 20.0        # pixels of the view
  min_pose_score: 0.25
  max_poses: 10
  keypoint_threshold: 0.15

openpose:                 # user-brought models; relative paths resolve against the config file's folder
  model: ""               # pose_iter_584000.caffemodel (BODY_25) / pose_iter_440000.caffemodel (COCO) / .onnx
  config: ""              # the matching .prototxt (Caffe only)
  format: BODY_25         # BODY_25 | COCO-18
  input_width: 368
  input_height: 368
  peak_threshold: 0.1
  paf_threshold: 0.05
  min_parts: 3

recorded:                 # keypoints extracted offline, served frame by frame (see config/pose_recorded.yaml)
  source: ""              # a session folder (session.yaml + keypoints/) or a folder of OpenPose JSON
  format: BODY_25         # of an OpenPose JSON folder: BODY_25 or COCO-18
  match: stamp            # stamp: frame = round((stamp - start_stamp) * fps); order: the n-th frame received
  fps: 0                  # 0: the session's fps (29.97 for a plain JSON folder)
  loop: false
  keypoint_width: 0       # pixel space of the JSON (0: the session's, else 1920 x 960); scaled to each frame
  keypoint_height: 0

detection:                # network backends: detect on every n-th frame, optical flow in between
  every_n_frames: 2       # 1: every frame
  flow_width: 960         # the grey copy the flow runs on (pixels wide; half as high)
  flow_window: 15         # Lucas-Kanade window, pixels of the grey copy
  flow_pyramid_levels: 2
  flow_max_error: 30      # a point whose flow residual is larger is lost until the next detection
  flow_max_round_trip: 1  # ... and one that, followed back, misses its start by more (grey-copy pixels)

views:                    # perspective sub-views around the horizon (posenet, openpose, movenet with layout views)
  count: 6
  horizontal_fov_deg: 90
  pitch_deg: -10
  yaw_offset_deg: 0
  width: 0                # 0: the network's input size
  height: 0

merge:                    # copies of one person in two views
  max_relative_distance: 0.25
  max_angle_deg: 2.0
  min_shared_keypoints: 3

min_pose_score: 0.0
min_keypoints: 3

tracking:
  enabled: true
  max_match_angle_deg: 20
  skeleton_weight: 1.0
  max_gap_s: 1.0          # a person missed for up to this long keeps id and role
  facilitator:            # seat_azimuth_deg (where the facilitator sits) or id; neither: roles unknown
    seat_azimuth_deg: 0
    seat_tolerance_deg: 30
