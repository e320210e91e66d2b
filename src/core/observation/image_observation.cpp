#include "diffusion_facilitator/core/observation/image_observation.h"

#include <string>

#include <opencv2/imgproc.hpp>

#include "diffusion_facilitator/core/errors.h"

namespace diffusion_facilitator {

cv::Mat makeObservation(const ObservationOptions& options, const cv::Mat& frame, const PeopleFrame& people) {
  if (options.size <= 0) throw InputError("observation size must be positive, got " + std::to_string(options.size));
  if (options.conditioning == Conditioning::kKeypoints)
    throw InputError("keypoints conditioning has no observation image (see keypoint_features.h)");
  if (options.conditioning == Conditioning::kPlotted) {
    PosePlotOptions plot = options.plot;
    plot.size = options.size;
    return plotPeople(people, plot);
  }
  if (frame.empty()) throw InputError("raw observation needs a camera frame, got an empty image");
  if (frame.depth() != CV_8U || (frame.channels() != 3 && frame.channels() != 1))
    throw InputError("raw observation needs an 8-bit BGR or grey frame, got type " + std::to_string(frame.type()));
  cv::Mat bgr = frame;
  if (frame.channels() == 1) cv::cvtColor(frame, bgr, cv::COLOR_GRAY2BGR);
  cv::Mat out;
  // Area averaging: a 15x down-scale with anything else aliases the fine structure of the scene.
  cv::resize(bgr, out, cv::Size(options.size, options.size), 0, 0, cv::INTER_AREA);
  return out;
}

}  // namespace diffusion_facilitator
