// Behaviour of the simulator: determinism, scene layout, errors, the facilitator's reactions.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <set>

#include "diffusion_facilitator/core/config/config_node.h"
#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/pose/keypoint_formats.h"
#include "diffusion_facilitator/core/sim/simulator.h"

namespace diffusion_facilitator {
namespace {

SimulatorConfig config(const std::vector<std::string>& overrides) {
  ConfigNode cfg;
  cfg.set("render", "false");
  cfg.applyOverrides(overrides);
  return loadSimulatorConfig(cfg);
}

TEST(SimConfig, ShippedFileEqualsBuiltInDefaults) {
  const ConfigNode file = ConfigNode::loadFile(std::string(DF_SOURCE_DIR) + "/config/simulator.yaml");
  for (const std::string& style : styleNames()) {
    ConfigNode a = file;
    a.set("style", style);
    ConfigNode b;
    b.set("style", style);
    EXPECT_EQ(YAML::Dump(loadSimulatorConfig(a).resolved), YAML::Dump(loadSimulatorConfig(b).resolved)) << style;
  }
}

TEST(SimConfig, UnknownStyleIsAConfigError) {
  try {
    config({"style=rapper"});
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("music_teacher"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parseFacilitatorStyle("painter"), ConfigError);
}

TEST(SimConfig, FacilitatorSeatIsHumanOrRobot) {
  EXPECT_EQ(config({}).facilitator, FacilitatorSeat::kHuman);
  const SimulatorConfig robot = config({"facilitator=robot"});
  EXPECT_EQ(robot.facilitator, FacilitatorSeat::kRobot);
  EXPECT_EQ(robot.resolved["facilitator"].as<std::string>(), "robot");
  try {
    config({"facilitator=android"});
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("human, robot"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parseFacilitatorSeat("cat"), ConfigError);
  for (const std::string& name : facilitatorSeatNames())
    EXPECT_EQ(facilitatorSeatName(parseFacilitatorSeat(name)), name);
}

TEST(SimConfig, ImpossibleSeatLayoutsAreConfigErrors) {
  // Two seats at the same azimuth.
  EXPECT_THROW(config({"scene.seat_azimuths_deg=[0, 60, 60, 180, -120, -60]"}), ConfigError);
  // Same place across the seam: 180 and -180.
  EXPECT_THROW(config({"scene.seat_azimuths_deg=[0, 60, 120, 180, -180, -60]"}), ConfigError);
  // No facilitator, two facilitators.
  EXPECT_THROW(
      config({"scene.seat_roles=[participant, participant, participant, participant, participant, participant]"}),
      ConfigError);
  EXPECT_THROW(
      config({"scene.seat_roles=[facilitator, facilitator, participant, participant, participant, participant]"}),
      ConfigError);
  // Roles and azimuths of different lengths; an unknown role; an unknown key.
  EXPECT_THROW(config({"scene.seat_roles=[facilitator, participant]"}), ConfigError);
  EXPECT_THROW(config({"scene.seat_roles=[facilitator, judge, participant, participant, participant, participant]"}),
               ConfigError);
  EXPECT_THROW(config({"scene.seat_spacing=3"}), ConfigError);
  EXPECT_THROW(config({"image_width=1000", "image_height=960"}), ConfigError);
  try {
    config({"scene.seat_azimuths_deg=[0, 60, 65, 180, -120, -60]"});
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("seats 1 and 2"), std::string::npos) << e.what();
  }
}

TEST(Simulator, SameSeedSameSessionOtherSeedOther) {
  auto run = [](std::uint64_t seed) {
    Simulator sim(config({"duration_s=20", "seed=" + std::to_string(seed)}));
    std::vector<double> xs;
    while (!sim.done()) {
      const SimFrame& f = sim.step();
      for (const Person& p : f.keypoints.people)
        for (const Keypoint& k : p.keypoints) xs.push_back(k.valid() ? k.x + 3.0 * k.y + 7.0 * k.confidence : -1.0);
    }
    return std::make_pair(xs, YAML::Dump(sim.sessionInfo("s").extra));
  };
  const auto a = run(7), b = run(7), c = run(8);
  EXPECT_EQ(a.first, b.first);
  EXPECT_EQ(a.second, b.second);
  EXPECT_NE(a.first, c.first);
}

TEST(Simulator, DefaultSceneHasSixPeopleOneAcrossTheSeam) {
  Simulator sim(config({"duration_s=2"}));
  const SimFrame& f = sim.step();
  ASSERT_EQ(f.truth.people.size(), 6u);
  int facilitators = 0;
  bool seam_person = false;
  for (const Person& p : f.truth.people) {
    if (p.role == Role::kFacilitator) ++facilitators;
    EXPECT_TRUE(p.keypoints[kNeck].valid());
    EXPECT_TRUE(p.keypoints[kRWrist].valid());
    EXPECT_TRUE(p.keypoints[kNose].valid());
    // Seated behind a table: the feet are hidden.
    EXPECT_FALSE(p.keypoints[kLBigToe].valid());
    double min_x = 1e9, max_x = -1e9;
    for (const Keypoint& k : p.keypoints)
      if (k.valid()) {
        min_x = std::min(min_x, k.x);
        max_x = std::max(max_x, k.x);
        EXPECT_GE(k.x, 0.0);
        EXPECT_LT(k.x, 1920.0);
        EXPECT_GE(k.y, 0.0);
        EXPECT_LT(k.y, 960.0);
      }
    if (min_x < 100 && max_x > 1820) seam_person = true;  // split by the seam
    // Upright: the neck above the mid-hip (smaller y) when the hip is seen.
    if (p.keypoints[kMidHip].valid()) {
      EXPECT_LT(p.keypoints[kNeck].y, p.keypoints[kMidHip].y);
    }
  }
  EXPECT_EQ(facilitators, 1);
  EXPECT_TRUE(seam_person);
  // The facilitator sits straight ahead, at the image centre.
  EXPECT_NEAR(f.truth.facilitator()->keypoints[kNeck].x, 959.5, 5.0);
}

TEST(Simulator, KeypointsAreNoisyVersionsOfTheTruth) {
  Simulator sim(config({"duration_s=30"}));
  double sum = 0;
  long n = 0, missing = 0;
  while (!sim.done()) {
    const SimFrame& f = sim.step();
    for (std::size_t i = 0; i < f.truth.people.size(); ++i)
      for (int j = 0; j < 25; ++j) {
        const Keypoint& t = f.truth.people[i].keypoints[j];
        const Keypoint& k = f.keypoints.people[i].keypoints[j];
        if (!t.valid()) {
          EXPECT_FALSE(k.valid());
          continue;
        }
        if (!k.valid()) {
          ++missing;
          continue;
        }
        EXPECT_GT(k.confidence, 0.0);
        EXPECT_LE(k.confidence, 1.0);
        double dx = std::fabs(k.x - t.x);
        dx = std::min(dx, 1920.0 - dx);
        sum += std::hypot(dx, k.y - t.y);
        ++n;
      }
  }
  const double mean_error = sum / n;
  EXPECT_GT(mean_error, 0.3);
  EXPECT_LT(mean_error, 5.0);
  EXPECT_GT(missing, 0);  // some points drop out
}

// Angle of the facilitator's face: the nose's horizontal offset from the neck (pixels, seam-free here).
double noseOffset(const SimFrame& f) {
  const Person* p = f.truth.facilitator();
  return p->keypoints[kNose].x - p->keypoints[kNeck].x;
}

TEST(Simulator, FacilitatorLooksAtTheSpeakerNodsAndInvites) {
  Simulator sim(config({"duration_s=600", "seed=3"}));
  // Participants on the facilitator's image-left (azimuth < 0) and image-right (azimuth > 0).
  std::map<int, double> azimuth;
  for (const SeatSpec& s : sim.seats()) azimuth[s.id] = s.azimuth;
  double left_sum = 0, right_sum = 0;
  long left_n = 0, right_n = 0;
  double min_pitch_y = 1e9, max_pitch_y = -1e9;
  while (!sim.done()) {
    const SimFrame& f = sim.step();
    if (f.speaker > 0 && std::fabs(azimuth[f.speaker]) < 2.5) {
      if (azimuth[f.speaker] < 0) {
        left_sum += noseOffset(f);
        ++left_n;
      } else {
        right_sum += noseOffset(f);
        ++right_n;
      }
    }
    const Person* p = f.truth.facilitator();
    const double rel = p->keypoints[kNose].y - p->keypoints[kNeck].y;
    min_pitch_y = std::min(min_pitch_y, rel);
    max_pitch_y = std::max(max_pitch_y, rel);
  }
  ASSERT_GT(left_n, 100);
  ASSERT_GT(right_n, 100);
  // Gaze follows the speaker: the face turns toward the side of the image the speaker is on.
  EXPECT_LT(left_sum / left_n, right_sum / right_n - 3.0);
  // Nods move the nose up and down relative to the neck.
  EXPECT_GT(max_pitch_y - min_pitch_y, 3.0);
  // Invitations happen, go to one of the two quietest, and both choices are used.
  const auto& invites = sim.invites();
  ASSERT_GE(invites.size(), 6u);
  std::set<bool> hands;
  int first = 0, second = 0;
  for (const Invitation& e : invites) {
    hands.insert(e.right_hand);
    EXPECT_TRUE(e.target == e.candidates[0] || e.target == e.candidates[1]);
    (e.target == e.candidates[0] ? first : second)++;
  }
  EXPECT_EQ(hands.size(), 2u);
  EXPECT_GT(first, 0);
  EXPECT_GT(second, 0);
  // Invited turns are in the timeline.
  int invited_turns = 0;
  for (const SpeakingTurn& t : sim.timeline()) invited_turns += t.invited ? 1 : 0;
  EXPECT_GT(invited_turns, 0);
}

TEST(Simulator, SessionInfoRecordsTimelineSeatsAndSettings) {
  Simulator sim(config({"duration_s=30", "style=musician", "seed=11"}));
  while (!sim.done()) sim.step();
  const SessionInfo info = sim.sessionInfo("demo");
  EXPECT_EQ(info.style, "musician");
  EXPECT_EQ(info.seed, 11u);
  EXPECT_EQ(info.frame_count, sim.frameCount());
  EXPECT_EQ(info.facilitator_id, 0);
  ASSERT_EQ(info.seats.size(), 6u);
  EXPECT_NEAR(std::fabs(info.seats[3].azimuth), M_PI, 1e-9);
  ASSERT_TRUE(info.extra["speaking_timeline"].IsSequence());
  EXPECT_GT(info.extra["speaking_timeline"].size(), 1u);
  EXPECT_EQ(info.extra["simulator"]["style"].as<std::string>(), "musician");
  EXPECT_THROW(sim.step(), InputError);
}

TEST(Simulator, RobotSeatLeavesTheFacilitatorOutAndTheParticipantsUnchanged) {
  // Long enough for invitations (the facilitator's behaviour still runs and is recorded).
  const std::vector<std::string> common = {"duration_s=40", "seed=5"};
  std::vector<std::string> robot_overrides = common;
  robot_overrides.push_back("facilitator=robot");
  Simulator human(config(common)), robot(config(robot_overrides));
  ASSERT_EQ(human.frameCount(), robot.frameCount());
  const int facilitator_id = human.facilitatorId();
  while (!human.done()) {
    const SimFrame& h = human.step();
    const SimFrame& r = robot.step();
    EXPECT_EQ(r.speaker, h.speaker);
    ASSERT_EQ(r.skeletons.size(), h.skeletons.size());  // one per seat, the robot's included
    for (const PeopleFrame* f : {&r.truth, &r.keypoints}) {
      EXPECT_EQ(f->facilitator(), nullptr);
      for (const Person& p : f->people) EXPECT_NE(p.id, facilitator_id);
    }
    // The participants, in seat order, bit for bit (same random streams).
    std::vector<const Person*> participants;
    for (const Person& p : h.keypoints.people)
      if (p.role != Role::kFacilitator) participants.push_back(&p);
    ASSERT_EQ(r.keypoints.people.size(), participants.size()) << "frame " << h.index;
    ASSERT_EQ(r.truth.people.size(), participants.size());
    for (std::size_t i = 0; i < participants.size(); ++i) {
      const Person& a = *participants[i];
      const Person& b = r.keypoints.people[i];
      ASSERT_EQ(b.id, a.id);
      EXPECT_EQ(b.role, Role::kParticipant);
      for (int j = 0; j < kBody25Count; ++j) {
        // Bitwise (x, y and confidence), not within a tolerance.
        EXPECT_EQ(std::memcmp(&a.keypoints[j], &b.keypoints[j], sizeof(Keypoint)), 0)
            << "frame " << h.index << " person " << a.id << " joint " << j;
      }
    }
  }
  const SessionInfo hi = human.sessionInfo("h"), ri = robot.sessionInfo("r");
  EXPECT_EQ(hi.extra["facilitator"].as<std::string>(), "human");
  EXPECT_EQ(ri.extra["facilitator"].as<std::string>(), "robot");
  EXPECT_EQ(ri.extra["simulator"]["facilitator"].as<std::string>(), "robot");
  // The seats and the facilitator's seat id are recorded as for the human session; so are the timeline and
  // the (unseen) facilitator's invitations.
  EXPECT_EQ(ri.facilitator_id, hi.facilitator_id);
  ASSERT_EQ(ri.seats.size(), hi.seats.size());
  EXPECT_EQ(YAML::Dump(ri.extra["speaking_timeline"]), YAML::Dump(hi.extra["speaking_timeline"]));
  EXPECT_EQ(YAML::Dump(ri.extra["invitations"]), YAML::Dump(hi.extra["invitations"]));
}

}  // namespace
}  // namespace diffusion_facilitator
