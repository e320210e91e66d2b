// build_dataset: one session folder, or several, -> an (o, a) dataset file (HDF5).
//   build_dataset --session DIR --output FILE.h5 [--config config/learning.yaml] [--set dataset.key=value]...
//                 [--overwrite] [MORE_SESSION_DIR...]
// The dataset is written to FILE.h5.tmp and renamed to FILE.h5 once complete; an existing FILE.h5 is kept
// unless --overwrite is given (and then until the rename), and an output inside the session folder, equal to
// the configuration, a folder or a device is refused before any work.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include "diffusion_facilitator/core/config/command_line.h"
#include "diffusion_facilitator/core/config/config_node.h"
#include "diffusion_facilitator/core/config/output_path.h"
#include "diffusion_facilitator/core/dataset/dataset_builder.h"
#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/session/session.h"

using namespace diffusion_facilitator;

namespace {

int buildDatasetTool(int argc, char** argv) {
  CommandLine cli("build_dataset",
                  "A session's frames as a dataset (HDF5): everyone's keypoints, the facilitator's target joints\n"
                  "(estimator keypoints, ground truth or smoothed; failures masked), a time-block split, the\n"
                  "observation images for raw and plotted conditioning, and the statistics of the action chunks.\n"
                  "Several sessions (--session and the folders after the options) make one dataset, each with its\n"
                  "own split; no sample's history or chunk crosses from one session into another.",
                  {{"session", "session folder to read (more may follow as arguments)", ""},
                   {"output", "dataset file to write (.h5)", ""},
                   {"config",
                    "learning configuration, e.g. config/learning.yaml (its dataset section is used; "
                    "default: the built-in settings)",
                    ""},
                   {"set", "override a setting, e.g. --set dataset.conditioning=raw (repeatable)", ""},
                   {"overwrite", "replace an existing --output file (kept until the new one is complete)", "", true}});
  cli.acceptPositional("SESSION_DIR", "further session folders for the same dataset");
  if (!cli.parse(argc, argv)) return 0;
  std::vector<std::string> session_dirs = {cli.require("session")};
  session_dirs.insert(session_dirs.end(), cli.positional().begin(), cli.positional().end());
  const std::string output = cli.require("output");
  std::vector<std::string> inputs = session_dirs;
  inputs.push_back(cli.get("config"));
  checkOutputPath(output, inputs, cli.flag("overwrite"), "--output");
  const ConfigNode config = cli.config();
  // The learning configuration's sections; anything else (e.g. `--set conditioning=raw` without the
  // `dataset.` prefix) is a mistake, not a setting to ignore.
  config.rejectUnknownKeys({"dataset", "model", "training", "evaluation"});
  const DatasetBuildOptions options = DatasetBuildOptions::fromConfig(config.child("dataset"));
  std::vector<Session> sessions;
  sessions.reserve(session_dirs.size());
  std::vector<const Session*> session_list;
  for (const std::string& dir : session_dirs) sessions.push_back(Session::open(dir));
  for (const Session& session : sessions) {
    if (!session.keypointWarning().empty())
      std::cerr << "build_dataset: warning: " << session.keypointWarning() << "\n";
    std::cerr << "session " << session.info().name << ": " << session.frameCount() << " frames, "
              << session.info().image_width << "x" << session.info().image_height << "\n";
    session_list.push_back(&session);
  }
  std::cerr << "conditioning " << conditioningName(options.spec.conditioning) << ", horizon " << options.spec.horizon
            << ", history " << options.spec.history << " x " << options.spec.history_stride << "\n";
  const auto start = std::chrono::steady_clock::now();
  auto last = start;
  const DatasetBuildSummary s = buildDataset(session_list, output, options, [&](std::int64_t done, std::int64_t total) {
    const auto now = std::chrono::steady_clock::now();
    if (std::chrono::duration<double>(now - last).count() < 0.5 && done != total) return;
    last = now;
    const double elapsed = std::chrono::duration<double>(now - start).count();
    const double rate = done / std::max(elapsed, 1e-9);
    std::fprintf(stderr, "\r%lld/%lld frames  %.0f frames/s  ETA %.0f s   ", static_cast<long long>(done),
                 static_cast<long long>(total), rate, (total - done) / std::max(rate, 1e-9));
  });
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::fprintf(stderr, "\n");
  std::printf(
      "wrote %s: %lld frames, %lld training and %lld held-out samples, %.1f%% of facilitator joint-frames "
      "valid, %lld masked as estimator failures, %.1f s\n",
      output.c_str(), static_cast<long long>(s.frames), static_cast<long long>(s.train_samples),
      static_cast<long long>(s.eval_samples), 100.0 * s.valid_target_fraction, static_cast<long long>(s.failures),
      seconds);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const int status = runTool("build_dataset", buildDatasetTool, argc, argv);
  if (status != 0) {
    // After a failed write (a full disk), HDF5's exit handler closes the half-closed file once more and
    // crashes (exit 139 after the message). The writer has already removed its temporary; skip the handlers.
    std::fflush(stdout);
    std::fflush(stderr);
    std::_Exit(status);
  }
  return status;
}
