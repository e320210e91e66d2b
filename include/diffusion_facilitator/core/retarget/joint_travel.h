// How far each robot joint moves over a run of commands: the summed |step| (travel) and the range. The
// measure of "the robot moves" that the closed-loop test and rollout_policy report.
#pragma once

#include <string>
#include <vector>

namespace diffusion_facilitator {

class JointTravel {
 public:
  explicit JointTravel(std::vector<std::string> joint_names);
  // One command, a position per joint in joint_names() order. Throws InputError for another count or a
  // non-finite position.
  void add(const std::vector<double>& positions);

  const std::vector<std::string>& jointNames() const { return names_; }
  std::size_t commands() const { return commands_; }
  double travel(std::size_t joint) const { return travel_[joint]; }
  double range(std::size_t joint) const { return commands_ ? high_[joint] - low_[joint] : 0.0; }

 private:
  std::vector<std::string> names_;
  std::vector<double> travel_, low_, high_, last_;
  std::size_t commands_ = 0;
};

}  // namespace diffusion_facilitator
