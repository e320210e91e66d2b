// Converts a session folder into a rosbag (see include/diffusion_facilitator/ros/session_bag_writer.h).
//   session_to_bag SESSION OUT.bag [--camera NS] [--frame-id camera] [--keypoints-topic people]
//                  [--ground-truth-topic people_ground_truth] [--start-time 1.0] [--no-images] [--lz4]
//                  [--overwrite]
// The bag is written to OUT.bag.tmp and renamed to OUT.bag once closed; an existing OUT.bag is kept unless
// --overwrite is given (and then until the rename).
#include <cstdio>
#include <exception>
#include <string>

#include <ros/time.h>
#include <rosbag/exceptions.h>

#include "diffusion_facilitator/core/config/command_line.h"
#include "diffusion_facilitator/core/config/output_path.h"
#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/ros/session_bag_writer.h"

using namespace diffusion_facilitator;

namespace {

int sessionToBag(int argc, char** argv) {
  CommandLine cli("session_to_bag",
                  "Writes a session folder as a rosbag: JPEG frames on [/NS]/image_raw/compressed, camera_info,\n"
                  "and the keypoints as People, stamped start-time + i / fps. Topics are global names, so that\n"
                  "replay.launch plays the bag as it is (docs/simulator.md).",
                  {{"camera", "topic namespace of the camera (none: /image_raw/compressed)", ""},
                   {"frame-id", "header.frame_id of every message", "camera"},
                   {"keypoints-topic", "topic of the estimator-like keypoints", "people"},
                   {"ground-truth-topic", "also write the session's clean keypoints on this topic", ""},
                   {"start-time", "stamp of frame 0, seconds (ROS time 0 means unset)", "1.0"},
                   {"no-images", "keypoints only, even if the session has frames", "", true},
                   {"lz4", "compress the bag's chunks", "", true},
                   {"overwrite", "replace an existing OUT.bag (kept until the new one is complete)", "", true}});
  cli.withoutConfig();
  cli.acceptPositional("SESSION OUT.bag", "the session folder and the bag to write", 2, 2);
  if (!cli.parse(argc, argv)) return 0;
  SessionBagOptions o;
  o.camera = cli.get("camera");
  o.frame_id = cli.get("frame-id");
  o.keypoints_topic = cli.get("keypoints-topic");
  o.ground_truth_topic = cli.get("ground-truth-topic");
  o.start_time = cli.getDouble("start-time");
  if (!(o.start_time > 0.0)) throw UsageError("option --start-time: must be positive (ROS time 0 means unset)");
  o.images = !cli.flag("no-images");
  o.lz4 = cli.flag("lz4");
  o.overwrite = cli.flag("overwrite");
  const std::string& session_dir = cli.positional()[0];
  const std::string& bag = cli.positional()[1];
  checkOutputPath(bag, {session_dir}, o.overwrite,
                  "OUT.bag");  // before opening the session (writeSessionBag checks too)

  ros::Time::init();
  const Session s = Session::open(session_dir);
  const SessionBagSummary sum = writeSessionBag(s, bag, o);
  std::printf("wrote %s: %lld frames at %g fps; %lld images on %s, %lld on %s, %lld People on %s\n", bag.c_str(),
              static_cast<long long>(sum.frames), s.info().fps, static_cast<long long>(sum.images),
              sum.image_topic.c_str(), static_cast<long long>(sum.camera_infos), sum.info_topic.c_str(),
              static_cast<long long>(sum.keypoint_messages), sum.keypoints_topic.c_str());
  return 0;
}

// rosbag's exceptions (e.g. BagIOException on a full disk) as the tool's one-line errors, exit 1.
int sessionToBagTool(int argc, char** argv) {
  try {
    return sessionToBag(argc, argv);
  } catch (const rosbag::BagException& e) {
    throw FormatError(std::string("rosbag: ") + e.what());
  }
}

}  // namespace

int main(int argc, char** argv) { return runTool("session_to_bag", sessionToBagTool, argc, argv); }
