// Render speed of simulated raw frames at 1920x960 (the issue asks for >= 10 frames/s on 2 cores).
//   render_benchmark --benchmark_counters_tabular=true
// Threads: OpenCV's (cv::setNumThreads), 2 here unless DF_RENDER_THREADS says otherwise.
#include <benchmark/benchmark.h>

#include <cstdlib>

#include <opencv2/core/utility.hpp>

#include "diffusion_facilitator/core/config/config_node.h"
#include "diffusion_facilitator/core/session/session_writer.h"
#include "diffusion_facilitator/core/sim/scene_renderer.h"
#include "diffusion_facilitator/core/sim/simulator.h"

namespace diffusion_facilitator {
namespace {

void setThreads() {
  const char* env = std::getenv("DF_RENDER_THREADS");
  cv::setNumThreads(env ? std::atoi(env) : 2);
}

SimulatorConfig benchConfig() {
  ConfigNode cfg;
  cfg.set("duration_s", "600");
  return loadSimulatorConfig(cfg);
}

// Simulation step + rendering (no compression).
void BM_RenderFrame(benchmark::State& state) {
  setThreads();
  const SimulatorConfig c = benchConfig();
  Simulator sim(c);
  SceneRenderer renderer(c, sim.shapes(), sim.seatFrames(), 3);
  cv::Mat img;
  for (auto _ : state) {
    renderer.render(sim.step(), img);
    benchmark::DoNotOptimize(img.data);
  }
  state.counters["frames_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_RenderFrame)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(3.0);

// Simulation step + rendering + JPEG (quality 90), one after the other on one thread of control: what a
// session with frames costs per frame (simulate_session overlaps the encoding with the next render).
void BM_RenderAndEncodeFrame(benchmark::State& state) {
  setThreads();
  const SimulatorConfig c = benchConfig();
  Simulator sim(c);
  SceneRenderer renderer(c, sim.shapes(), sim.seatFrames(), 3);
  cv::Mat img;
  for (auto _ : state) {
    renderer.render(sim.step(), img);
    auto jpeg = encodeJpeg(img, c.jpeg_quality);
    benchmark::DoNotOptimize(jpeg.data());
  }
  state.counters["frames_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_RenderAndEncodeFrame)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(3.0);

}  // namespace
}  // namespace diffusion_facilitator
