// The CameraInfo of an equirectangular 360-degree frame, as capture_node publishes it and session_to_bag
// records it: one description, so live topics and simulated bags agree.
#pragma once

#include <sensor_msgs/CameraInfo.h>
#include <std_msgs/Header.h>

namespace diffusion_facilitator {

// An equirectangular camera has no pinhole model: the size and frame are what matter to consumers, and the
// distortion model names the projection so that nobody mistakes the zero matrices for a calibration.
sensor_msgs::CameraInfo equirectCameraInfo(int width, int height, const std_msgs::Header& header);

}  // namespace diffusion_facilitator
