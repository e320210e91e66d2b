// The "plotted" observation: every person's keypoints drawn on white in OpenPose's colours. The dataset
// builder and the pose node both call this one function, so training and live inputs are drawn alike.
#pragma once

#include <opencv2/core.hpp>

#include "diffusion_facilitator/core/pose/keypoint.h"

namespace diffusion_facilitator {

struct PosePlotOptions {
  int size = 128;          // output is size x size, BGR uint8
  int limb_thickness = 1;  // pixels of the output image
  int joint_radius = 1;    // pixels of the output image; 0 draws no joint dots
  double min_confidence = 0.05;
};

// Draws `frame` (keypoints in pixels of an image_width x image_height equirectangular frame) scaled to the
// output size. A limb whose ends lie on opposite sides of the seam is drawn as two pieces that leave and
// re-enter at the image edges. Throws InputError if the frame size is not positive.
cv::Mat plotPeople(const PeopleFrame& frame, const PosePlotOptions& options = {});

// The same drawing onto an existing BGR image of any size (the frame's pixels scaled to it; options.size is
// not used): plotPeople is a white canvas and this. Throws InputError if either size is not positive.
void drawPeople(cv::Mat& canvas, const PeopleFrame& frame, const PosePlotOptions& options = {});

}  // namespace diffusion_facilitator
