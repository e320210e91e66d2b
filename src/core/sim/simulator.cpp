#include "diffusion_facilitator/core/sim/simulator.h"
#include "diffusion_facilitator/core/config/software_version.h"

#include "diffusion_facilitator/core/errors.h"

namespace diffusion_facilitator {

std::uint64_t deriveSeed(std::uint64_t seed, std::uint64_t stream) {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ull * (stream + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

namespace {
enum Stream : std::uint64_t { kShapes = 1, kDiscussion = 2, kNoise = 3, kBehaviourBase = 100 };
}

Simulator::Simulator(const SimulatorConfig& config)
    : config_(config), geometry_(config.image_width, config.image_height), frame_count_(config.frameCount()) {
  validateSeats(config_.scene.seats);
  std::mt19937_64 shape_rng(deriveSeed(config_.seed, kShapes));
  const auto& seats = config_.scene.seats;
  for (std::size_t i = 0; i < seats.size(); ++i) {
    shapes_.push_back(sampleBodyShape(shape_rng));
    seat_frames_.push_back(makeSeatFrame(seats[i], config_.scene, shapes_.back()));
  }
  discussion_ = std::make_unique<Discussion>(config_.discussion, seats, config_.style_params.speak_share,
                                             deriveSeed(config_.seed, kDiscussion));
  for (std::size_t i = 0; i < seats.size(); ++i) {
    const std::uint64_t s = deriveSeed(config_.seed, kBehaviourBase + i);
    if (seats[i].role == Role::kFacilitator) {
      auto f = std::make_unique<FacilitatorBehaviour>(seats[i].id, seat_frames_[i], shapes_[i], config_.scene,
                                                      config_.style_params, config_.discussion, s);
      facilitator_ = f.get();
      facilitator_index_ = i;
      behaviours_.push_back(std::move(f));
    } else {
      behaviours_.push_back(
          std::make_unique<ParticipantBehaviour>(seats[i].id, seat_frames_[i], shapes_[i], config_.scene, 0.004, s));
    }
  }
  noise_ = std::make_unique<EstimatorNoise>(config_.estimator, geometry_, config_.fps, seats.size(),
                                            deriveSeed(config_.seed, kNoise));
  previous_clean_.assign(seats.size(), Body25Pose{});
  view_.discussion = discussion_.get();
  for (std::size_t i = 0; i < seats.size(); ++i) {
    view_.ids.push_back(seats[i].id);
    view_.seat_origins.push_back(seat_frames_[i].origin);
    view_.heads.push_back(seat_frames_[i].origin + seat_frames_[i].up * (shapes_[i].torso_length + 0.2));
  }
  frame_.skeletons.resize(seats.size());
}

int Simulator::facilitatorId() const { return discussion_->facilitatorId(); }
const std::vector<Invitation>& Simulator::invites() const { return facilitator_->invites(); }
std::vector<SpeakingTurn> Simulator::timeline() const {
  return discussion_->timeline(static_cast<double>(next_index_) / config_.fps);
}

const SimFrame& Simulator::step() {
  if (done()) throw InputError("Simulator::step: the session's " + std::to_string(frame_count_) + " frames are done");
  const double dt = 1.0 / config_.fps;
  const double t = static_cast<double>(next_index_) * dt;
  discussion_->step(t, dt);
  // The facilitator decides from what it sees (the previous frame's heads, the discussion state).
  facilitator_->act(t, *discussion_, view_);
  const auto& seats = config_.scene.seats;
  const bool robot_seat = config_.facilitator == FacilitatorSeat::kRobot;
  frame_.index = next_index_;
  frame_.stamp = t;
  frame_.speaker = discussion_->state().speaker;
  for (PeopleFrame* f : {&frame_.truth, &frame_.keypoints}) {
    f->frame_index = next_index_;
    f->stamp = t;
    f->image_width = config_.image_width;
    f->image_height = config_.image_height;
    f->people.clear();
  }
  for (std::size_t i = 0; i < seats.size(); ++i) {
    const BodyState state = behaviours_[i]->update(t, dt, view_);
    frame_.skeletons[i] = buildSkeleton(seat_frames_[i], shapes_[i], state, config_.scene);
    Person p;
    p.id = seats[i].id;
    p.role = seats[i].role;
    p.keypoints = projectSkeleton(frame_.skeletons[i], geometry_);
    Person k = p;
    const double large = seats[i].role == Role::kFacilitator ? config_.style_params.outlier_max_px : 90.0;
    k.keypoints = noise_->apply(i, p.keypoints, next_index_ == 0 ? p.keypoints : previous_clean_[i], large, t);
    previous_clean_[i] = p.keypoints;
    // The robot's seat: everything above still runs (the noise included), so that the random streams and the
    // participants are those of the human session; only the record of the person is left out.
    if (robot_seat && seats[i].role == Role::kFacilitator) continue;
    frame_.truth.people.push_back(p);
    frame_.keypoints.people.push_back(k);
  }
  for (std::size_t i = 0; i < seats.size(); ++i) view_.heads[i] = frame_.skeletons[i].head_center;
  ++next_index_;
  return frame_;
}

SessionInfo Simulator::sessionInfo(const std::string& name) const {
  SessionInfo info;
  info.name = name;
  info.source = "simulated";
  info.style = styleName(config_.style);
  info.fps = config_.fps;
  info.image_width = config_.image_width;
  info.image_height = config_.image_height;
  info.seed = config_.seed;
  info.software_version = softwareVersion();
  info.frame_count = next_index_;
  info.facilitator_id = facilitatorId();
  for (const SeatSpec& s : config_.scene.seats) info.seats.push_back({s.id, s.role, s.azimuth});
  info.extra = YAML::Node(YAML::NodeType::Map);
  // Readers tell a robot-facilitated session (no facilitator in the keypoint files) from a human one.
  info.extra["facilitator"] = facilitatorSeatName(config_.facilitator);
  info.extra["speaking_timeline"] = speakingTimelineYaml(timeline());
  info.extra["invitations"] = invitationsYaml(facilitator_->invites());
  info.extra["simulator"] = YAML::Clone(config_.resolved);
  return info;
}

}  // namespace diffusion_facilitator
