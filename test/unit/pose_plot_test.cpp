#include <gtest/gtest.h>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/pose/keypoint_formats.h"
#include "diffusion_facilitator/core/pose/pose_plot.h"

namespace diffusion_facilitator {
namespace {

bool isWhite(const cv::Vec3b& p) { return p[0] == 255 && p[1] == 255 && p[2] == 255; }

int nonWhiteInColumns(const cv::Mat& img, int x0, int x1) {
  int n = 0;
  for (int y = 0; y < img.rows; ++y)
    for (int x = x0; x < x1; ++x) n += isWhite(img.at<cv::Vec3b>(y, x)) ? 0 : 1;
  return n;
}

PeopleFrame oneArm(double shoulder_x, double elbow_x, double wrist_x) {
  PeopleFrame f;
  f.image_width = 1920;
  f.image_height = 960;
  Person p;
  p.keypoints[kRShoulder] = {shoulder_x, 400, 0.9};
  p.keypoints[kRElbow] = {elbow_x, 480, 0.9};
  p.keypoints[kRWrist] = {wrist_x, 560, 0.9};
  f.people.push_back(p);
  return f;
}

TEST(PosePlot, EmptyFrameIsWhite) {
  PeopleFrame f;
  f.image_width = 1920;
  f.image_height = 960;
  const cv::Mat img = plotPeople(f);
  EXPECT_EQ(img.size(), cv::Size(128, 128));
  EXPECT_EQ(img.type(), CV_8UC3);
  EXPECT_EQ(nonWhiteInColumns(img, 0, 128), 0);
}

TEST(PosePlot, DrawsLimbsInOpenPoseColours) {
  const cv::Mat img = plotPeople(oneArm(900, 950, 1000));
  EXPECT_GT(nonWhiteInColumns(img, 55, 70), 0);
  EXPECT_EQ(nonWhiteInColumns(img, 0, 50), 0);
  // The forearm (elbow -> wrist) is coloured by the wrist: RGB (255, 255, 0) = yellow, BGR (0, 255, 255).
  const cv::Vec3b mid = img.at<cv::Vec3b>(static_cast<int>(520 * 128.0 / 960), static_cast<int>(975 * 128.0 / 1920));
  EXPECT_LT(mid[0], 128);
  EXPECT_GT(mid[1], 128);
  EXPECT_GT(mid[2], 128);
}

TEST(PosePlot, LimbAcrossTheSeamIsDrawnAtBothEdgesNotAcrossTheImage) {
  const cv::Mat img = plotPeople(oneArm(1880, 1910, 30));
  EXPECT_GT(nonWhiteInColumns(img, 124, 128), 0);
  EXPECT_GT(nonWhiteInColumns(img, 0, 4), 0);
  EXPECT_EQ(nonWhiteInColumns(img, 20, 108), 0);
}

TEST(PosePlot, MissingPointsAreNotDrawnAndSizeIsChecked) {
  PeopleFrame f = oneArm(900, 950, 1000);
  for (auto& k : f.people[0].keypoints) k.confidence = 0;
  EXPECT_EQ(nonWhiteInColumns(plotPeople(f), 0, 128), 0);
  f.image_width = 0;
  EXPECT_THROW(plotPeople(f), InputError);
}

}  // namespace
}  // namespace diffusion_facilitator
