#include "ros/people_replay.h"

#include <filesystem>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/pose/frame_size.h"
#include "diffusion_facilitator/core/session/openpose_json.h"
#include "diffusion_facilitator/core/session/session.h"
#include "diffusion_facilitator/ros/people_conversions.h"

namespace diffusion_facilitator {

PeopleReplay::PeopleReplay(ros::NodeHandle& nh, ros::NodeHandle& private_nh) {
  std::string source;
  if (!private_nh.getParam("source", source) || source.empty())
    throw ConfigError("parameter ~source is required: a session folder or a folder of OpenPose JSON files");
  double rate = 29.97;
  if (std::filesystem::exists(std::filesystem::path(source) / "session.yaml")) {
    const Session session = Session::open(source);
    rate = session.info().fps;
    for (std::int64_t i = 0; i < session.frameCount(); ++i) frames_.push_back(session.keypoints(i));
  } else {
    const int width = private_nh.param("image_width", kDefaultFrameWidth);
    const int height = private_nh.param("image_height", kDefaultFrameHeight);
    frames_ = readOpenPoseJsonFolder(source);
    for (PeopleFrame& f : frames_) {
      if (f.image_width <= 0) f.image_width = width;
      if (f.image_height <= 0) f.image_height = height;
    }
  }
  if (frames_.empty()) throw FormatError(source + ": no frames to replay");
  rate = private_nh.param("rate", rate);
  if (!(rate > 0)) throw ConfigError("parameter ~rate must be positive, got " + std::to_string(rate));
  loop_ = private_nh.param("loop", false);
  frame_id_ = private_nh.param<std::string>("frame_id", "camera");
  publisher_ = nh.advertise<People>("people", 10);
  diagnostics_ = std::make_unique<NodeDiagnostics>(nh, private_nh, source);
  people_out_ = &diagnostics_->addRate("people out", 0.95 * rate, 1.05 * rate);
  diagnostics_->add("replay", [this](diagnostic_updater::DiagnosticStatusWrapper& st) {
    st.summary(diagnostic_msgs::DiagnosticStatus::OK,
               next_ >= frames_.size() && !loop_ ? "all frames published" : "replaying");
    st.add("frames published", next_);
    st.add("frames", frames_.size());
  });
  ROS_INFO("people_replay: %zu frames from %s at %.2f Hz", frames_.size(), source.c_str(), rate);
  timer_ = nh.createTimer(ros::Duration(1.0 / rate), &PeopleReplay::publishNext, this);
}

void PeopleReplay::publishNext(const ros::TimerEvent&) {
  if (next_ >= frames_.size()) {
    if (!loop_) {
      timer_.stop();
      ROS_INFO("people_replay: all %zu frames published", frames_.size());
      return;
    }
    next_ = 0;
  }
  std_msgs::Header header;
  header.stamp = ros::Time::now();
  header.seq = static_cast<std::uint32_t>(next_);
  header.frame_id = frame_id_;
  publisher_.publish(toPeopleMsg(frames_[next_], header));
  people_out_->tick();
  ++next_;
}

}  // namespace diffusion_facilitator
