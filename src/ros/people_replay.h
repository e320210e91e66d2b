// Publishes recorded keypoints (a folder of OpenPose JSON, or a session folder) as People messages at
// the recording's frame rate: replays of sessions whose keypoints were extracted offline. Diagnostics: the
// replay rate and how many frames have gone out.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <ros/ros.h>

#include "diffusion_facilitator/core/pose/keypoint.h"
#include "diffusion_facilitator/ros/node_diagnostics.h"

namespace diffusion_facilitator {

class PeopleReplay {
 public:
  // Reads ~source (a session folder or an OpenPose JSON folder), ~rate (Hz; default: the session's fps or
  // 29.97), ~loop (false), ~frame_id ("camera"), ~image_width/~image_height (for plain JSON folders: 1920x960).
  // Throws diffusion_facilitator::Error when the source cannot be read.
  PeopleReplay(ros::NodeHandle& nh, ros::NodeHandle& private_nh);

 private:
  void publishNext(const ros::TimerEvent& event);

  ros::Publisher publisher_;
  std::unique_ptr<NodeDiagnostics> diagnostics_;  // the replay rate; frames published of how many
  diagnostic_updater::HeaderlessTopicDiagnostic* people_out_ = nullptr;
  ros::Timer timer_;
  std::vector<PeopleFrame> frames_;
  std::size_t next_ = 0;
  bool loop_ = false;
  std::string frame_id_;
};

}  // namespace diffusion_facilitator
