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
// The same, but a bgr8 image is not copied: the result views the message's pixels and is valid while `msg`
// is held (a callback's frame; from a nodelet in the same process that is the publisher's own buffer).
cv::Mat decodeImage(const sensor_msgs::ImageConstPtr& msg);
// Decodes a CompressedImage (JPEG or PNG). Throws InputError for data OpenCV cannot decode and for a
// truncated JPEG (jpegIsComplete of core/session/jpeg_check.h), which OpenCV would decode with grey rows.
// `reduce` (1, 2, 4 or 8) decodes a JPEG at 1/reduce of its size by libjpeg's DCT scaling: about 4x cheaper
// at 1/4 for a reader that only needs a small copy (a raw-conditioned policy's 128x128). Other formats and
// reduce 1 decode whole.
cv::Mat decodeCompressedImage(const sensor_msgs::CompressedImage& msg, int reduce = 1);
// The largest DCT reduction (1, 2, 4 or 8) that keeps a width x height frame at least `min_side` pixels on
// each side.
int jpegReductionFor(int width, int height, int min_side);

// bgr8 Image of a BGR uint8 frame (one copy of the pixels), shared so that publishing it to a nodelet in the
// same process copies nothing more. Throws InputError for another type.
sensor_msgs::ImagePtr toImageMsg(const cv::Mat& bgr, const std_msgs::Header& header);
// JPEG CompressedImage at `quality` (1..100). Throws InputError for a non-BGR frame or a failed encode.
sensor_msgs::CompressedImage toCompressedMsg(const cv::Mat& bgr, const std_msgs::Header& header, int quality = 90);

}  // namespace diffusion_facilitator
