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

TEST(SceneRenderer, RobotSeatIsEmpty) {
  // Small frames keep it fast; the same seeds, so the human and the robot session differ only in the seat.
  auto make = [](const std::string& facilitator) {
    ConfigNode cfg;
    cfg.set("duration_s", "1");
    cfg.set("image_width", "480");
    cfg.set("image_height", "240");
    cfg.set("facilitator", facilitator);
    return loadSimulatorConfig(cfg);
  };
  const SimulatorConfig hc = make("human"), rc = make("robot");
  Simulator hs(hc), rs(rc);
  SceneRenderer hr(hc, hs.shapes(), hs.seatFrames(), 5), rr(rc, rs.shapes(), rs.seatFrames(), 5);
  const cv::Rect image(0, 0, 480, 240);
  for (int i = 0; !hs.done(); ++i) {
    const SimFrame& h = hs.step();
    const SimFrame& r = rs.step();
    if (i % 10 != 0) continue;
    const cv::Mat hi = hr.render(h), ri = rr.render(r);
    ASSERT_EQ(ri.size(), hi.size());
    ASSERT_EQ(ri.type(), hi.type());
    // The facilitator's region: the box around the human facilitator's visible joints (image centre, no seam).
    const Person* f = h.truth.facilitator();
    ASSERT_NE(f, nullptr);
    std::vector<cv::Point> pts;
    for (const Keypoint& k : f->keypoints)
      if (k.valid()) pts.emplace_back(static_cast<int>(k.x), static_cast<int>(k.y));
    const cv::Rect seat = cv::boundingRect(pts) & image;
    ASSERT_GT(seat.area(), 100);
    // Drawn in the human frame, not in the robot's: there the room shows as in the background (up to the
    // lighting and the sensor noise, as on the ceiling in PeopleAppearAtTheirKeypoints).
    EXPECT_GT(cv::norm(hi(seat), ri(seat), cv::NORM_L1) / seat.area(), 25.0) << "frame " << i;
    cv::Mat diff, gray;
    cv::absdiff(ri, rr.background(), diff);
    cv::cvtColor(diff, gray, cv::COLOR_BGR2GRAY);
    EXPECT_LT(cv::mean(gray(seat))[0], 20.0) << "frame " << i;
    // The participants are drawn as in the human frame, pixel for pixel (same lighting, same noise).
    for (const Person& p : h.truth.people) {
      if (p.role == Role::kFacilitator || !p.keypoints[kNeck].valid()) continue;
      const cv::Rect r5 =
          cv::Rect(static_cast<int>(p.keypoints[kNeck].x) - 2, static_cast<int>(p.keypoints[kNeck].y) - 2, 5, 5) &
          image;
      EXPECT_EQ(cv::norm(hi(r5), ri(r5), cv::NORM_L1), 0.0) << "frame " << i << " person " << p.id;
    }
  }
}

}  // namespace
}  // namespace diffusion_facilitator
