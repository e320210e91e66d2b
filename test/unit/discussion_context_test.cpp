// The discussion context (ObservationSpec::discussion_context oracle): the moment read from a timeline counts
// only what has happened, the quietest two are the simulator's, each participant's context sits in the slot
// that holds their keypoints, and the spec carries the setting through YAML (older files observe none).
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include "diffusion_facilitator/core/dataset/discussion_timeline.h"
#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/observation/discussion_context.h"
#include "diffusion_facilitator/core/observation/keypoint_features.h"
#include "diffusion_facilitator/core/observation/observation_spec.h"
#include "learning_test_session.h"

using namespace diffusion_facilitator;

namespace {
std::vector<SpeakingTurn> turns() {
  // Seat 2 speaks 1-4 s, seat 1 5-6 s, seat 2 again from 9 s to 12 s.
  return {{2, 1.0, 4.0, false}, {1, 5.0, 6.0, false}, {2, 9.0, 12.0, true}};
}
const std::vector<int> kParticipants = {1, 2, 3};
}  // namespace

TEST(DiscussionMoment, CountsOnlyWhatHasHappened) {
  const DiscussionMoment start = discussionMomentAt(turns(), kParticipants, 0.5);
  EXPECT_EQ(start.speaker, -1);
  EXPECT_DOUBLE_EQ(start.silence_s, 0.5);  // since the start: nobody has held the floor yet
  const DiscussionMoment during = discussionMomentAt(turns(), kParticipants, 3.0);
  EXPECT_EQ(during.speaker, 2);
  EXPECT_DOUBLE_EQ(during.silence_s, 0.0);
  for (const auto& [id, seconds] : during.spoken_s) EXPECT_DOUBLE_EQ(seconds, 0.0) << id;  // counted when it ends
  const DiscussionMoment pause = discussionMomentAt(turns(), kParticipants, 8.0);
  EXPECT_EQ(pause.speaker, -1);
  EXPECT_NEAR(pause.silence_s, 2.0, 1e-12);
  ASSERT_EQ(pause.spoken_s.size(), 3u);
  EXPECT_DOUBLE_EQ(pause.spoken_s[0].second, 1.0);  // seat 1
  EXPECT_DOUBLE_EQ(pause.spoken_s[1].second, 3.0);  // seat 2
  EXPECT_DOUBLE_EQ(pause.spoken_s[2].second, 0.0);  // seat 3
  // The two who have spoken least: seat 3 (0 s), then seat 1 (1 s).
  EXPECT_EQ(pause.quietest(), (std::vector<int>{3, 1}));
  // Ties go to the lower seat id, as in the simulator.
  DiscussionMoment tie;
  tie.spoken_s = {{4, 0.0}, {2, 0.0}, {3, 0.0}};
  EXPECT_EQ(tie.quietest(), (std::vector<int>{2, 3}));
}

TEST(DiscussionContext, EachParticipantsContextSitsInTheirKeypointSlot) {
  ObservationSpec spec;
  spec.max_people = 4;
  EXPECT_EQ(discussionContextDim(spec), 0);
  EXPECT_EQ(observationFeatureDim(spec), keypointFeatureDim(spec));
  spec.discussion_context = DiscussionContext::kOracle;
  ASSERT_EQ(discussionContextDim(spec), 1 + 3 * kDiscussionFeaturesPerSlot);
  EXPECT_EQ(observationFeatureDim(spec), keypointFeatureDim(spec) + discussionContextDim(spec));

  PeopleFrame f;
  f.image_width = 480;
  f.image_height = 240;
  // Listed out of azimuth order; the slots sort them as the keypoint features do.
  f.people.push_back(test_session::makePerson(0, Role::kFacilitator, 240.0, 120.0));
  f.people.push_back(test_session::makePerson(3, Role::kParticipant, 400.0, 120.0));
  f.people.push_back(test_session::makePerson(1, Role::kParticipant, 80.0, 120.0));
  f.people.push_back(test_session::makePerson(2, Role::kParticipant, 160.0, 120.0));
  const std::vector<const Person*> slots = keypointSlotPeople(f, spec);
  ASSERT_EQ(slots.size(), 4u);
  ASSERT_TRUE(slots[0] && slots[1] && slots[2] && slots[3]);
  EXPECT_EQ(slots[0]->id, 0);
  // The same persons as the keypoint features' slots: slot k's azimuth features belong to slots[k].
  const std::vector<float> keypoints = keypointFrameFeatures(f, spec);
  auto azimuth = [&](std::size_t k) {
    return std::atan2(keypoints[k * kKeypointFeaturesPerPerson + 1], keypoints[k * kKeypointFeaturesPerPerson + 2]);
  };
  for (std::size_t k = 1; k < 3; ++k) EXPECT_LT(azimuth(k), azimuth(k + 1)) << "slot " << k;
  EXPECT_EQ(slots[1]->id, 1);
  EXPECT_EQ(slots[2]->id, 2);
  EXPECT_EQ(slots[3]->id, 3);

  DiscussionMoment m = discussionMomentAt(turns(), kParticipants, 10.0);  // seat 2 holds the floor
  const std::vector<float> c = discussionContextFeatures(m, f, spec);
  ASSERT_EQ(c.size(), static_cast<std::size_t>(discussionContextDim(spec)));
  EXPECT_EQ(c[0], 0.f);  // no silence
  auto slot = [&](int k, int feature) { return c[static_cast<std::size_t>(1 + (k - 1) * 3 + feature)]; };
  EXPECT_EQ(slot(2, 0), 1.f);  // seat 2 speaks, in slot 2
  EXPECT_EQ(slot(1, 0), 0.f);
  EXPECT_EQ(slot(3, 0), 0.f);
  EXPECT_EQ(slot(3, 1), 1.f);  // seat 3 and seat 1 are the quietest (0 s, 1 s; seat 2's 3 s)
  EXPECT_EQ(slot(1, 1), 1.f);
  EXPECT_EQ(slot(2, 1), 0.f);
  EXPECT_NEAR(slot(1, 2), 0.25f, 1e-6);  // shares of the 4 s spoken
  EXPECT_NEAR(slot(2, 2), 0.75f, 1e-6);
  EXPECT_EQ(slot(3, 2), 0.f);

  // A long silence is capped; a person out of view leaves an empty slot.
  m = discussionMomentAt(turns(), kParticipants, 40.0);
  f.people.pop_back();  // seat 2 leaves the view
  const std::vector<float> later = discussionContextFeatures(m, f, spec);
  EXPECT_FLOAT_EQ(later[0], static_cast<float>(kDiscussionSilenceCapSeconds));
  for (int feature = 0; feature < 3; ++feature) EXPECT_EQ(later[static_cast<std::size_t>(1 + 2 * 3 + feature)], 0.f);
  m.silence_s = std::nan("");
  EXPECT_THROW(discussionContextFeatures(m, f, spec), InputError);
  f.image_width = 0;
  m.silence_s = 1.0;
  EXPECT_THROW(discussionContextFeatures(m, f, spec), InputError);
}

TEST(DiscussionContext, TheSpecCarriesItAndOlderFilesObserveNone) {
  ObservationSpec spec;
  spec.discussion_context = DiscussionContext::kOracle;
  const YAML::Node node = spec.toYaml();
  EXPECT_EQ(node["discussion_context"].as<std::string>(), "oracle");
  EXPECT_EQ(ObservationSpec::fromYaml(node, "test").discussion_context, DiscussionContext::kOracle);
  YAML::Node older = YAML::Clone(node);
  older.remove("discussion_context");
  EXPECT_EQ(ObservationSpec::fromYaml(older, "test").discussion_context, DiscussionContext::kNone);
  older["discussion_context"] = "psychic";
  EXPECT_THROW(ObservationSpec::fromYaml(older, "test"), FormatError);
  // A checkpoint and a dataset that differ in it are told apart by name.
  ObservationSpec none;
  try {
    spec.requireSame(none, "checkpoint c", "dataset d");
    ADD_FAILURE() << "specs differing in discussion_context passed";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("discussion_context"), std::string::npos) << e.what();
  }
  // Only the keypoints conditioning has slots to put it beside.
  spec.conditioning = Conditioning::kPlotted;
  EXPECT_THROW(spec.validate(), ConfigError);
}
