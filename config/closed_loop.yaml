# The closed loop of a robot in the facilitator's seat (policy_node ~facilitator_source generated, and the
# rollout_policy tool): how the robot's generated facilitator is kept a plausible person. Every key is
# optional and defaults to the value shown. The seat itself is the shared ROS parameter
# facilitator_seat_azimuth (rollout_policy: --seat-azimuth-deg). See docs/ros.md, "Closed loop".
closed_loop:
  self_radius_deg: 20      # detections centred this close to the seat are the robot itself: dropped
  execute_steps: 0         # steps of each chunk executed before the next decision (0: the checkpoint's)
  samples: 4               # chunks drawn per decision in one batch (1: one sample, executed as drawn)
  combine: mean            # how they become the executed chunk: mean (smooth, but it shrinks and blends
                           # gestures) or coherent (one sample whole: the one that continues the plan under way)
  smoothing_sigma_frames: 0  # Gaussian low-pass of the executed chunk along its steps (0: none): removes the
                           # sampler's frame-to-frame noise, so the wrist can rest between gestures
  rest_deadband_px: 0      # the trunk or an arm, planned to move less than this (px) over the steps executed
                           # before the next decision, holds still through them (0: none), so it rests
  head_rest_deadband_px: 0 # the same for the head (a turn toward a speaker is small in pixels)
  rest_pull_time_s: 5.0    # time constant of the soft pull toward the rest pose (0: none)
  max_root_offset_deg: 5.7 # the neck stays this close to its rest position (0.1 rad)
  bone_min_ratio: 0.5      # every bone keeps [min, max] x its rest length in the image
  bone_max_ratio: 1.2
