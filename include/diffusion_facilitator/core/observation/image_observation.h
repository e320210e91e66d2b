// The policy's observation o: a size x size BGR uint8 image, either the raw frame resized or everyone's
// keypoints drawn by plotPeople(). The dataset builder and the live policy both call this, so a model
// sees at run time exactly what it was trained on.
#pragma once

#include <opencv2/core.hpp>

#include "diffusion_facilitator/core/observation/observation_spec.h"
#include "diffusion_facilitator/core/pose/keypoint.h"
#include "diffusion_facilitator/core/pose/pose_plot.h"

namespace diffusion_facilitator {

struct ObservationOptions {
  Conditioning conditioning = Conditioning::kPlotted;
  int size = 128;
  PosePlotOptions plot;  // plot.size is overridden by `size`
};

// raw: `frame` (BGR, any size, 8-bit 1 or 3 channels) resized with area averaging; plotted: plotPeople(people).
// Keypoints conditioning has no image: InputError.
// Throws InputError for an empty/odd frame (raw) or a people frame without an image size (plotted).
cv::Mat makeObservation(const ObservationOptions& options, const cv::Mat& frame, const PeopleFrame& people);

}  // namespace diffusion_facilitator
