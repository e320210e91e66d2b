// Images in and out of ROS messages. Debian 12 packages no compressed image_transport plugin, so the
// package reads and writes `<topic>/compressed` itself, in the format standard ROS set-ups record
// ("bgr8; jpeg compressed bgr8"), with OpenCV.
#pragma once

#include <sensor_msgs/CompressedImage.h>
#include <sensor_msgs/Image.h>
#include <opencv2/core.hpp>

namespace diffusion_facilitator {

// The format string of our JPEG CompressedImage messages.
extern const char* const kJpegFormat;

// A BGR uint8 copy of a raw image (bgr8, rgb8, bgra8, rgba8, mono8 and the 16-bit variants through
// cv_bridge). Throws InputError naming what is wrong for a size/step/data mismatch, an empty image or an
// encoding that cannot become BGR.
cv::Mat decodeImage(const sensor_msgs::Image& msg);
// Decodes a CompressedImage (JPEG or PNG). Throws InputError for data OpenCV cannot decode and for a
// truncated JPEG (jpegIsComplete of core/session/jpeg_check.h), which OpenCV would decode with grey rows.
cv::Mat decodeCompressedImage(const sensor_msgs::CompressedImage& msg);

// bgr8 Image of a BGR uint8 frame. Throws InputError for another type.
sensor_msgs::Image toImageMsg(const cv::Mat& bgr, const std_msgs::Header& header);
// JPEG CompressedImage at `quality` (1..100). Throws InputError for a non-BGR frame or a failed encode.
sensor_msgs::CompressedImage toCompressedMsg(const cv::Mat& bgr, const std_msgs::Header& header, int quality = 90);

}  // namespace diffusion_facilitator
