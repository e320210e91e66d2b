// Subscribing to frames as image_transport does: one base topic (`image_raw`, remapped as a whole), the raw
// stream on it and the JPEG stream on <resolved base>/compressed, picked by one private parameter,
// ~image_transport, for every node that reads frames. (Debian 12 ships no compressed image_transport plugin,
// so the compressed stream is subscribed as a plain sensor_msgs/CompressedImage topic under the same name the
// plugin uses.)
#pragma once

#include <functional>
#include <string>

#include <ros/ros.h>
#include <sensor_msgs/CompressedImage.h>
#include <sensor_msgs/Image.h>

namespace diffusion_facilitator {

enum class ImageTransport { kRaw, kCompressed };

// ~image_transport: "raw" or "compressed" (default `fallback`); throws ConfigError otherwise.
ImageTransport imageTransportParam(ros::NodeHandle& private_nh, ImageTransport fallback);
const char* imageTransportName(ImageTransport transport);

// The topic actually read: the base name resolved in `nh` (remappings applied), plus "/compressed".
std::string imageTopic(const ros::NodeHandle& nh, const std::string& base, ImageTransport transport);

struct ImageCallbacks {
  std::function<void(const sensor_msgs::ImageConstPtr&)> raw;
  std::function<void(const sensor_msgs::CompressedImageConstPtr&)> compressed;
};
// Subscribes to the one stream `transport` names; the callback of the other may be empty.
ros::Subscriber subscribeImage(ros::NodeHandle& nh, const std::string& base, ImageTransport transport, int queue_size,
                               const ImageCallbacks& callbacks);

}  // namespace diffusion_facilitator
