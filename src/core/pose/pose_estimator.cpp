#include "diffusion_facilitator/core/pose/pose_estimator.h"

#include <string>

#include "diffusion_facilitator/core/errors.h"

namespace diffusion_facilitator {

void checkEquirectFrame(const cv::Mat& frame) {
  if (frame.empty()) throw InputError("pose estimator: the frame is empty");
  if (frame.type() != CV_8UC3)
    throw InputError("pose estimator: the frame must be 8-bit BGR (CV_8UC3), got type " + std::to_string(frame.type()) +
                     " with " + std::to_string(frame.channels()) + " channels");
  if (frame.cols != 2 * frame.rows)
    throw InputError("pose estimator: an equirectangular frame is twice as wide as high (e.g. 1920x960), got " +
                     std::to_string(frame.cols) + "x" + std::to_string(frame.rows));
}

}  // namespace diffusion_facilitator
