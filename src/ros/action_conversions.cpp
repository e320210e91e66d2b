#include "diffusion_facilitator/ros/action_conversions.h"

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/pose/keypoint_formats.h"

namespace diffusion_facilitator {

FacilitatorAction toActionMsg(const PolicyPrediction& prediction, const PeopleFrame& people,
                              const std_msgs::Header& header, double step_period) {
  const auto n = static_cast<Eigen::Index>(prediction.joints.size());
  if (prediction.dx.cols() != n || prediction.dy.cols() != n || prediction.dx.rows() != prediction.dy.rows() ||
      prediction.dx.rows() < 1)
    throw InputError("policy prediction: deltas of " + std::to_string(prediction.dx.rows()) + "x" +
                     std::to_string(prediction.dx.cols()) + " for " + std::to_string(n) + " joints");
  const auto& names = formatInfo(KeypointFormat::kBody25).joint_names;
  const Person* facilitator = people.facilitator();
  FacilitatorAction msg;
  msg.header = header;
  msg.image_width = static_cast<std::uint32_t>(std::max(0, people.image_width));
  msg.image_height = static_cast<std::uint32_t>(std::max(0, people.image_height));
  msg.steps = static_cast<std::uint32_t>(prediction.dx.rows());
  msg.step_period = static_cast<float>(step_period);
  for (int j : prediction.joints) {
    if (j < 0 || j >= kBody25Count) throw InputError("policy prediction: BODY_25 index " + std::to_string(j));
    msg.joint_names.push_back(names[static_cast<std::size_t>(j)]);
    Keypoint2D k;
    if (facilitator && facilitator->keypoints[static_cast<std::size_t>(j)].valid()) {
      const Keypoint& src = facilitator->keypoints[static_cast<std::size_t>(j)];
      k.x = static_cast<float>(src.x);
      k.y = static_cast<float>(src.y);
      k.confidence = static_cast<float>(src.confidence);
    }
    msg.current.push_back(k);
  }
  msg.dx.reserve(static_cast<std::size_t>(prediction.dx.size()));
  msg.dy.reserve(static_cast<std::size_t>(prediction.dy.size()));
  // The prediction is cumulative from the current pose; the message carries per-step movements.
  const PolicyPrediction steps = perStepDeltas(prediction);
  for (Eigen::Index s = 0; s < steps.dx.rows(); ++s)
    for (Eigen::Index c = 0; c < n; ++c) {
      msg.dx.push_back(steps.dx(s, c));
      msg.dy.push_back(steps.dy(s, c));
    }
  return msg;
}

RetargetInput fromActionMsg(const FacilitatorAction& msg) {
  RetargetInput in;
  in.stamp = msg.header.stamp.toSec();
  in.image_width = static_cast<int>(msg.image_width);
  in.image_height = static_cast<int>(msg.image_height);
  const std::size_t n = msg.joint_names.size();
  if (msg.current.size() != n)
    throw InputError("facilitator action: " + std::to_string(n) + " joint names but " +
                     std::to_string(msg.current.size()) + " current keypoints");
  if (msg.dx.size() != msg.steps * n || msg.dy.size() != msg.steps * n)
    throw InputError("facilitator action: " + std::to_string(msg.steps) + " steps x " + std::to_string(n) +
                     " joints need " + std::to_string(msg.steps * n) + " deltas, got " + std::to_string(msg.dx.size()) +
                     " dx and " + std::to_string(msg.dy.size()) + " dy");
  for (const std::string& name : msg.joint_names) {
    const int j = jointIndex(KeypointFormat::kBody25, name);
    if (j < 0) throw InputError("facilitator action: '" + name + "' is not a BODY_25 joint name");
    in.joints.push_back(j);
  }
  for (const Keypoint2D& k : msg.current) in.current.push_back(Keypoint{k.x, k.y, k.confidence});
  in.dx.resize(msg.steps, static_cast<Eigen::Index>(n));
  in.dy.resize(msg.steps, static_cast<Eigen::Index>(n));
  for (std::uint32_t s = 0; s < msg.steps; ++s)
    for (std::size_t c = 0; c < n; ++c) {
      in.dx(s, static_cast<Eigen::Index>(c)) = msg.dx[s * n + c];
      in.dy(s, static_cast<Eigen::Index>(c)) = msg.dy[s * n + c];
    }
  return in;
}

}  // namespace diffusion_facilitator
