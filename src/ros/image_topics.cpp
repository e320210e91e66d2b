#include "ros/image_topics.h"

#include "diffusion_facilitator/core/errors.h"

namespace diffusion_facilitator {

ImageTransport imageTransportParam(ros::NodeHandle& private_nh, ImageTransport fallback) {
  if (private_nh.hasParam("input_transport"))
    throw ConfigError("parameter " + private_nh.resolveName("input_transport") +
                      " is gone: every node reads ~image_transport (raw | compressed)");
  const std::string name = private_nh.param<std::string>("image_transport", imageTransportName(fallback));
  if (name == "raw") return ImageTransport::kRaw;
  if (name == "compressed") return ImageTransport::kCompressed;
  throw ConfigError("parameter " + private_nh.resolveName("image_transport") + " must be raw or compressed, got '" +
                    name + "'");
}

const char* imageTransportName(ImageTransport transport) {
  return transport == ImageTransport::kRaw ? "raw" : "compressed";
}

std::string imageTopic(const ros::NodeHandle& nh, const std::string& base, ImageTransport transport) {
  const std::string resolved = nh.resolveName(base);
  return transport == ImageTransport::kRaw ? resolved : resolved + "/compressed";
}

ros::Subscriber subscribeImage(ros::NodeHandle& nh, const std::string& base, ImageTransport transport, int queue_size,
                               const ImageCallbacks& callbacks) {
  // The resolved name is subscribed as is: resolving "<base>/compressed" would miss a remapping of the base.
  const std::string topic = imageTopic(nh, base, transport);
  if (transport == ImageTransport::kRaw) {
    if (!callbacks.raw) throw ConfigError("no callback for raw frames on " + topic);
    return nh.subscribe<sensor_msgs::Image>(topic, static_cast<std::uint32_t>(queue_size), callbacks.raw);
  }
  if (!callbacks.compressed) throw ConfigError("no callback for compressed frames on " + topic);
  return nh.subscribe<sensor_msgs::CompressedImage>(topic, static_cast<std::uint32_t>(queue_size),
                                                    callbacks.compressed);
}

}  // namespace diffusion_facilitator
