// The plain data of pose keypoints: a keypoint, a person and the people of one frame.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace diffusion_facilitator {

// A 2D keypoint in pixels of the source frame. confidence 0 means "missing"; x and y are then meaningless.
struct Keypoint {
  double x = 0.0;
  double y = 0.0;
  double confidence = 0.0;

  bool valid() const { return confidence > 0.0; }
};

// BODY_25 pose: always 25 entries, in BODY_25 order.
using Body25Pose = std::array<Keypoint, 25>;

enum class Role : std::uint8_t { kUnknown = 0, kParticipant = 1, kFacilitator = 2 };

std::string roleName(Role role);
// "unknown", "participant", "facilitator"; throws ConfigError otherwise.
Role parseRole(const std::string& name);

struct Person {
  int id = -1;  // stable track id; -1 if untracked
  Role role = Role::kUnknown;
  Body25Pose keypoints{};

  int validCount() const;
};

// Everyone seen in one frame of a W x H equirectangular image.
struct PeopleFrame {
  std::int64_t frame_index = 0;
  double stamp = 0.0;  // seconds since the start of the session (or the image header stamp)
  int image_width = 0;
  int image_height = 0;
  std::vector<Person> people;

  // The first person with role kFacilitator, or nullptr.
  const Person* facilitator() const;
};

// `frame` with its facilitator replaced by `facilitator` (added where the frame has none), or with no
// facilitator where `facilitator` is null. For observations that show the facilitator of another moment.
PeopleFrame withFacilitator(PeopleFrame frame, const Person* facilitator);

}  // namespace diffusion_facilitator
