// Prints the paper's Table II statistics (the facilitator's per-frame displacement of a joint, pixels) for
// any session folder, simulated or imported; with --reach also the reach toward the invited candidates
// (invitation_reach.h) of a session that records invitations, e.g. a rollout_policy output folder scored
// again without rerunning the policy.
//   session_stats SESSION [SESSION...] [--joint RWrist] [--ground-truth] [--reach]
// A folder that cannot be read is reported and skipped; the exit status is then 1.
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "diffusion_facilitator/core/config/command_line.h"
#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/evaluation/block_bootstrap.h"
#include "diffusion_facilitator/core/evaluation/invitation_reach.h"
#include "diffusion_facilitator/core/pose/keypoint_formats.h"
#include "diffusion_facilitator/core/session/displacement_stats.h"
#include "diffusion_facilitator/core/session/session.h"

using namespace diffusion_facilitator;

namespace {

// The reach measures of one session (estimator keypoints, the only ones a rollout writes), or why none.
void printReach(const Session& session) {
  const std::vector<WindowReach> at = reachAtInvitations(session), control = reachAtControlMoments(session);
  if (at.empty()) {
    std::printf("  reach: no invitations recorded (or no seats)\n");
    return;
  }
  const InvitationReach r = summarizeInvitationReach(at, control);
  std::printf("  reach: toward a candidate at %lld invitations %s; reached at %lld control moments %s; lift %s\n",
              static_cast<long long>(r.toward_share.count), formatInterval(r.toward_share, 2).c_str(),
              static_cast<long long>(r.control_share.count), formatInterval(r.control_share, 2).c_str(),
              formatInterval(r.lift, 2).c_str());
}

int sessionStats(int argc, char** argv) {
  CommandLine cli(
      "session_stats",
      "Prints mean, std and range of the facilitator's per-frame displacement (pixels) of a BODY_25\n"
      "joint, seam-aware, over frames where the joint is seen in both (Table II of the paper).",
      {{"joint", "BODY_25 joint name (e.g. RWrist, LWrist, Nose)", "RWrist"},
       {"ground-truth", "use the session's clean ground truth instead of the estimator's keypoints", "", true},
       {"reach",
        "also print the facilitator's reach at the session's invitations: toward a candidate, reached at all at "
        "control moments, and the lift between them (as rollout_policy does)",
        "", true}});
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
      if (cli.flag("reach")) printReach(s);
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
