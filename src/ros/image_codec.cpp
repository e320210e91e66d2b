#include "diffusion_facilitator/ros/image_codec.h"

#include <cv_bridge/cv_bridge.h>
#include <sensor_msgs/image_encodings.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/session/jpeg_check.h"

namespace diffusion_facilitator {

const char* const kJpegFormat = "bgr8; jpeg compressed bgr8";

namespace {

// Throws InputError unless the message's size, step and data agree.
void checkImageLayout(const sensor_msgs::Image& msg) {
  namespace enc = sensor_msgs::image_encodings;
  if (msg.width == 0 || msg.height == 0) throw InputError("image is empty (0 width or height)");
  int channels = 0, depth_bytes = 0;
  try {
    channels = enc::numChannels(msg.encoding);
    depth_bytes = enc::bitDepth(msg.encoding) / 8;
  } catch (const std::exception&) {
    throw InputError("image encoding '" + msg.encoding + "' is unknown");
  }
  const std::size_t row = static_cast<std::size_t>(msg.width) * channels * depth_bytes;
  if (msg.step < row)
    throw InputError("image step " + std::to_string(msg.step) + " is shorter than a row of " +
                     std::to_string(msg.width) + " " + msg.encoding + " pixels (" + std::to_string(row) + " bytes)");
  if (msg.data.size() < static_cast<std::size_t>(msg.step) * msg.height)
    throw InputError("image data has " + std::to_string(msg.data.size()) + " bytes, " + std::to_string(msg.height) +
                     " rows of step " + std::to_string(msg.step) + " need " +
                     std::to_string(static_cast<std::size_t>(msg.step) * msg.height));
}

}  // namespace

cv::Mat decodeImage(const sensor_msgs::Image& msg) {
  namespace enc = sensor_msgs::image_encodings;
  checkImageLayout(msg);
  try {
    cv_bridge::CvImageConstPtr cv = cv_bridge::toCvCopy(msg, enc::BGR8);
    return cv->image;
  } catch (const cv_bridge::Exception& e) {
    throw InputError(std::string("image of encoding '") + msg.encoding + "' cannot become bgr8: " + e.what());
  } catch (const cv::Exception& e) {
    throw InputError(std::string("image conversion failed: ") + e.what());
  }
}

int jpegReductionFor(int width, int height, int min_side) {
  int reduce = 1;
  while (reduce < 8 && width / (2 * reduce) >= min_side && height / (2 * reduce) >= min_side) reduce *= 2;
  return reduce;
}

cv::Mat decodeCompressedImage(const sensor_msgs::CompressedImage& msg, int reduce) {
  if (reduce != 1 && reduce != 2 && reduce != 4 && reduce != 8)
    throw InputError("JPEG reduction must be 1, 2, 4 or 8, got " + std::to_string(reduce));
  if (msg.data.empty()) throw InputError("compressed image has no data");
  // libjpeg decodes a cut-off JPEG without an error (grey rows, a warning on stderr), so look at its end.
  if (isJpegData(msg.data.data(), msg.data.size()) && !jpegIsComplete(msg.data.data(), msg.data.size()))
    throw InputError("compressed image (" + std::to_string(msg.data.size()) + " bytes, format '" + msg.format +
                     "') is a truncated JPEG: no end-of-image marker at the end");
  cv::Mat out;
  try {
    out = cv::imdecode(
        cv::Mat(1, static_cast<int>(msg.data.size()), CV_8UC1, const_cast<unsigned char*>(msg.data.data())),
        reduce == 8   ? cv::IMREAD_REDUCED_COLOR_8
        : reduce == 4 ? cv::IMREAD_REDUCED_COLOR_4
        : reduce == 2 ? cv::IMREAD_REDUCED_COLOR_2
                      : cv::IMREAD_COLOR);
  } catch (const cv::Exception& e) {
    throw InputError(std::string("compressed image cannot be decoded: ") + e.what());
  }
  if (out.empty())
    throw InputError("compressed image (" + std::to_string(msg.data.size()) + " bytes, format '" + msg.format +
                     "') cannot be decoded");
  return out;
}

sensor_msgs::ImagePtr toImageMsg(const cv::Mat& bgr, const std_msgs::Header& header) {
  if (bgr.empty() || bgr.type() != CV_8UC3) throw InputError("toImageMsg needs a non-empty BGR uint8 image");
  return cv_bridge::CvImage(header, sensor_msgs::image_encodings::BGR8, bgr).toImageMsg();
}

cv::Mat decodeImage(const sensor_msgs::ImageConstPtr& msg) {
  if (!msg) throw InputError("no image message");
  if (msg->encoding != sensor_msgs::image_encodings::BGR8) return decodeImage(*msg);
  checkImageLayout(*msg);
  // Read only by the caller while it holds the message, so the const_cast writes nothing.
  return cv::Mat(static_cast<int>(msg->height), static_cast<int>(msg->width), CV_8UC3,
                 const_cast<std::uint8_t*>(msg->data.data()), msg->step);
}

sensor_msgs::CompressedImage toCompressedMsg(const cv::Mat& bgr, const std_msgs::Header& header, int quality) {
  if (bgr.empty() || bgr.type() != CV_8UC3) throw InputError("toCompressedMsg needs a non-empty BGR uint8 image");
  sensor_msgs::CompressedImage msg;
  msg.header = header;
  msg.format = kJpegFormat;
  if (!cv::imencode(".jpg", bgr, msg.data, {cv::IMWRITE_JPEG_QUALITY, quality}))
    throw InputError("JPEG encoding failed");
  return msg;
}

}  // namespace diffusion_facilitator
