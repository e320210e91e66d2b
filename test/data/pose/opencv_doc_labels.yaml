# Hand-labelled keypoints of real people in photographs that Debian's opencv-doc package installs under
# /usr/share/doc/opencv-doc/examples/. Pixels of the source photo (pixel centres), BODY_25 joint names.
# Labelled by eye on 3-4x zoomed crops with a 10 px grid; the labelling itself is uncertain by about
# 3-5 px for faces and wrists and 5-10 px for hips (hidden under clothes), which the tolerance allows for.
# The accuracy test pastes the photos into a 1920x960 equirectangular panorama at `paste_x`, `paste_y`
# (top-left corner; x wraps around the seam) and compares the detections with these labels.
photos:
  - file: data/messi5.jpg          # 548x342, a footballer striking the ball; a blurred crowd behind
    paste_x: 760
    paste_y: 309
    people:
      - name: footballer
        keypoints:
          Nose: [246, 116]
          REye: [236, 106]
          LEye: [251, 105]
          RShoulder: [195, 124]
          LShoulder: [284, 122]
          RElbow: [130, 112]
          LElbow: [320, 151]
          RWrist: [100, 100]
          LWrist: [348, 163]
          RHip: [248, 242]
          LHip: [298, 225]
          RKnee: [226, 282]
          LKnee: [352, 251]
          RAnkle: [285, 314]
          LAnkle: [414, 263]
  - file: data/basketball1.png     # 640x480 grey, a man about to throw a ball; the seam cuts through him
    paste_x: 1825
    paste_y: 240
    people:
      - name: thrower
        keypoints:
          Nose: [96, 115]
          REye: [86, 106]
          LEye: [97, 105]
          REar: [66, 116]
          RShoulder: [55, 158]
          LShoulder: [111, 154]
          RElbow: [74, 199]
          LElbow: [136, 214]
          RWrist: [130, 164]
          RHip: [68, 284]
          LHip: [112, 284]
          RKnee: [65, 372]
          LKnee: [118, 376]
          RAnkle: [55, 462]
          LAnkle: [122, 452]
