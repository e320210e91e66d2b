#include "diffusion_facilitator/ros/session_bag_writer.h"

#include <cerrno>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <system_error>

#include <rosbag/bag.h>
#include <rosbag/exceptions.h>
#include <sensor_msgs/CompressedImage.h>

#include "diffusion_facilitator/core/config/output_path.h"
#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/session/session_writer.h"
#include "diffusion_facilitator/ros/people_conversions.h"
#include "ros/camera_info.h"

namespace diffusion_facilitator {
namespace fs = std::filesystem;

namespace {

// Topics are stored as global names, as `rosbag record` stores them: `rosbag play --topics` matches the
// stored string exactly, so "people" would not be played by `--topics /people`.
std::string globalName(const std::string& name) { return !name.empty() && name[0] == '/' ? name : "/" + name; }

std::string join(const std::string& ns, const std::string& name) {
  if (ns.empty()) return globalName(name);
  return globalName(ns.back() == '/' ? ns + name : ns + "/" + name);
}

}  // namespace

SessionBagSummary writeSessionBag(const Session& session, const std::string& bag_path,
                                  const SessionBagOptions& options) {
  const SessionInfo& info = session.info();
  SessionBagSummary summary;
  const std::string image_topic = join(options.camera, "image_raw/compressed");
  const std::string info_topic = join(options.camera, "camera_info");
  const bool images = options.images && session.hasImages();
  const std::string keypoints_topic = globalName(options.keypoints_topic);
  const std::string ground_truth_topic = globalName(options.ground_truth_topic);
  const bool ground_truth = !options.ground_truth_topic.empty() && session.hasGroundTruth();
  summary.image_topic = image_topic;
  summary.info_topic = info_topic;
  summary.keypoints_topic = keypoints_topic;
  checkOutputPath(bag_path, {session.folder()}, options.overwrite, "bag");
  AtomicOutputFile output(bag_path);
  auto bag = std::make_unique<rosbag::Bag>();
  // After a failure: close what can be closed and remove the temporary. rosbag's close() writes the index
  // and throws again on a full disk, leaving the file open, and ~Bag() would call close() once more and
  // terminate the process; such a Bag is abandoned (one small object and file handle) instead.
  const auto discard = [&]() {
    try {
      bag->close();
    } catch (const std::exception&) {
      bag.release();
    }
    output.discard();
  };
  try {
    bag->open(output.temporaryPath(), rosbag::bagmode::Write);
    if (options.lz4) bag->setCompression(rosbag::compression::LZ4);
    for (std::int64_t i = 0; i < session.frameCount(); ++i) {
      std_msgs::Header header;
      header.seq = static_cast<std::uint32_t>(i);
      header.stamp = ros::Time(options.start_time + session.stamp(i));
      header.frame_id = options.frame_id;
      if (images) {
        sensor_msgs::CompressedImage img;
        img.header = header;
        img.format = "bgr8; jpeg compressed bgr8";
        if (info.frames_kind == "images")   // already JPEG: copied, not re-encoded
          img.data = session.jpegBytes(i);  // checked: a truncated or empty frame is an error, not copied
        else
          img.data = encodeJpeg(session.image(i), options.jpeg_quality);
        bag->write(image_topic, header.stamp, img);
        ++summary.images;
      }
      bag->write(info_topic, header.stamp, equirectCameraInfo(info.image_width, info.image_height, header));
      ++summary.camera_infos;
      PeopleFrame kp = session.keypoints(i);
      kp.image_width = info.image_width;
      kp.image_height = info.image_height;
      bag->write(keypoints_topic, header.stamp, toPeopleMsg(kp, header));
      ++summary.keypoint_messages;
      if (ground_truth) bag->write(ground_truth_topic, header.stamp, toPeopleMsg(session.groundTruth(i), header));
      ++summary.frames;
    }
    bag->close();
    output.commit();
  } catch (const rosbag::BagException& e) {
    const int saved_errno = errno;  // before discard() touches the file system
    discard();
    throw FormatError(bag_path + ": cannot write the bag" + writeFailureHint(saved_errno, e.what(), bag_path) + ": " +
                      e.what() + "; nothing was replaced");
  } catch (...) {
    discard();
    throw;
  }
  return summary;
}

}  // namespace diffusion_facilitator
