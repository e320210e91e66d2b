// Pairs the rollouts of a policy with those of a control (another policy, a baseline, the human) moment by
// moment, over every reference session both have, and prints how much more often the policy's head turns
// toward a new speaker and its wrist reaches toward a candidate at an invitation (paired_contingency.h).
//   compare_contingency POLICY_ROLLOUT... vs CONTROL_ROLLOUT... [--metrics FILE.csv] [--label-policy NAME]
//                       [--label-control NAME] [--retarget-config config/retarget.yaml]
// Each argument is a session folder with a facilitator: a rollout_policy output, or a simulated human session
// (its estimator keypoints). Rollouts of the same robot-seat session (same style, seed and frame count) share
// their moments; several of one side there (training seeds, sampling seeds) are averaged moment by moment.
// A folder that cannot be read stops the tool (a comparison that silently lost one side's session would
// mislead).
#include <cstdio>
#include <string>
#include <vector>

#include "diffusion_facilitator/core/config/command_line.h"
#include "diffusion_facilitator/core/config/output_path.h"
#include "diffusion_facilitator/core/config/shipped_files.h"
#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/evaluation/interval_csv.h"
#include "diffusion_facilitator/core/evaluation/paired_contingency.h"
#include "diffusion_facilitator/core/retarget/retarget_config.h"
#include "diffusion_facilitator/core/session/session.h"

using namespace diffusion_facilitator;

namespace {

void printMeasure(const char* what, const PairedMeasure& m, int decimals) {
  std::printf("%-44s %6lld  policy %s  control %s  difference %s\n", what, static_cast<long long>(m.difference.count),
              formatInterval(m.policy, decimals).c_str(), formatInterval(m.control, decimals).c_str(),
              formatInterval(m.difference, decimals).c_str());
}

void csvMeasure(IntervalCsv& csv, const std::string& measure, const PairedMeasure& m, const std::string& policy,
                const std::string& control) {
  csv.add(measure, policy, m.policy);
  csv.add(measure, control, m.control);
  csv.add(measure, policy + " - " + control, m.difference);
}

std::vector<ContingencyMoments> readSide(const std::vector<std::string>& folders, const SkeletonGeometry& geometry,
                                         const char* side) {
  std::vector<ContingencyMoments> moments;
  for (const std::string& folder : folders) {
    moments.push_back(contingencyMoments(Session::open(folder), geometry));
    std::printf("%-8s %-60s %s: %zu turns, %zu invitations\n", side, folder.c_str(), moments.back().reference.c_str(),
                moments.back().turns.size(), moments.back().invitations.size());
  }
  return moments;
}

int compareContingency(int argc, char** argv) {
  CommandLine cli(
      "compare_contingency",
      "Pairs a policy's rollouts with a control's, moment by moment over the reference sessions both\n"
      "have: the head at participants' turn onsets and the reach at invitations, with the paired\n"
      "difference's 95% interval (moments resampled one by one).",
      {{"metrics", "also write the figures to this CSV file (measure,who,mean,low,high,count)", ""},
       {"label-policy", "the policy's name in --metrics", "policy"},
       {"label-control", "the control's name in --metrics", "control"},
       {"retarget-config", "retargeting settings (the head's geometry)", shippedFile("config/retarget.yaml")}});
  cli.withoutConfig();
  cli.acceptPositional("POLICY_ROLLOUT... vs CONTROL_ROLLOUT...",
                       "session folders of the policy, the word vs, then those of the control", 3);
  if (!cli.parse(argc, argv)) return 0;
  std::vector<std::string> policy_folders, control_folders;
  bool after_vs = false;
  for (const std::string& arg : cli.positional()) {
    if (arg == "vs") {
      if (after_vs) throw UsageError("'vs' given twice (a folder named vs can be given as ./vs)");
      after_vs = true;
    } else {
      (after_vs ? control_folders : policy_folders).push_back(arg);
    }
  }
  if (policy_folders.empty() || control_folders.empty())
    throw UsageError("give the policy's session folders, the word vs, then the control's");
  const std::string metrics_path = cli.get("metrics");
  std::vector<std::string> inputs = policy_folders;
  inputs.insert(inputs.end(), control_folders.begin(), control_folders.end());
  if (!metrics_path.empty()) checkOutputPath(metrics_path, inputs, true, "--metrics");

  const SkeletonGeometry geometry =
      RetargetConfig::fromConfig(ConfigNode::loadFile(cli.get("retarget-config"))).geometry;
  const std::vector<ContingencyMoments> policy = readSide(policy_folders, geometry, "policy");
  const std::vector<ContingencyMoments> control = readSide(control_folders, geometry, "control");
  const PairedContingency c = comparePairedContingency(policy, control);

  std::printf("\n%d reference sessions in both; each moment is the mean over its side's rollouts of that session\n",
              c.references);
  std::printf("%-44s %6s  (95%% intervals, moments resampled one by one)\n", "measure", "pairs");
  printMeasure("head turned toward the new speaker (share)", c.head_toward, 2);
  printMeasure("head angle to the new speaker (deg)", c.head_angle_deg, 1);
  printMeasure("head turned 5 deg or more toward them (share)", c.head_turned, 2);
  printMeasure("head turned toward the new speaker by (deg)", c.head_approach_deg, 1);
  printMeasure("... minus toward the other participants (deg)", c.head_speaker_minus_decoy, 1);
  printMeasure("reach toward a candidate at invitations", c.invitation_toward, 2);
  printMeasure("reach at all at control moments", c.control_reached, 2);
  std::printf("%-44s %6lld  %s\n", "lift, policy's minus control's", static_cast<long long>(c.lift_difference.count),
              formatInterval(c.lift_difference, 2).c_str());

  if (!metrics_path.empty()) {
    const std::string p = cli.get("label-policy"), q = cli.get("label-control");
    IntervalCsv csv;
    csvMeasure(csv, "head_toward_share", c.head_toward, p, q);
    csvMeasure(csv, "head_angle_deg", c.head_angle_deg, p, q);
    csvMeasure(csv, "head_turned_share", c.head_turned, p, q);
    csvMeasure(csv, "head_approach_deg", c.head_approach_deg, p, q);
    csvMeasure(csv, "head_speaker_minus_decoy_deg", c.head_speaker_minus_decoy, p, q);
    csvMeasure(csv, "invitation_toward_share", c.invitation_toward, p, q);
    csvMeasure(csv, "control_reached_share", c.control_reached, p, q);
    csv.add("lift", p + " - " + q, c.lift_difference);
    writeFileAtomically(metrics_path, csv.text());
    std::printf("metrics: %s\n", metrics_path.c_str());
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return runTool("compare_contingency", compareContingency, argc, argv); }
