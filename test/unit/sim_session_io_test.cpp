// Writing simulated sessions to disk and reading them back in the session form.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "diffusion_facilitator/core/config/config_node.h"
#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/pose/keypoint_formats.h"
#include "diffusion_facilitator/core/session/displacement_stats.h"
#include "diffusion_facilitator/core/session/session.h"
#include "diffusion_facilitator/core/session/session_writer.h"
#include "diffusion_facilitator/core/session/speaking_timeline.h"
#include "diffusion_facilitator/core/sim/scene_renderer.h"
#include "diffusion_facilitator/core/sim/simulator.h"
#include "simulated_session.h"

namespace diffusion_facilitator {
namespace {
namespace fs = std::filesystem;

fs::path tempDir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("df_sim_io_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  return p;
}

TEST(SessionWriter, SimulatedSessionRoundTrips) {
  const fs::path dir = tempDir("roundtrip");
  ConfigNode cfg;
  cfg.set("duration_s", "1");
  cfg.set("style", "music_teacher");
  const SimulatorConfig c = loadSimulatorConfig(cfg);
  Simulator sim(c);
  SceneRenderer renderer(c, sim.shapes(), sim.seatFrames(), 2);
  SessionWriterOptions o;
  o.images = true;
  SessionWriter w(dir.string(), o);
  DisplacementAccumulator acc(c.image_width);
  std::vector<PeopleFrame> kps;
  while (!sim.done()) {
    const SimFrame& f = sim.step();
    const cv::Mat img = renderer.render(f);
    w.writeFrame(f.keypoints, &f.truth, &img);
    acc.add(f.keypoints);
    kps.push_back(f.keypoints);
  }
  w.finish(sim.sessionInfo("rt"));
  const Session s = Session::open(dir.string());
  EXPECT_EQ(s.frameCount(), sim.frameCount());
  EXPECT_EQ(s.info().style, "music_teacher");
  EXPECT_EQ(s.info().frames_kind, "images");
  EXPECT_EQ(s.info().seats.size(), 6u);
  EXPECT_TRUE(s.info().extra["speaking_timeline"].IsSequence());
  EXPECT_TRUE(s.hasGroundTruth());
  ASSERT_NE(s.keypoints(5).facilitator(), nullptr);
  EXPECT_EQ(s.keypoints(5).facilitator()->id, 0);
  EXPECT_NEAR(s.keypoints(5).people[2].keypoints[kNeck].x, kps[5].people[2].keypoints[kNeck].x, 0.01);
  const cv::Mat img = s.image(3);
  EXPECT_EQ(img.cols, 1920);
  EXPECT_EQ(img.rows, 960);
  const DisplacementStats a = acc.stats(), b = facilitatorDisplacementStats(s);
  EXPECT_EQ(a.pairs, b.pairs);
  EXPECT_NEAR(a.mean, b.mean, 0.01);
  EXPECT_NEAR(a.max, b.max, 0.01);
  // A second writer does not overwrite the finished session by accident.
  EXPECT_THROW(SessionWriter(dir.string(), o), InputError);
  fs::remove_all(dir);
}

TEST(SpeakingTimeline, FramesDuringTurnsAreSpeakingTheRestSilence) {
  const fs::path dir = tempDir("timeline");
  ConfigNode cfg;
  cfg.set("duration_s", "20");
  const Session s = writeSimulatedSession(dir.string(), cfg);
  const std::vector<bool> speaking = speakingFrames(s);
  ASSERT_EQ(speaking.size(), static_cast<std::size_t>(s.frameCount()));
  const YAML::Node turns = s.info().extra["speaking_timeline"];
  ASSERT_GT(turns.size(), 0u);
  // A frame in the middle of the first turn speaks; one before it (the session starts in silence) does not.
  const double start = turns[0]["start_s"].as<double>(), end = turns[0]["end_s"].as<double>();
  EXPECT_TRUE(speaking[static_cast<std::size_t>(std::lround((start + end) / 2 * s.info().fps))]);
  if (start > 0.1) {
    EXPECT_FALSE(speaking[0]);
  }
  const auto talking = std::count(speaking.begin(), speaking.end(), true);
  EXPECT_GT(talking, 0);
  EXPECT_LT(talking, s.frameCount());
  fs::remove_all(dir);
}

TEST(SpeakingTimeline, TheSimulatorsTurnsAndInvitationsReadBackAsWritten) {
  // The simulator writes its records through the readers' own format (speakingTimelineYaml,
  // invitationsYaml): what a session says is exactly what the simulator drew.
  const fs::path dir = tempDir("records");
  ConfigNode cfg;
  cfg.set("duration_s", "90");
  cfg.set("discussion.invite_pause_prob", "0.8");
  const Session s = writeSimulatedSession(dir.string(), cfg);
  Simulator sim(loadSimulatorConfig(cfg));  // the same draws again (the simulator is deterministic)
  while (!sim.done()) sim.step();
  const std::vector<SpeakingTurn> drawn_turns = sim.timeline(), turns = speakingTurns(s);
  ASSERT_EQ(turns.size(), drawn_turns.size());
  for (std::size_t i = 0; i < turns.size(); ++i) {
    EXPECT_EQ(turns[i].speaker, drawn_turns[i].speaker);
    EXPECT_DOUBLE_EQ(turns[i].start_s, drawn_turns[i].start_s);
    EXPECT_DOUBLE_EQ(turns[i].end_s, drawn_turns[i].end_s);
    EXPECT_EQ(turns[i].invited, drawn_turns[i].invited);
  }
  const std::vector<Invitation>& drawn = sim.invites();
  const std::vector<Invitation> invitations = sessionInvitations(s);
  ASSERT_GE(drawn.size(), 2u);
  ASSERT_EQ(invitations.size(), drawn.size());
  // Both hands drawn, so that a writer dropping the hand (the reader's default is right) fails the test.
  const auto right = std::count_if(drawn.begin(), drawn.end(), [](const Invitation& e) { return e.right_hand; });
  ASSERT_GT(right, 0);
  ASSERT_LT(right, static_cast<std::ptrdiff_t>(drawn.size()));
  for (std::size_t i = 0; i < drawn.size(); ++i) {
    EXPECT_DOUBLE_EQ(invitations[i].time_s, drawn[i].time_s);
    EXPECT_EQ(invitations[i].target, drawn[i].target);
    EXPECT_EQ(invitations[i].candidates, drawn[i].candidates);
    EXPECT_EQ(invitations[i].right_hand, drawn[i].right_hand);
  }
  fs::remove_all(dir);
}

TEST(SessionWriter, FramesMustComeInOrderWithWhatWasAnnounced) {
  const fs::path dir = tempDir("order");
  SessionWriterOptions o;
  SessionWriter w(dir.string(), o);
  PeopleFrame f;
  f.frame_index = 1;
  EXPECT_THROW(w.writeFrame(f, &f), InputError);  // frame 0 first
  f.frame_index = 0;
  EXPECT_THROW(w.writeFrame(f, nullptr), InputError);  // ground truth announced
  w.writeFrame(f, &f);
  EXPECT_EQ(w.framesWritten(), 1);
  fs::remove_all(dir);
}

// A session of `frames` keypoint-only frames (a person id per session, to tell them apart) in `dir`.
void writeSmallSession(const fs::path& dir, int frames, int person_id, bool overwrite, bool finish = true) {
  SessionWriterOptions o;
  o.ground_truth = false;
  o.overwrite = overwrite;
  SessionWriter w(dir.string(), o);
  for (int i = 0; i < frames; ++i) {
    PeopleFrame f;
    f.frame_index = i;
    f.image_width = 1920;
    f.image_height = 960;
    Person p;
    p.id = person_id;
    p.keypoints[kNeck] = Keypoint{100.0 + i, 200.0, 0.9};
    f.people.push_back(p);
    w.writeFrame(f);
  }
  if (!finish) return;  // the writer is dropped unfinished, as after an exception
  SessionInfo info;
  info.name = "small";
  info.fps = 30.0;
  info.image_width = 1920;
  info.image_height = 960;
  w.finish(info);
}

TEST(SessionWriter, AReplacementKeepsTheOldSessionWholeUntilItIsFinished) {
  const fs::path dir = tempDir("replace");
  writeSmallSession(dir, 5, 7, false);
  // An unfinished replacement (a full disk, an exception) leaves the old session as it was, and nothing else.
  writeSmallSession(dir, 3, 8, true, false);
  {
    const Session s = Session::open(dir.string());
    EXPECT_EQ(s.frameCount(), 5);
    EXPECT_EQ(s.keypoints(4).people.at(0).id, 7);
  }
  EXPECT_FALSE(fs::exists(dir / ".session.tmp"));
  // A finished one replaces it entirely: no frame of the old session is left behind.
  writeSmallSession(dir, 3, 8, true);
  const Session s = Session::open(dir.string());
  EXPECT_EQ(s.frameCount(), 3);
  EXPECT_EQ(s.keypoints(2).people.at(0).id, 8);
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(dir / "keypoints")) files += e.is_regular_file() ? 1 : 0;
  EXPECT_EQ(files, 3u);
  EXPECT_FALSE(fs::exists(dir / ".session.tmp"));
  EXPECT_FALSE(fs::exists(dir / ".session.old"));
  fs::remove_all(dir);
}

TEST(DisplacementStats, SeamAwareAndOnlyValidPairs) {
  DisplacementAccumulator acc(1920);
  auto frame = [](double x, double y, double c) {
    PeopleFrame f;
    Person p;
    p.id = 0;
    p.role = Role::kFacilitator;
    p.keypoints[kRWrist] = {x, y, c};
    f.people.push_back(p);
    return f;
  };
  acc.add(frame(1918.0, 100.0, 0.9));
  acc.add(frame(2.0, 103.0, 0.9));   // across the seam: 4 px right, 3 down = 5
  acc.add(frame(50.0, 50.0, 0.0));   // missing: no pair
  acc.add(frame(10.0, 100.0, 0.9));  // previous missing: no pair
  acc.add(frame(10.0, 110.0, 0.9));  // 10
  const DisplacementStats s = acc.stats();
  EXPECT_EQ(s.pairs, 2);
  EXPECT_NEAR(s.mean, 7.5, 1e-9);
  EXPECT_NEAR(s.max, 10.0, 1e-9);
  EXPECT_NEAR(s.range(), 5.0, 1e-9);
  EXPECT_NEAR(s.median, 7.5, 1e-9);  // an even count: the mean of the two middle values
  EXPECT_EQ(s.still_share, 0.0);
}

TEST(DisplacementStats, MedianAndTheShareOfStillFrames) {
  DisplacementAccumulator acc(1920);
  for (double x : {100.0, 100.1, 100.3, 105.3, 105.3, 105.8}) {  // moves 0.1, 0.2, 5, 0, 0.5
    PeopleFrame f;
    Person p;
    p.id = 0;
    p.role = Role::kFacilitator;
    p.keypoints[kRWrist] = {x, 200.0, 0.9};
    f.people.push_back(p);
    acc.add(f);
  }
  const DisplacementStats s = acc.stats();
  ASSERT_EQ(s.pairs, 5);
  EXPECT_NEAR(s.median, 0.2, 1e-9);
  EXPECT_NEAR(s.still_share, 3.0 / 5.0, 1e-12);  // 0.1, 0.2 and 0 are below kStillPxPerFrame; 0.5 and 5 are not
}

}  // namespace
}  // namespace diffusion_facilitator
