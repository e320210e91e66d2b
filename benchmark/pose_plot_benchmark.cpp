// Per-frame costs of the foundation that sit on the live path: drawing the plotted observation (pose_node,
// every frame), making the policy's 64x64 image observation, and sampling a perspective sub-view out of a
// 1920x960 frame (pose extraction, per view).
#include <benchmark/benchmark.h>

#include <cmath>

#include <opencv2/imgproc.hpp>

#include "diffusion_facilitator/core/observation/image_observation.h"
#include "diffusion_facilitator/core/pose/keypoint_formats.h"
#include "diffusion_facilitator/core/pose/perspective_view.h"
#include "diffusion_facilitator/core/pose/pose_plot.h"

namespace df = diffusion_facilitator;

namespace {

df::PeopleFrame sixPeople() {
  df::PeopleFrame frame;
  frame.image_width = 1920;
  frame.image_height = 960;
  for (int i = 0; i < 6; ++i) {
    df::Person p;
    p.id = i;
    const double cx = 160.0 + 320.0 * i;
    for (int j = 0; j < 19; ++j)
      p.keypoints[static_cast<std::size_t>(j)] = {cx + 30.0 * std::sin(j), 380.0 + 12.0 * j, 0.9};
    frame.people.push_back(p);
  }
  return frame;
}

void BM_PlotPeople128(benchmark::State& state) {
  const df::PeopleFrame frame = sixPeople();
  for (auto _ : state) benchmark::DoNotOptimize(df::plotPeople(frame));
}
BENCHMARK(BM_PlotPeople128)->Unit(benchmark::kMicrosecond);

// The policy's image observation at the experiment's 64x64 (config/learning.yaml image_size), from a
// 1920x960 frame: the raw frame resized with area averaging (plotted:0) or everyone's keypoints drawn
// (plotted:1), what build_dataset and policy_node make per frame.
void BM_MakeObservation64(benchmark::State& state) {
  df::ObservationOptions options;
  options.conditioning = state.range(0) == 1 ? df::Conditioning::kPlotted : df::Conditioning::kRaw;
  options.size = 64;
  cv::Mat frame(960, 1920, CV_8UC3);
  cv::randu(frame, cv::Scalar::all(0), cv::Scalar::all(255));
  const df::PeopleFrame people = sixPeople();
  for (auto _ : state) benchmark::DoNotOptimize(df::makeObservation(options, frame, people));
}
BENCHMARK(BM_MakeObservation64)->ArgName("plotted")->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

void BM_PerspectiveViewRemap(benchmark::State& state) {
  const df::EquirectGeometry geometry(1920, 960);
  const df::PerspectiveView view(
      geometry, {0.5, -0.2, 1.75, static_cast<int>(state.range(0)), static_cast<int>(state.range(0) * 3 / 4)});
  const cv::Mat frame(960, 1920, CV_8UC3, cv::Scalar(90, 120, 150));
  cv::Mat map_x, map_y, out;
  view.buildRemapMaps(map_x, map_y);  // built once per view in a real pipeline
  for (auto _ : state) {
    cv::remap(frame, out, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_WRAP);
    benchmark::DoNotOptimize(out.data);
  }
}
BENCHMARK(BM_PerspectiveViewRemap)->Arg(320)->Arg(640)->Unit(benchmark::kMicrosecond);

}  // namespace
