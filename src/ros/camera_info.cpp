#include "ros/camera_info.h"

#include <cstdint>

namespace diffusion_facilitator {

sensor_msgs::CameraInfo equirectCameraInfo(int width, int height, const std_msgs::Header& header) {
  sensor_msgs::CameraInfo ci;
  ci.header = header;
  ci.width = static_cast<std::uint32_t>(width);
  ci.height = static_cast<std::uint32_t>(height);
  ci.distortion_model = "equirectangular";
  return ci;
}

}  // namespace diffusion_facilitator
