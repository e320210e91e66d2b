# The facilitator's predicted joint movements, per frame, in pixels of the source frame.
# header.stamp is the stamp of the observation the prediction was made from.
std_msgs/Header header
uint32 image_width
uint32 image_height
# Names of the predicted BODY_25 joints (e.g. "RWrist"), one per entry of each step.
string[] joint_names
# Whose pose `current` is: "observed" (the facilitator the camera sees) or "generated" (closed loop: the
# robot's own pose, which the policy drives and sees in its next observation).
string source
# Current facilitator pose the deltas apply to (same order as joint_names); confidence 0 = unknown.
Keypoint2D[] current
# steps x joints, row-major: dx[s * len(joint_names) + j]. steps >= 1; step 0 is the next frame.
uint32 steps
float32[] dx
float32[] dy
# Seconds between steps (the camera's frame period).
float32 step_period
