// Prints the paper's Table II statistics (the facilitator's per-frame displacement of a joint, pixels) for
// any session folder, simulated or imported.
//   session_stats SESSION [SESSION...] [--joint RWrist] [--ground-truth]
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/pose/keypoint_formats.h"
#include "diffusion_facilitator/core/session/displacement_stats.h"
#include "diffusion_facilitator/core/session/session.h"

using namespace diffusion_facilitator;

int main(int argc, char** argv) {
  std::vector<std::string> folders;
  std::string joint_name = "RWrist";
  bool ground_truth = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--joint" && i + 1 < argc) {
      joint_name = argv[++i];
    } else if (a == "--ground-truth") {
      ground_truth = true;
    } else if (a == "-h" || a == "--help") {
      std::cout << "usage: session_stats SESSION [SESSION...] [--joint RWrist] [--ground-truth]\n"
                   "Prints mean, std and range of the facilitator's per-frame displacement (pixels) of a BODY_25\n"
                   "joint, seam-aware, over frames where the joint is seen in both (Table II of the paper).\n";
      return 0;
    } else if (!a.empty() && a[0] == '-') {
      std::cerr << "session_stats: unknown option " << a << " (see --help)\n";
      return 2;
    } else {
      folders.push_back(a);
    }
  }
  if (folders.empty()) {
    std::cerr << "usage: session_stats SESSION [SESSION...] [--joint RWrist] [--ground-truth]\n";
    return 2;
  }
  const int joint = jointIndex(KeypointFormat::kBody25, joint_name);
  if (joint < 0) {
    std::cerr << "session_stats: '" << joint_name << "' is not a BODY_25 joint name (e.g. RWrist, LWrist, Nose)\n";
    return 2;
  }
  std::printf("%-40s %-14s %8s %8s %8s %8s %9s\n", "session", "style", "frames", "mean", "std", "range", "pairs");
  int rc = 0;
  for (const std::string& folder : folders) {
    try {
      const Session s = Session::open(folder);
      const DisplacementStats st = facilitatorDisplacementStats(s, joint, ground_truth);
      std::printf("%-40s %-14s %8lld %8.2f %8.2f %8.2f %9lld\n", folder.c_str(),
                  s.info().style.empty() ? "-" : s.info().style.c_str(), static_cast<long long>(s.frameCount()),
                  st.mean, st.stddev, st.range(), static_cast<long long>(st.pairs));
    } catch (const Error& e) {
      std::cerr << "session_stats: " << e.what() << "\n";
      rc = 1;
    }
  }
  std::printf("(facilitator %s displacement per frame, pixels, %s keypoints; paper Table II: teacher 1.71/3.24/176.67, "
              "musician 2.11/3.45/91.24, music teacher 3.18/5.52/114.21)\n",
              joint_name.c_str(), ground_truth ? "ground-truth" : "estimator");
  return rc;
}
