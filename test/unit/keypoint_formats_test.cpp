#include <gtest/gtest.h>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/pose/keypoint.h"
#include "diffusion_facilitator/core/pose/keypoint_formats.h"

namespace diffusion_facilitator {
namespace {

std::vector<Keypoint> numbered(std::size_t n, double scale = 1.0) {
  std::vector<Keypoint> points(n);
  for (std::size_t i = 0; i < n; ++i) points[i] = {scale * (10.0 + i), scale * (100.0 + 2.0 * i), 0.5 + 0.01 * i};
  return points;
}

TEST(KeypointFormats, InfoHasConsistentSizesAndLimbs) {
  for (KeypointFormat f :
       {KeypointFormat::kBody25, KeypointFormat::kCoco18, KeypointFormat::kCoco17, KeypointFormat::kRep155}) {
    const auto& info = formatInfo(f);
    for (const auto& [a, b] : info.limbs) {
      EXPECT_GE(a, 0);
      EXPECT_GE(b, 0);
      EXPECT_LT(a, static_cast<int>(info.joint_names.size())) << info.name;
      EXPECT_LT(b, static_cast<int>(info.joint_names.size())) << info.name;
    }
  }
  EXPECT_EQ(formatInfo(KeypointFormat::kBody25).joint_names.size(), 25u);
  EXPECT_EQ(formatInfo(KeypointFormat::kBody25).limbs.size(), 26u);
  EXPECT_EQ(body25DrawnLimbs().size(), 24u);
  EXPECT_EQ(formatInfo(KeypointFormat::kCoco18).joint_names.size(), 18u);
  EXPECT_EQ(formatInfo(KeypointFormat::kCoco17).joint_names.size(), 17u);
  EXPECT_EQ(jointIndex(KeypointFormat::kBody25, "RWrist"), kRWrist);
  EXPECT_EQ(jointIndex(KeypointFormat::kCoco17, "right_wrist"), 10);
  EXPECT_EQ(jointIndex(KeypointFormat::kRep155, "LEFT_EYE"), 14);
  EXPECT_EQ(jointIndex(KeypointFormat::kBody25, "Tail"), -1);
}

TEST(KeypointFormats, ParsesNamesAndRejectsUnknown) {
  EXPECT_EQ(parseKeypointFormat("BODY_25"), KeypointFormat::kBody25);
  EXPECT_EQ(parseKeypointFormat("coco-18"), KeypointFormat::kCoco18);
  EXPECT_EQ(parseKeypointFormat("COCO17"), KeypointFormat::kCoco17);
  EXPECT_EQ(parseKeypointFormat("rep155"), KeypointFormat::kRep155);
  try {
    parseKeypointFormat("MPI_15");
    FAIL() << "expected ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("MPI_15"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("BODY_25"), std::string::npos);
  }
}

TEST(KeypointFormats, Coco18RoundTripIsExact) {
  const auto coco = numbered(18);
  const Body25Pose body = toBody25(KeypointFormat::kCoco18, coco);
  EXPECT_DOUBLE_EQ(body[kRHip].x, coco[8].x);
  EXPECT_DOUBLE_EQ(body[kREye].x, coco[14].x);
  EXPECT_FALSE(body[kLBigToe].valid());
  // MidHip is synthesised from the hips with the smaller confidence.
  EXPECT_DOUBLE_EQ(body[kMidHip].x, (coco[8].x + coco[11].x) / 2);
  EXPECT_DOUBLE_EQ(body[kMidHip].confidence, std::min(coco[8].confidence, coco[11].confidence));
  const auto back = fromBody25(KeypointFormat::kCoco18, body);
  ASSERT_EQ(back.size(), coco.size());
  for (std::size_t i = 0; i < coco.size(); ++i) {
    EXPECT_DOUBLE_EQ(back[i].x, coco[i].x) << i;
    EXPECT_DOUBLE_EQ(back[i].y, coco[i].y) << i;
    EXPECT_DOUBLE_EQ(back[i].confidence, coco[i].confidence) << i;
  }
}

TEST(KeypointFormats, Coco17MapsSidesAndSynthesisesNeck) {
  const auto coco = numbered(17);
  const Body25Pose body = toBody25(KeypointFormat::kCoco17, coco);
  EXPECT_DOUBLE_EQ(body[kRWrist].x, coco[10].x);
  EXPECT_DOUBLE_EQ(body[kLWrist].x, coco[9].x);
  EXPECT_DOUBLE_EQ(body[kREye].x, coco[2].x);
  EXPECT_DOUBLE_EQ(body[kLEar].x, coco[3].x);
  EXPECT_DOUBLE_EQ(body[kNeck].x, (coco[5].x + coco[6].x) / 2);
  EXPECT_DOUBLE_EQ(body[kNeck].confidence, std::min(coco[5].confidence, coco[6].confidence));
  const auto back = fromBody25(KeypointFormat::kCoco17, body);
  for (std::size_t i = 0; i < coco.size(); ++i) EXPECT_DOUBLE_EQ(back[i].x, coco[i].x) << i;
}

TEST(KeypointFormats, SynthesisedPointIsMissingIfEitherSourceIs) {
  auto coco = numbered(17);
  coco[5] = {};  // left shoulder missing
  const Body25Pose body = toBody25(KeypointFormat::kCoco17, coco);
  EXPECT_FALSE(body[kNeck].valid());
  EXPECT_FALSE(body[kLShoulder].valid());
  EXPECT_TRUE(body[kRShoulder].valid());
}

TEST(KeypointFormats, Rep155SwapsEyesAndEarsAndIsNormalised) {
  auto rep = numbered(18, 0.001);
  const Body25Pose body = toBody25(KeypointFormat::kRep155, rep, 1920, 960);
  // REP-155 index 14 is LEFT_EYE.
  EXPECT_NEAR(body[kLEye].x, rep[14].x * 1920, 1e-9);
  EXPECT_NEAR(body[kREye].y, rep[15].y * 960, 1e-9);
  EXPECT_NEAR(body[kREar].x, rep[17].x * 1920, 1e-9);
  const auto back = fromBody25(KeypointFormat::kRep155, body, 1920, 960);
  for (std::size_t i = 0; i < rep.size(); ++i) {
    EXPECT_NEAR(back[i].x, rep[i].x, 1e-12) << i;
    EXPECT_NEAR(back[i].y, rep[i].y, 1e-12) << i;
  }
  EXPECT_THROW(toBody25(KeypointFormat::kRep155, rep), InputError);
}

TEST(KeypointFormats, WrongCountIsAnError) {
  EXPECT_THROW(toBody25(KeypointFormat::kCoco18, numbered(17)), InputError);
  EXPECT_THROW(toBody25(KeypointFormat::kBody25, numbered(18)), InputError);
}

TEST(KeypointFormats, ColoursAreOpenPoses) {
  EXPECT_EQ(body25Colors()[0][0], 255);
  EXPECT_EQ(body25Colors()[0][2], 85);
  EXPECT_EQ(body25Colors()[14][2], 255);
}

Person personAt(int id, Role role, double x) {
  Person p;
  p.id = id;
  p.role = role;
  p.keypoints[0] = {x, 50.0, 0.9};
  return p;
}

TEST(PeopleFrame, WithFacilitatorReplacesOnlyTheFacilitator) {
  PeopleFrame now;
  now.frame_index = 7;
  now.people = {personAt(1, Role::kParticipant, 10.0), personAt(0, Role::kFacilitator, 20.0),
                personAt(2, Role::kParticipant, 30.0)};
  const Person earlier = personAt(0, Role::kFacilitator, 25.0);
  const PeopleFrame out = withFacilitator(now, &earlier);
  ASSERT_EQ(out.people.size(), 3u);
  EXPECT_EQ(out.frame_index, 7);
  ASSERT_NE(out.facilitator(), nullptr);
  EXPECT_DOUBLE_EQ(out.facilitator()->keypoints[0].x, 25.0);
  int participants = 0;
  for (const Person& p : out.people)
    if (p.role == Role::kParticipant) {
      ++participants;
      EXPECT_DOUBLE_EQ(p.keypoints[0].x, p.id == 1 ? 10.0 : 30.0);
    }
  EXPECT_EQ(participants, 2);
}

TEST(PeopleFrame, WithFacilitatorAddsOneOrRemovesIt) {
  PeopleFrame none;
  none.people = {personAt(1, Role::kParticipant, 10.0)};
  const Person human = personAt(0, Role::kFacilitator, 20.0);
  const PeopleFrame added = withFacilitator(none, &human);
  ASSERT_EQ(added.people.size(), 2u);
  ASSERT_NE(added.facilitator(), nullptr);
  EXPECT_DOUBLE_EQ(added.facilitator()->keypoints[0].x, 20.0);

  const PeopleFrame removed = withFacilitator(added, nullptr);
  ASSERT_EQ(removed.people.size(), 1u);
  EXPECT_EQ(removed.facilitator(), nullptr);
  // The facilitator may come from the frame itself.
  const PeopleFrame same = withFacilitator(added, added.facilitator());
  ASSERT_EQ(same.people.size(), 2u);
  EXPECT_DOUBLE_EQ(same.facilitator()->keypoints[0].x, 20.0);
}

}  // namespace
}  // namespace diffusion_facilitator
