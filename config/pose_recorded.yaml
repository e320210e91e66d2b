# pose_node configuration for the "recorded" backend: keypoints extracted offline, served frame by frame.
# pose_node's ~keypoints parameter (the launch files' keypoints:=) sets recorded.source.
pose:
  backend: recorded
  recorded:
    source: ""            # a session folder (session.yaml + keypoints/) or a folder of OpenPose JSON
    match: stamp          # stamp: frame = round((stamp - start_stamp) * fps); order: the n-th frame received
    # start_stamp: 0.0    # stamp of frame 0; absent: the first stamp seen
    fps: 0                # 0: the session's fps (29.97 for a plain JSON folder)
    loop: false           # past the last recorded frame: wrap around (true) or report nobody (false)
    keypoint_width: 0     # pixel space of the JSON (0: the session's, else 1920 x 960); scaled to each frame
    keypoint_height: 0
