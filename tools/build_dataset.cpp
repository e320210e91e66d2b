// build_dataset: a session folder -> an (o, a) dataset file (HDF5).
//   build_dataset --session DIR --output FILE.h5 [--config config/learning.yaml] [--set dataset.key=value]...
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <string>

#include "diffusion_facilitator/core/config/command_line.h"
#include "diffusion_facilitator/core/config/config_node.h"
#include "diffusion_facilitator/core/dataset/dataset_builder.h"
#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/session/session.h"

using namespace diffusion_facilitator;

namespace {

int buildDatasetTool(int argc, char** argv) {
  CommandLine cli("build_dataset",
                  "Streams the session's frames into 128x128 observations (raw or plotted) and the facilitator's\n"
                  "next-frame joint deltas, split 80/20 by time blocks, with normalisation statistics (HDF5).",
                  {{"session", "session folder to read", ""},
                   {"output", "dataset file to write (.h5)", ""},
                   {"config", "learning configuration, e.g. config/learning.yaml (its dataset section is used; "
                              "default: the built-in settings)", ""},
                   {"set", "override a setting, e.g. --set dataset.conditioning=raw (repeatable)", ""}});
  if (!cli.parse(argc, argv)) return 0;
  const std::string session_dir = cli.require("session");
  const std::string output = cli.require("output");
  const ConfigNode config = cli.config();
  const DatasetBuildOptions options = DatasetBuildOptions::fromConfig(config.child("dataset"));
  const Session session = Session::open(session_dir);
  std::cerr << "session " << session.info().name << ": " << session.frameCount() << " frames, "
            << session.info().image_width << "x" << session.info().image_height << ", conditioning "
            << conditioningName(options.conditioning) << "\n";
  const auto start = std::chrono::steady_clock::now();
  auto last = start;
  const DatasetBuildSummary s = buildDataset(session, output, options, [&](std::int64_t done, std::int64_t total) {
    const auto now = std::chrono::steady_clock::now();
    if (std::chrono::duration<double>(now - last).count() < 0.5 && done != total) return;
    last = now;
    const double elapsed = std::chrono::duration<double>(now - start).count();
    const double rate = done / std::max(elapsed, 1e-9);
    std::fprintf(stderr, "\r%lld/%lld pairs  %.0f frames/s  ETA %.0f s   ", static_cast<long long>(done),
                 static_cast<long long>(total), rate, (total - done) / std::max(rate, 1e-9));
  });
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::fprintf(stderr, "\n");
  std::printf("wrote %s: %lld rows (%lld train, %lld eval), %lld pairs skipped (no facilitator), "
              "%.1f%% of joints valid, %.1f s\n",
              output.c_str(), static_cast<long long>(s.rows), static_cast<long long>(s.train_rows),
              static_cast<long long>(s.eval_rows), static_cast<long long>(s.skipped_pairs),
              100.0 * s.valid_joint_fraction, seconds);
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return runTool("build_dataset", buildDatasetTool, argc, argv); }
