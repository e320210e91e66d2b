// What rviz and the annotated view show of people (core/pose/people_view.h): skeletons on the sphere, keys,
// labels and colours, the ledger of who left, and the annotated frame.
#include <gtest/gtest.h>

#include <cmath>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/pose/equirect_geometry.h"
#include "diffusion_facilitator/core/pose/keypoint_formats.h"
#include "diffusion_facilitator/core/pose/people_view.h"
#include "diffusion_facilitator/core/pose/pose_plot.h"

namespace diffusion_facilitator {
namespace {

Person upperBody(double x, int id, Role role) {
  Person p;
  p.id = id;
  p.role = role;
  p.keypoints[kNose] = {x, 380, 0.9};
  p.keypoints[kNeck] = {x, 420, 0.9};
  p.keypoints[kRShoulder] = {x - 40, 425, 0.9};
  p.keypoints[kRElbow] = {x - 50, 500, 0.9};
  p.keypoints[kLShoulder] = {x + 40, 425, 0.9};
  return p;
}

TEST(PeopleView, SkeletonLiesOnTheSphereWithItsBones) {
  const EquirectGeometry g(1920, 960);
  const SphereSkeleton s = skeletonOnSphere(upperBody(480, 3, Role::kParticipant), g, 1.5);
  ASSERT_EQ(s.joints.size(), 5u);
  for (const Eigen::Vector3d& j : s.joints) EXPECT_NEAR(j.norm(), 1.5, 1e-9);
  // nose-neck, neck-shoulders, shoulder-elbow: the drawn limbs among the five valid points
  EXPECT_EQ(s.bones.size(), 4u);
  for (const auto& [a, b] : s.bones) {
    EXPECT_LT(a, 5);
    EXPECT_LT(b, 5);
  }
  // The label floats above the highest joint (the nose).
  EXPECT_GT(s.label_position.z(), s.joints[0].z());
  EXPECT_THROW(skeletonOnSphere(upperBody(480, 3, Role::kParticipant), g, 0.0), InputError);
  EXPECT_TRUE(skeletonOnSphere(Person{}, g, 1.0).joints.empty());
}

TEST(PeopleView, KeysLabelsAndColoursByRole) {
  const Person participant = upperBody(100, 4, Role::kParticipant);
  const Person facilitator = upperBody(900, 7, Role::kFacilitator);
  const Person untracked = upperBody(1500, -1, Role::kUnknown);
  EXPECT_EQ(shownKey(participant, shownKind(participant), 0), 4);
  EXPECT_EQ(shownKey(facilitator, shownKind(facilitator), 0), 7);
  const int u0 = shownKey(untracked, shownKind(untracked), 0), u1 = shownKey(untracked, shownKind(untracked), 1);
  EXPECT_NE(u0, u1);
  EXPECT_GE(u0, 1000000);  // never a track id
  const int generated = shownKey(facilitator, ShownKind::kGeneratedFacilitator, 0);
  EXPECT_NE(generated, 7);
  EXPECT_NE(generated, u0);
  EXPECT_EQ(shownLabel(participant, shownKind(participant)), "participant 4");
  EXPECT_EQ(shownLabel(untracked, shownKind(untracked)), "untracked person");
  EXPECT_EQ(shownLabel(facilitator, ShownKind::kGeneratedFacilitator), "generated facilitator");
  // The facilitator, observed or generated, is not coloured like anyone else.
  const auto p = shownColour(ShownKind::kParticipant), f = shownColour(ShownKind::kObservedFacilitator),
             gen = shownColour(ShownKind::kGeneratedFacilitator), u = shownColour(ShownKind::kUnknown);
  EXPECT_NE(p, f);
  EXPECT_NE(gen, f);
  EXPECT_NE(gen, p);
  EXPECT_NE(u, f);
}

TEST(PeopleView, LedgerNamesWhoLeft) {
  ShownLedger ledger;
  EXPECT_TRUE(ledger.update({1, 2, 3}).empty());
  EXPECT_EQ(ledger.update({1, 3, 4}), std::vector<int>({2}));
  EXPECT_EQ(ledger.update({}), std::vector<int>({1, 3, 4}));
  EXPECT_TRUE(ledger.update({}).empty());  // deleted once, not again
}

TEST(PeopleView, AnnotatedViewIsTheDownscaledFrameWithSkeletons) {
  cv::Mat frame(960, 1920, CV_8UC3, cv::Scalar(40, 40, 40));
  PeopleFrame people;
  people.image_width = 1920;
  people.image_height = 960;
  people.people.push_back(upperBody(480, 1, Role::kParticipant));
  const cv::Mat view = annotatePeople(frame, people, 480);
  EXPECT_EQ(view.size(), cv::Size(480, 240));
  // Drawn pixels near the person (x 480 / 4 = 120), none far from them.
  auto changed = [&](int x0, int x1) {
    int n = 0;
    for (int y = 0; y < view.rows; ++y)
      for (int x = x0; x < x1; ++x) n += view.at<cv::Vec3b>(y, x) != cv::Vec3b(40, 40, 40) ? 1 : 0;
    return n;
  };
  EXPECT_GT(changed(100, 140), 20);
  EXPECT_EQ(changed(300, 360), 0);
  EXPECT_THROW(annotatePeople(cv::Mat(), people, 480), InputError);
  EXPECT_THROW(annotatePeople(frame, people, 0), InputError);
}

TEST(PeopleView, DrawPeopleOnACanvasMatchesThePlot) {
  PeopleFrame people;
  people.image_width = 1920;
  people.image_height = 960;
  people.people.push_back(upperBody(480, 1, Role::kParticipant));
  cv::Mat canvas(128, 128, CV_8UC3, cv::Scalar(255, 255, 255));
  drawPeople(canvas, people);
  EXPECT_EQ(cv::norm(canvas, plotPeople(people), cv::NORM_INF), 0.0);
  cv::Mat gray(10, 10, CV_8UC1);
  EXPECT_THROW(drawPeople(gray, people), InputError);
}

}  // namespace
}  // namespace diffusion_facilitator
