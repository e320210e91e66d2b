// Prints the paper's Table II statistics (the facilitator's per-frame displacement of a joint, pixels) for
// any session folder, simulated or imported.
//   session_stats SESSION [SESSION...] [--joint RWrist] [--ground-truth]
// A folder that cannot be read is reported and skipped; the exit status is then 1.
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "diffusion_facilitator/core/config/command_line.h"
#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/pose/keypoint_formats.h"
#include "diffusion_facilitator/core/session/displacement_stats.h"
#include "diffusion_facilitator/core/session/session.h"

using namespace diffusion_facilitator;

namespace {

int sessionStats(int argc, char** argv) {
  CommandLine cli(
      "session_stats",
      "Prints mean, std and range of the facilitator's per-frame displacement (pixels) of a BODY_25\n"
      "joint, seam-aware, over frames where the joint is seen in both (Table II of the paper).",
      {{"joint", "BODY_25 joint name (e.g. RWrist, LWrist, Nose)", "RWrist"},
       {"ground-truth", "use the session's clean ground truth instead of the estimator's keypoints", "", true}});
  cli.withoutConfig();
  cli.acceptPositional("SESSION", "session folders (simulated, imported or bag-derived)", 1);
  if (!cli.parse(argc, argv)) return 0;
  const std::vector<std::string>& folders = cli.positional();
  const std::string joint_name = cli.get("joint");
  const bool ground_truth = cli.flag("ground-truth");
  const int joint = jointIndex(KeypointFormat::kBody25, joint_name);
  if (joint < 0)
    throw UsageError("option --joint: '" + joint_name + "' is not a BODY_25 joint name, e.g. RWrist, LWrist, Nose");
  std::printf("%-40s %-14s %8s %8s %8s %8s %9s\n", "session", "style", "frames", "mean", "std", "range", "pairs");
  int rc = 0;
  for (const std::string& folder : folders) {
    try {
      const Session s = Session::open(folder);
      // Not an error: the statistics hold without those keypoints, but the recording deserves a look.
      if (!s.keypointWarning().empty()) {
        std::fflush(stdout);  // after the table's header, before its row
        std::cerr << "session_stats: warning: " << s.keypointWarning() << "\n";
      }
      const DisplacementStats st = facilitatorDisplacementStats(s, joint, ground_truth);
      std::printf("%-40s %-14s %8lld %8.2f %8.2f %8.2f %9lld\n", folder.c_str(),
                  s.info().style.empty() ? "-" : s.info().style.c_str(), static_cast<long long>(s.frameCount()),
                  st.mean, st.stddev, st.range(), static_cast<long long>(st.pairs));
    } catch (const Error& e) {
      std::cerr << "session_stats: " << e.what() << "\n";
      rc = 1;
    }
  }
  std::printf(
      "(facilitator %s displacement per frame, pixels, %s keypoints; paper Table II: teacher 1.71/3.24/176.67, "
      "musician 2.11/3.45/91.24, music teacher 3.18/5.52/114.21)\n",
      joint_name.c_str(), ground_truth ? "ground-truth" : "estimator");
  return rc;
}

}  // namespace

int main(int argc, char** argv) { return runTool("session_stats", sessionStats, argc, argv); }
