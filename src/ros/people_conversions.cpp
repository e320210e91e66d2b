#include "diffusion_facilitator/ros/people_conversions.h"

#include <cmath>
#include <string>

#include "diffusion_facilitator/core/errors.h"

namespace diffusion_facilitator {

People toPeopleMsg(const PeopleFrame& frame, const std_msgs::Header& header) {
  People msg;
  msg.header = header;
  msg.image_width = static_cast<std::uint32_t>(frame.image_width);
  msg.image_height = static_cast<std::uint32_t>(frame.image_height);
  msg.people.reserve(frame.people.size());
  for (const Person& p : frame.people) {
    TrackedPerson out;
    out.id = p.id;
    out.role = static_cast<std::uint8_t>(p.role);
    out.keypoints.resize(p.keypoints.size());
    for (std::size_t j = 0; j < p.keypoints.size(); ++j) {
      const Keypoint& k = p.keypoints[j];
      out.keypoints[j].x = static_cast<float>(k.valid() ? k.x : 0.0);
      out.keypoints[j].y = static_cast<float>(k.valid() ? k.y : 0.0);
      out.keypoints[j].confidence = static_cast<float>(k.valid() ? k.confidence : 0.0);
    }
    msg.people.push_back(std::move(out));
  }
  return msg;
}

PeopleFrame fromPeopleMsg(const People& msg) {
  PeopleFrame frame;
  frame.stamp = msg.header.stamp.toSec();
  frame.image_width = static_cast<int>(msg.image_width);
  frame.image_height = static_cast<int>(msg.image_height);
  for (const auto& in : msg.people) {
    if (in.keypoints.size() != 25)
      throw InputError("People message: person " + std::to_string(in.id) + " has " +
                       std::to_string(in.keypoints.size()) + " keypoints, BODY_25 needs 25");
    Person p;
    p.id = in.id;
    p.role = in.role <= 2 ? static_cast<Role>(in.role) : Role::kUnknown;
    for (std::size_t j = 0; j < 25; ++j) {
      const auto& k = in.keypoints[j];
      if (std::isfinite(k.x) && std::isfinite(k.y) && k.confidence > 0) p.keypoints[j] = {k.x, k.y, k.confidence};
    }
    frame.people.push_back(p);
  }
  return frame;
}

}  // namespace diffusion_facilitator
