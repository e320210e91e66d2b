// build_dataset: a session folder -> an (o, a) dataset file (HDF5).
//   build_dataset --session DIR --output FILE.h5 [--config config/learning.yaml] [--set dataset.key=value]...
#include <chrono>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "diffusion_facilitator/core/config/config_node.h"
#include "diffusion_facilitator/core/dataset/dataset_builder.h"
#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/session/session.h"

using namespace diffusion_facilitator;

namespace {
void usage() {
  std::cerr << "usage: build_dataset --session DIR --output FILE.h5 [--config FILE] [--set dataset.key=value]...\n"
               "  Streams the session's frames into 128x128 observations (raw or plotted) and the facilitator's\n"
               "  next-frame joint deltas, split 80/20 by time blocks, with normalisation statistics.\n";
}
}  // namespace

int main(int argc, char** argv) {
  std::string session_dir, output, config_path;
  std::vector<std::string> overrides;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::cerr << "build_dataset: " << a << " needs a value\n";
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--session") session_dir = next();
    else if (a == "--output") output = next();
    else if (a == "--config") config_path = next();
    else if (a == "--set") overrides.push_back(next());
    else if (a == "--help" || a == "-h") { usage(); return 0; }
    else { std::cerr << "build_dataset: unknown argument '" << a << "'\n"; usage(); return 2; }
  }
  if (session_dir.empty() || output.empty()) { usage(); return 2; }
  try {
    ConfigNode config = config_path.empty() ? ConfigNode() : ConfigNode::loadFile(config_path);
    config.applyOverrides(overrides);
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
  } catch (const Error& e) {
    std::cerr << "build_dataset: " << e.what() << "\n";
    return 1;
  }
}
