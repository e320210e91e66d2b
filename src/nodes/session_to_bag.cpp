// Converts a session folder into a rosbag (see include/diffusion_facilitator/ros/session_bag_writer.h).
//   session_to_bag SESSION OUT.bag [--camera NS] [--frame-id camera] [--keypoints-topic people]
//                  [--ground-truth-topic people_ground_truth] [--start-time 1.0] [--no-images] [--lz4]
#include <iostream>
#include <string>

#include <ros/time.h>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/ros/session_bag_writer.h"

int main(int argc, char** argv) {
  using namespace diffusion_facilitator;
  SessionBagOptions o;
  std::string session_dir, bag;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) throw ConfigError(a + " needs a value");
      return argv[++i];
    };
    try {
      if (a == "--camera") o.camera = next();
      else if (a == "--frame-id") o.frame_id = next();
      else if (a == "--keypoints-topic") o.keypoints_topic = next();
      else if (a == "--ground-truth-topic") o.ground_truth_topic = next();
      else if (a == "--start-time") o.start_time = std::stod(next());
      else if (a == "--no-images") o.images = false;
      else if (a == "--lz4") o.lz4 = true;
      else if (!a.empty() && a[0] == '-') throw ConfigError("unknown option " + a);
      else if (session_dir.empty()) session_dir = a;
      else bag = a;
    } catch (const std::exception& e) {
      std::cerr << "session_to_bag: " << e.what() << "\n";
      return 2;
    }
  }
  if (session_dir.empty() || bag.empty()) {
    std::cerr << "usage: session_to_bag SESSION OUT.bag [--camera NS] [--frame-id camera] [--keypoints-topic people]\n"
                 "       [--ground-truth-topic TOPIC] [--start-time 1.0] [--no-images] [--lz4]\n";
    return 2;
  }
  try {
    ros::Time::init();
    const Session s = Session::open(session_dir);
    const SessionBagSummary sum = writeSessionBag(s, bag, o);
    std::cout << "wrote " << bag << ": " << sum.frames << " frames at " << s.info().fps << " fps; " << sum.images
              << " images on " << sum.image_topic << ", " << sum.camera_infos << " on " << sum.info_topic << ", "
              << sum.keypoint_messages << " People on " << sum.keypoints_topic << "\n";
    return 0;
  } catch (const Error& e) {
    std::cerr << "session_to_bag: " << e.what() << "\n";
    return 1;
  }
}
