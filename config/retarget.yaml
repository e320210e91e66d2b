# Mapping of the facilitator's 2D skeleton onto urdf/facilitator_robot.urdf (read by retarget_node's
# ~config parameter; every key is optional and defaults to the value shown here).
retarget:
  # Drive the robot to the pose after this many predicted steps (0: the observed pose itself).
  lookahead_steps: 1
  # Low-pass time constant of the commanded angles (s); 0 = no smoothing.
  smoothing_time_constant: 0.08
  # A gap in the input counts as at most this long for the velocity limit (s).
  max_step_seconds: 0.1
  # Fraction of the URDF velocity limits the robot may use.
  velocity_scale: 1.0
  # Velocity limit (rad/s) of a joint whose URDF gives none; retarget_node warns which joints got it.
  default_velocity: 1.0
  geometry:
    min_confidence: 0.1        # keypoints below this are missing
    upper_arm_ratio: 0.75      # upper arm length seen square-on, in shoulder widths
    head_yaw_ratio: 0.25       # nose-to-neck sideways offset at a 90-degree head turn, in shoulder widths
    head_neutral_height: 0.45  # nose height above the neck with the head upright, in shoulder widths
    head_pitch_ratio: 0.35     # change of that height for a 90-degree nod, in shoulder widths
    min_arm_projection: 0.15   # shorter projected arm segments give no direction (the joint holds)
    min_shoulder_width_px: 4.0 # narrower shoulders are a broken detection
  # One entry per measured angle: target = gain * angle + offset, then clamped to the URDF limits.
  joints:
    head_pan:             {robot_joint: head_pan,             gain: 1.0, offset: 0.0, enabled: true}
    head_tilt:            {robot_joint: head_tilt,            gain: 1.0, offset: 0.0, enabled: true}
    right_shoulder_pitch: {robot_joint: right_shoulder_pitch, gain: 1.0, offset: 0.0, enabled: true}
    right_shoulder_roll:  {robot_joint: right_shoulder_roll,  gain: 1.0, offset: 0.0, enabled: true}
    right_elbow:          {robot_joint: right_elbow,          gain: 1.0, offset: 0.0, enabled: true}
    left_shoulder_pitch:  {robot_joint: left_shoulder_pitch,  gain: 1.0, offset: 0.0, enabled: true}
    left_shoulder_roll:   {robot_joint: left_shoulder_roll,   gain: 1.0, offset: 0.0, enabled: true}
    left_elbow:           {robot_joint: left_elbow,           gain: 1.0, offset: 0.0, enabled: true}
