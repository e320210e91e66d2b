// The group-discussion simulator: a turn-taking discussion, the people's bodies and behaviour, and the
// estimator-like keypoints, frame by frame. Rendering is separate (SceneRenderer), so a keypoints-only
// session costs almost nothing, and the keypoints are the same with and without rendering.
#pragma once

#include <memory>
#include <vector>

#include "diffusion_facilitator/core/pose/equirect_geometry.h"
#include "diffusion_facilitator/core/pose/keypoint.h"
#include "diffusion_facilitator/core/session/session.h"
#include "diffusion_facilitator/core/sim/behaviour.h"
#include "diffusion_facilitator/core/sim/body_model.h"
#include "diffusion_facilitator/core/sim/discussion.h"
#include "diffusion_facilitator/core/sim/estimator_noise.h"
#include "diffusion_facilitator/core/sim/sim_config.h"

namespace diffusion_facilitator {

struct SimFrame {
  std::int64_t index = -1;
  double stamp = 0.0;
  // The people the camera sees. With `facilitator: robot` the facilitator's seat is the robot's, so only
  // the participants are here (a robot is not what a person-pose estimator reports).
  PeopleFrame truth;      // clean projection (visible joints, confidence 1)
  PeopleFrame keypoints;  // as an estimator gives them
  // Seat order, one per seat whoever sits there (the simulated facilitator's body with `facilitator: robot`;
  // the renderer leaves that seat empty).
  std::vector<Skeleton3D> skeletons;
  int speaker = -1;
};

// Independent random streams derived from one seed (splitmix64), so that e.g. the renderer's noise does not
// change the keypoints.
std::uint64_t deriveSeed(std::uint64_t seed, std::uint64_t stream);

class Simulator {
 public:
  // Throws ConfigError for an impossible seat layout.
  explicit Simulator(const SimulatorConfig& config);

  const SimulatorConfig& config() const { return config_; }
  std::int64_t frameCount() const { return frame_count_; }
  bool done() const { return next_index_ >= frame_count_; }
  // Advances one frame. Throws InputError past the end.
  const SimFrame& step();

  const std::vector<SeatSpec>& seats() const { return config_.scene.seats; }
  const std::vector<BodyShape>& shapes() const { return shapes_; }
  const std::vector<SeatFrame>& seatFrames() const { return seat_frames_; }
  int facilitatorId() const;
  const std::vector<Invitation>& invites() const;
  std::vector<SpeakingTurn> timeline() const;

  // The metadata of the session made so far (frame_count = frames stepped); `extra` holds the speaking
  // timeline, the invitations, who took the facilitator's seat (`facilitator`: human or robot) and the
  // resolved simulator settings. The seats and facilitator_id are recorded either way.
  SessionInfo sessionInfo(const std::string& name) const;

 private:
  SimulatorConfig config_;
  EquirectGeometry geometry_;
  std::int64_t frame_count_;
  std::int64_t next_index_ = 0;
  std::vector<BodyShape> shapes_;
  std::vector<SeatFrame> seat_frames_;
  std::unique_ptr<Discussion> discussion_;
  std::vector<std::unique_ptr<PersonBehaviour>> behaviours_;
  FacilitatorBehaviour* facilitator_ = nullptr;
  std::size_t facilitator_index_ = 0;
  std::unique_ptr<EstimatorNoise> noise_;
  SimFrame frame_;
  std::vector<Body25Pose> previous_clean_;
  SceneView view_;
};

}  // namespace diffusion_facilitator
