#include "diffusion_facilitator/core/pose/keypoint.h"

#include <algorithm>
#include <optional>

#include "diffusion_facilitator/core/errors.h"

namespace diffusion_facilitator {

std::string roleName(Role role) {
  switch (role) {
    case Role::kParticipant:
      return "participant";
    case Role::kFacilitator:
      return "facilitator";
    case Role::kUnknown:
      break;
  }
  return "unknown";
}

Role parseRole(const std::string& name) {
  if (name == "unknown") return Role::kUnknown;
  if (name == "participant") return Role::kParticipant;
  if (name == "facilitator") return Role::kFacilitator;
  throw ConfigError("unknown role '" + name + "': allowed values are unknown, participant, facilitator");
}

int Person::validCount() const {
  int count = 0;
  for (const Keypoint& k : keypoints) count += k.valid() ? 1 : 0;
  return count;
}

const Person* PeopleFrame::facilitator() const {
  for (const Person& p : people)
    if (p.role == Role::kFacilitator) return &p;
  return nullptr;
}

PeopleFrame withFacilitator(PeopleFrame frame, const Person* facilitator) {
  // Copied first: `facilitator` may point into `frame`'s own people.
  const std::optional<Person> replacement = facilitator ? std::optional<Person>(*facilitator) : std::nullopt;
  frame.people.erase(std::remove_if(frame.people.begin(), frame.people.end(),
                                    [](const Person& p) { return p.role == Role::kFacilitator; }),
                     frame.people.end());
  if (replacement) {
    frame.people.push_back(*replacement);
    frame.people.back().role = Role::kFacilitator;
  }
  return frame;
}

}  // namespace diffusion_facilitator
