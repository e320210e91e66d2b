// One 1920x960 equirectangular frame through the pose pipeline of config/pose.yaml (the default: MoveNet on
// the whole frame's horizon band, wrap-padded at the seam; or PoseNet on six perspective sub-views), with
// decoding, mapping back, merging and tracking, on 2 threads. The frame is the accuracy test's panorama of
// opencv-doc photos when that package is installed, else a noise frame.
//   build/devel/lib/diffusion_facilitator/pose_benchmark --benchmark_repetitions=5
#include <benchmark/benchmark.h>

#include <ctime>
#include <fstream>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "diffusion_facilitator/core/config/config_node.h"
#include "diffusion_facilitator/core/estimation/pose_estimator_factory.h"
#include "diffusion_facilitator/core/pose/movenet_detector.h"
#include "diffusion_facilitator/core/pose/perspective_view.h"
#include "diffusion_facilitator/core/pose/posenet_detector.h"

namespace diffusion_facilitator {
namespace {

constexpr int kThreads = 2;

// CPU time of the whole process (all threads), so a run on a busy machine still says what a frame costs.
double processCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

cv::Mat benchmarkFrame() {
  cv::Mat frame(960, 1920, CV_8UC3, cv::Scalar(96, 96, 96));
  const std::string docs = "/usr/share/doc/opencv-doc/examples/data/";
  const cv::Mat a = cv::imread(docs + "messi5.jpg", cv::IMREAD_COLOR);
  const cv::Mat b = cv::imread(docs + "basketball1.png", cv::IMREAD_COLOR);
  if (a.empty() || b.empty()) {
    cv::randu(frame, cv::Scalar::all(0), cv::Scalar::all(255));
    return frame;
  }
  a.copyTo(frame(cv::Rect(760, 309, a.cols, a.rows)));
  for (int c = 0; c < b.cols; ++c) b.col(c).copyTo(frame(cv::Rect((1825 + c) % 1920, 240, 1, b.rows)));
  return frame;
}

ConfigNode defaultConfig() { return ConfigNode::loadFile(std::string(DF_SOURCE_DIR) + "/config/pose.yaml"); }

bool modelMissing(benchmark::State& state, const ModelFiles& files) {
  if (std::ifstream(files.weights_path).good()) return false;
  state.SkipWithError("pose model not installed: run scripts/install-models.sh");
  return true;
}

// The whole frame. Args: backend (0: movenet, 1: posenet), the network input (0: the configured one; for
// MoveNet the equirect input width and band height, for PoseNet the view side), threads (0: 2), detection on
// every n-th frame (0: the configured one, 2, whose frames between run the optical flow: the time is then the
// mean over detected and flow frames).
void BM_PoseFrame(benchmark::State& state) {
  const bool posenet = state.range(0) == 1;
  if (modelMissing(state, posenet ? defaultPoseNetFiles() : defaultMoveNetFiles())) return;
  cv::setNumThreads(state.range(3) > 0 ? static_cast<int>(state.range(3)) : kThreads);
  ConfigNode config = defaultConfig();
  const std::string backend = posenet ? "posenet" : "movenet";
  config.set("backend", backend);
  if (state.range(1) > 0) {
    config.set(backend + ".input_width", std::to_string(state.range(1)));
    config.set(backend + ".input_height", std::to_string(state.range(2)));
  }
  if (state.range(4) > 0) config.set("detection.every_n_frames", std::to_string(state.range(4)));
  auto estimator = makePoseEstimator(config);
  const cv::Mat frame = benchmarkFrame();
  double stamp = 0.0;
  std::size_t people = 0;
  estimator->estimate(frame, stamp);  // warm-up: view maps, dnn allocation
  const double cpu0 = processCpuSeconds();
  for (auto _ : state) {
    stamp += 1.0 / 30.0;
    const PeopleFrame out = estimator->estimate(frame, stamp);
    people = out.people.size();
    benchmark::DoNotOptimize(people);
  }
  state.counters["people"] = static_cast<double>(people);
  state.counters["process_cpu_ms"] = 1e3 * (processCpuSeconds() - cpu0) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_PoseFrame)
    ->ArgNames({"posenet", "width", "height", "threads", "every"})
    ->Args({0, 0, 0, 0, 1})      // MoveNet, 480x128 (416 frame columns + 2 x 32 wrap), every frame, 2 threads
    ->Args({0, 0, 0, 1, 1})      // the same on one thread (its time is the frame's whole CPU cost)
    ->Args({0, 0, 0, 0, 0})      // config/pose.yaml: MoveNet on every second frame, flow between
    ->Args({0, 512, 128, 0, 1})  // 448 frame columns
    ->Args({0, 640, 160, 0, 1})  // finer: 576 frame columns
    ->Args({0, 384, 96, 0, 1})   // coarser: 320 frame columns
    ->Args({1, 0, 0, 0, 1})      // PoseNet: 6 views of 90 degrees at 289x289 (the default before MoveNet)
    ->Args({1, 0, 0, 1, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MinTime(2.0);

// Only the sub-view rendering (cv::remap with precomputed maps) of the default layout.
void BM_RenderViews(benchmark::State& state) {
  cv::setNumThreads(kThreads);
  const cv::Mat frame = benchmarkFrame();
  const EquirectGeometry g(frame.cols, frame.rows);
  std::vector<cv::Mat> xy(6), frac(6), views(6);
  for (int i = 0; i < 6; ++i) {
    PerspectiveViewSpec s;
    s.yaw = 2 * M_PI * i / 6;
    s.pitch = -10 * M_PI / 180;
    s.horizontal_fov = 90 * M_PI / 180;
    s.width = s.height = 289;
    cv::Mat mx, my;
    PerspectiveView(g, s).buildRemapMaps(mx, my);
    cv::convertMaps(mx, my, xy[i], frac[i], CV_16SC2);
  }
  for (auto _ : state)
    for (int i = 0; i < 6; ++i) cv::remap(frame, views[i], xy[i], frac[i], cv::INTER_LINEAR, cv::BORDER_WRAP);
}
BENCHMARK(BM_RenderViews)->Unit(benchmark::kMillisecond)->UseRealTime();

// One 1920x960 JPEG (quality 90) decoded whole (pose_node) and at 1/4 by libjpeg's DCT scaling (what a
// raw-conditioned policy_node now decodes for its 128x128 observation). Arg: the reduction.
void BM_DecodeJpeg(benchmark::State& state) {
  cv::setNumThreads(kThreads);
  std::vector<unsigned char> jpeg;
  cv::imencode(".jpg", benchmarkFrame(), jpeg, {cv::IMWRITE_JPEG_QUALITY, 90});
  const int flags = state.range(0) == 4 ? cv::IMREAD_REDUCED_COLOR_4 : cv::IMREAD_COLOR;
  for (auto _ : state) benchmark::DoNotOptimize(cv::imdecode(jpeg, flags));
}
BENCHMARK(BM_DecodeJpeg)->ArgName("reduce")->Arg(1)->Arg(4)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
}  // namespace diffusion_facilitator
