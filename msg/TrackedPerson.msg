# One tracked person in a 360-degree frame.
uint8 ROLE_UNKNOWN=0
uint8 ROLE_PARTICIPANT=1
uint8 ROLE_FACILITATOR=2
int32 id
uint8 role
# BODY_25 order (25 entries), pixels of the source frame.
Keypoint2D[] keypoints
