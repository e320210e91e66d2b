// The renderer draws people where their keypoints are, varies light and noise, and keeps the frame size.
#include <gtest/gtest.h>

#include <cmath>

#include <opencv2/imgproc.hpp>

#include "diffusion_facilitator/core/config/config_node.h"
#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/pose/keypoint_formats.h"
#include "diffusion_facilitator/core/session/session_writer.h"
#include "diffusion_facilitator/core/sim/scene_renderer.h"
#include "diffusion_facilitator/core/sim/simulator.h"

namespace diffusion_facilitator {
namespace {

SimulatorConfig config() {
  ConfigNode cfg;
  cfg.set("duration_s", "2");
  return loadSimulatorConfig(cfg);
}

TEST(SceneRenderer, PeopleAppearAtTheirKeypoints) {
  const SimulatorConfig c = config();
  Simulator sim(c);
  SceneRenderer renderer(c, sim.shapes(), sim.seatFrames(), 5);
  const SimFrame& f = sim.step();
  const cv::Mat img = renderer.render(f);
  ASSERT_EQ(img.cols, 1920);
  ASSERT_EQ(img.rows, 960);
  ASSERT_EQ(img.type(), CV_8UC3);
  cv::Mat diff;
  cv::absdiff(img, renderer.background(), diff);
  cv::Mat gray;
  cv::cvtColor(diff, gray, cv::COLOR_BGR2GRAY);
  // At every visible neck and nose of every person the picture differs from the empty room.
  for (const Person& p : f.truth.people)
    for (int j : {kNeck, kNose, kRShoulder, kLShoulder}) {
      const Keypoint& k = p.keypoints[j];
      if (!k.valid()) continue;
      const cv::Rect r(static_cast<int>(k.x) - 2, static_cast<int>(k.y) - 2, 5, 5);
      const cv::Rect clipped = r & cv::Rect(0, 0, 1920, 960);
      // Summed over the colour channels: a yellow shirt on a beige wall differs in colour more than in grey.
      EXPECT_GT(cv::norm(diff(clipped), cv::NORM_L1) / clipped.area(), 25.0) << "person " << p.id << " joint " << j;
    }
  // Far from everyone (the ceiling) only lighting and noise differ.
  EXPECT_LT(cv::mean(gray(cv::Rect(0, 0, 1920, 100)))[0], 20.0);
  // Noise: the image is not piecewise constant.
  cv::Scalar mean, stddev;
  cv::meanStdDev(img(cv::Rect(900, 20, 40, 40)), mean, stddev);
  EXPECT_GT(stddev[0], 1.0);
}

TEST(SceneRenderer, FramesDifferAndEncodeAsJpeg) {
  const SimulatorConfig c = config();
  Simulator sim(c);
  SceneRenderer renderer(c, sim.shapes(), sim.seatFrames(), 5);
  const cv::Mat a = renderer.render(sim.step()).clone();
  for (int i = 0; i < 20; ++i) sim.step();
  const cv::Mat b = renderer.render(sim.step());
  EXPECT_GT(cv::norm(a, b, cv::NORM_L1), 0.0);
  const auto jpeg = encodeJpeg(b, 90);
  EXPECT_GT(jpeg.size(), 10000u);
  EXPECT_EQ(jpeg[0], 0xFF);
  EXPECT_EQ(jpeg[1], 0xD8);
}

TEST(SceneRenderer, WrongFrameIsAnInputError) {
  const SimulatorConfig c = config();
  Simulator sim(c);
  SceneRenderer renderer(c, sim.shapes(), sim.seatFrames(), 5);
  SimFrame bad = sim.step();
  bad.skeletons.pop_back();
  EXPECT_THROW(renderer.render(bad), InputError);
}

}  // namespace
}  // namespace diffusion_facilitator
