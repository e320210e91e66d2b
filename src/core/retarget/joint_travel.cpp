#include "diffusion_facilitator/core/retarget/joint_travel.h"

#include <algorithm>
#include <cmath>

#include "diffusion_facilitator/core/errors.h"

namespace diffusion_facilitator {

JointTravel::JointTravel(std::vector<std::string> joint_names)
    : names_(std::move(joint_names)), travel_(names_.size(), 0.0), low_(names_.size()), high_(names_.size()) {}

void JointTravel::add(const std::vector<double>& positions) {
  if (positions.size() != names_.size())
    throw InputError("joint travel: " + std::to_string(positions.size()) + " positions for " +
                     std::to_string(names_.size()) + " joints");
  for (std::size_t j = 0; j < positions.size(); ++j)
    if (!std::isfinite(positions[j])) throw InputError("joint travel: " + names_[j] + " is not finite");
  for (std::size_t j = 0; j < positions.size(); ++j) {
    if (commands_ == 0) {
      low_[j] = high_[j] = positions[j];
    } else {
      travel_[j] += std::abs(positions[j] - last_[j]);
      low_[j] = std::min(low_[j], positions[j]);
      high_[j] = std::max(high_[j], positions[j]);
    }
  }
  last_ = positions;
  ++commands_;
}

}  // namespace diffusion_facilitator
