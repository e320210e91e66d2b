// Makes a simulated session folder (session.h form): frames (unless keypoints-only), estimator-like keypoints,
// clean ground truth and session.yaml with the speaking timeline, seats, seed and settings.
//   simulate_session --out DIR [--config FILE] [--set key=value ...] [--keypoints-only] [--overwrite]
//                    [--name NAME] [--sample-png PATH [--sample-index N]]
// With only --out it writes a 60 s teacher session with frames (the built-in defaults of config/simulator.yaml).
// `simulate_session --help` lists every option.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <future>
#include <string>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>

#include "diffusion_facilitator/core/config/command_line.h"
#include "diffusion_facilitator/core/config/config_node.h"
#include "diffusion_facilitator/core/config/output_path.h"
#include "diffusion_facilitator/core/config/shipped_files.h"
#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/session/displacement_stats.h"
#include "diffusion_facilitator/core/session/session_writer.h"
#include "diffusion_facilitator/core/sim/scene_renderer.h"
#include "diffusion_facilitator/core/sim/simulator.h"

using namespace diffusion_facilitator;
namespace fs = std::filesystem;

namespace {

int simulateSession(int argc, char** argv) {
  std::string shipped = shippedFile("config/simulator.yaml");
  if (!fs::exists(shipped)) shipped.clear();
  CommandLine cli(
      "simulate_session",
      "Makes a simulated session folder: frames (unless --keypoints-only), estimator-like keypoints,\n"
      "clean ground truth and session.yaml with the speaking timeline, seats, seed and settings.\n"
      "With only --out it writes a 60 s teacher session with frames (the built-in defaults of\n"
      "config/simulator.yaml).",
      {{"out", "session folder to write", ""},
       {"config", "simulator settings", shipped},
       {"set",
        "override a setting, key=value (repeatable), e.g. --set style=musician --set duration_s=300 "
        "--set seed=4",
        ""},
       {"keypoints-only", "skip rendering (same keypoints, no frames/), i.e. --set render=false", "", true},
       {"overwrite", "replace a session already in the --out folder (and an existing --sample-png)", "", true},
       {"name", "session name (default: the --out folder's name)", ""},
       {"sample-png", "also write frame --sample-index as a lossless PNG to this path", ""},
       {"sample-index", "the frame --sample-png writes", "30"}});
  if (!cli.parse(argc, argv)) return 0;
  const std::string out = cli.require("out");
  const std::string sample_png = cli.get("sample-png");
  const long long sample_index = cli.getInt("sample-index");
  if (sample_index < 0)
    throw UsageError("option --sample-index: a frame number >= 0, got " + std::to_string(sample_index));
  checkOutputFolder(out, {cli.get("config")}, "--out");
  if (!sample_png.empty()) checkOutputPath(sample_png, {cli.get("config")}, cli.flag("overwrite"), "--sample-png");
  std::string name = cli.get("name");
  ConfigNode cfg = cli.config(shipped);
  if (cli.flag("keypoints-only")) cfg.set("render", "false");
  const SimulatorConfig config = loadSimulatorConfig(cfg);
  if (name.empty()) name = fs::path(out).filename().string();
  if (name.empty()) name = "session";

  Simulator sim(config);
  SessionWriterOptions wo;
  wo.images = config.render;
  wo.jpeg_quality = config.jpeg_quality;
  wo.overwrite = cli.flag("overwrite");
  SessionWriter writer(out, wo);
  std::unique_ptr<SceneRenderer> renderer;
  if (config.render)
    renderer = std::make_unique<SceneRenderer>(config, sim.shapes(), sim.seatFrames(), deriveSeed(config.seed, 4));
  std::printf("simulate_session: %s, %.1f s at %.2f fps = %lld frames, seed %llu, %s -> %s\n",
              styleName(config.style).c_str(), config.duration_s, config.fps, static_cast<long long>(sim.frameCount()),
              static_cast<unsigned long long>(config.seed), config.render ? "with frames" : "keypoints only",
              out.c_str());
  std::fflush(stdout);

  const auto t0 = std::chrono::steady_clock::now();
  DisplacementAccumulator stats(config.image_width);
  // Rendering on this thread while the previous frame is JPEG-encoded and written on another.
  cv::Mat images[2];
  std::future<void> pending;
  for (std::int64_t i = 0; !sim.done(); ++i) {
    const SimFrame& f = sim.step();
    stats.add(f.keypoints);
    if (!renderer) {
      writer.writeFrame(f.keypoints, &f.truth);
    } else {
      cv::Mat& img = images[i % 2];
      renderer->render(f, img);
      if (!sample_png.empty() && i == sample_index) {
        std::vector<unsigned char> png;
        if (!cv::imencode(".png", img, png))
          throw FormatError(sample_png + ": OpenCV could not encode the sample frame");
        writeFileAtomically(sample_png, std::string(png.begin(), png.end()));
      }
      if (pending.valid()) pending.get();
      pending =
          std::async(std::launch::async, [&writer, &img, kp = f.keypoints, gt = f.truth, q = config.jpeg_quality] {
            writer.writeFrameEncoded(kp, &gt, encodeJpeg(img, q));
          });
    }
    if ((i + 1) % 900 == 0) {
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      std::printf("  %lld / %lld frames (%.1f frames/s)\n", static_cast<long long>(i + 1),
                  static_cast<long long>(sim.frameCount()), (i + 1) / s);
      std::fflush(stdout);
    }
  }
  if (pending.valid()) pending.get();
  writer.finish(sim.sessionInfo(name));
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const DisplacementStats st = stats.stats();
  std::printf("wrote %s: session.yaml, keypoints/ and ground_truth/ (%lld OpenPose JSON each)%s\n", out.c_str(),
              static_cast<long long>(writer.framesWritten()), config.render ? ", frames/ (JPEG)" : "");
  std::printf("  %zu turns, %zu invitations; %.1f s (%.1f frames/s)\n", sim.timeline().size(), sim.invites().size(),
              secs, writer.framesWritten() / secs);
  if (config.facilitator == FacilitatorSeat::kRobot)
    std::printf("  facilitator: robot (the seat is empty; keypoints of the participants only)\n");
  else
    std::printf("  facilitator right wrist displacement (px/frame): mean %.2f std %.2f range %.2f\n", st.mean,
                st.stddev, st.range());
  if (!sample_png.empty()) {
    if (!renderer)
      std::printf("  (no sample PNG: keypoints-only)\n");
    else if (sample_index >= writer.framesWritten())
      std::printf("  (no sample PNG: session has fewer frames)\n");
    else
      std::printf("  sample frame %lld -> %s\n", sample_index, sample_png.c_str());
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return runTool("simulate_session", simulateSession, argc, argv); }
