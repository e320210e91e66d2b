// SkeletonMapper: known 2D skeletons give known angles.
#include <gtest/gtest.h>

#include <cmath>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/retarget/skeleton_mapper.h"
#include "retarget_test_skeleton.h"

using namespace diffusion_facilitator;
using test::restingSkeleton;

namespace {

const EquirectGeometry kFrame(1920, 960);

double angle(const MeasuredAngles& a, MappedQuantity q) {
  const auto& v = a[static_cast<int>(q)];
  EXPECT_TRUE(v.has_value()) << mappedQuantityKey(q);
  return v.value_or(NAN);
}

}  // namespace

TEST(RetargetMapper, RestingSkeletonGivesZeroAngles) {
  const MeasuredAngles a = SkeletonMapper(SkeletonGeometry{}).measure(restingSkeleton(), kFrame);
  for (int i = 0; i < kMappedQuantityCount; ++i)
    EXPECT_NEAR(angle(a, static_cast<MappedQuantity>(i)), 0.0, 1e-9)
        << mappedQuantityKey(static_cast<MappedQuantity>(i));
}

TEST(RetargetMapper, ArmsOutSidewaysAreRollAndBentForearmIsElbow) {
  Body25Pose p = restingSkeleton();
  // Right arm straight out to the person's right (image left), left forearm bent up by 90 degrees.
  p[kRElbow] = {910.0 - 75.0, 480.0, 0.9};
  p[kRWrist] = {910.0 - 145.0, 480.0, 0.9};
  p[kLWrist] = {1010.0 + 70.0, 555.0, 0.9};
  const MeasuredAngles a = SkeletonMapper(SkeletonGeometry{}).measure(p, kFrame);
  EXPECT_NEAR(angle(a, MappedQuantity::kRightShoulderRoll), M_PI / 2, 1e-9);
  EXPECT_NEAR(angle(a, MappedQuantity::kRightShoulderPitch), 0.0, 1e-9);
  EXPECT_NEAR(angle(a, MappedQuantity::kRightElbow), 0.0, 1e-9);
  EXPECT_NEAR(angle(a, MappedQuantity::kLeftElbow), M_PI / 2, 1e-9);
  EXPECT_NEAR(angle(a, MappedQuantity::kLeftShoulderRoll), 0.0, 1e-9);
}

TEST(RetargetMapper, ForeshortenedUpperArmIsPitch) {
  Body25Pose p = restingSkeleton();
  p[kRElbow] = {910.0, 480.0 + 37.5, 0.9};  // half the full length: pointing 60 degrees forwards
  p[kRWrist] = {910.0, 480.0 + 80.0, 0.9};
  p[kLElbow] = {1010.0, 480.0 - 37.5, 0.9};  // above the shoulder: raised forwards past horizontal
  const MeasuredAngles a = SkeletonMapper(SkeletonGeometry{}).measure(p, kFrame);
  EXPECT_NEAR(angle(a, MappedQuantity::kRightShoulderPitch), M_PI / 3, 1e-9);
  EXPECT_NEAR(angle(a, MappedQuantity::kLeftShoulderPitch), M_PI - M_PI / 3, 1e-9);
  EXPECT_NEAR(angle(a, MappedQuantity::kLeftShoulderRoll), 0.0, 1e-9);
}

TEST(RetargetMapper, HeadTurnsAndNods) {
  Body25Pose p = restingSkeleton();
  p[kNose].x += 12.5;  // towards the person's left: half of head_yaw_ratio's 25 px
  const MeasuredAngles turned = SkeletonMapper(SkeletonGeometry{}).measure(p, kFrame);
  EXPECT_NEAR(angle(turned, MappedQuantity::kHeadPan), std::asin(0.5), 1e-9);
  p = restingSkeleton();
  p[kNose].y += 17.5;  // nose lower: half of head_pitch_ratio's 35 px -> looks down by 30 degrees
  const MeasuredAngles nodded = SkeletonMapper(SkeletonGeometry{}).measure(p, kFrame);
  EXPECT_NEAR(angle(nodded, MappedQuantity::kHeadTilt), M_PI / 6, 1e-9);
}

TEST(RetargetMapper, FacilitatorSplitByTheSeamMeasuresLikeOneInView) {
  Body25Pose p = restingSkeleton(960.0);
  p[kRElbow] = {910.0 - 50.0, 480.0 + 40.0, 0.9};
  p[kNose].x -= 7.0;
  const MeasuredAngles centred = SkeletonMapper(SkeletonGeometry{}).measure(p, kFrame);
  Body25Pose split = p;
  for (Keypoint& k : split) {
    if (!k.valid()) continue;
    k.x = std::fmod(k.x - 960.0 + 1920.0 + 10.0, 1920.0);  // the neck lands 10 px right of the seam
  }
  ASSERT_GT(split[kRShoulder].x, 1800.0);  // the right shoulder is on the other edge
  const MeasuredAngles across = SkeletonMapper(SkeletonGeometry{}).measure(split, kFrame);
  for (int i = 0; i < kMappedQuantityCount; ++i) {
    const auto q = static_cast<MappedQuantity>(i);
    EXPECT_NEAR(angle(across, q), angle(centred, q), 1e-9) << mappedQuantityKey(q);
  }
}

TEST(RetargetMapper, MissingKeypointsLeaveAnglesUnmeasured) {
  Body25Pose p = restingSkeleton();
  p[kLElbow].confidence = 0.0;
  p[kRWrist].confidence = 0.05;  // below min_confidence
  MeasuredAngles a = SkeletonMapper(SkeletonGeometry{}).measure(p, kFrame);
  EXPECT_FALSE(a[static_cast<int>(MappedQuantity::kLeftShoulderPitch)]);
  EXPECT_FALSE(a[static_cast<int>(MappedQuantity::kLeftElbow)]);
  EXPECT_FALSE(a[static_cast<int>(MappedQuantity::kRightElbow)]);
  EXPECT_TRUE(a[static_cast<int>(MappedQuantity::kRightShoulderRoll)]);
  p[kRShoulder].confidence = 0.0;  // no shoulder line: nothing at all
  a = SkeletonMapper(SkeletonGeometry{}).measure(p, kFrame);
  for (const auto& v : a) EXPECT_FALSE(v);
}

TEST(RetargetMapper, NonFiniteKeypointIsAnInputError) {
  Body25Pose p = restingSkeleton();
  p[kRWrist].x = NAN;
  EXPECT_THROW(SkeletonMapper(SkeletonGeometry{}).measure(p, kFrame), InputError);
  p[kRWrist].confidence = 0.0;  // a missing keypoint's coordinates do not matter
  EXPECT_NO_THROW(SkeletonMapper(SkeletonGeometry{}).measure(p, kFrame));
}
