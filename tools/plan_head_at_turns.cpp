// The head's open-loop plan at turn onsets (head_plan.h): at every counted turn of sessions with their human
// facilitator, the policy and a control (a --baseline on the checkpoint's training chunks) plan from what the
// human's seat saw, and the planned head's approach to the new speaker is printed beside the human's own, with
// the paired differences.
//   plan_head_at_turns --checkpoint DIR --dataset TRAIN.h5 SESSION... [--control random_chunk] [--samples 8]
//                      [--own-history live|held_at_onset] [--seed 0] [--metrics FILE.csv]
// SESSION: session folders with a human facilitator and a speaking timeline (simulated, human seat).
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "diffusion_facilitator/core/config/command_line.h"
#include "diffusion_facilitator/core/config/output_path.h"
#include "diffusion_facilitator/core/config/shipped_files.h"
#include "diffusion_facilitator/core/dataset/hdf5_dataset.h"
#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/evaluation/baseline_policies.h"
#include "diffusion_facilitator/core/evaluation/head_plan.h"
#include "diffusion_facilitator/core/evaluation/interval_csv.h"
#include "diffusion_facilitator/core/retarget/retarget_config.h"
#include "diffusion_facilitator/core/session/session.h"
#include "diffusion_facilitator/learning/policy/policy_factory.h"

using namespace diffusion_facilitator;

namespace {

int planHeadAtTurns(int argc, char** argv) {
  CommandLine cli(
      "plan_head_at_turns",
      "At every participant's turn onset of sessions with their human facilitator, the policy plans\n"
      "from what the human's seat saw (open loop); prints how far toward the new speaker the planned\n"
      "head ends than it started (degrees), beside a control's plans and the human's own motion.",
      {{"checkpoint", "trained checkpoint folder", ""},
       {"dataset", "training dataset whose chunks the control plays (the checkpoint's observation spec)", ""},
       {"control", "the control: random_chunk, constant_velocity or nearest_chunk", "random_chunk"},
       {"samples", "plans per turn", "8"},
       {"delay-s",
        "plan this long after each onset (the listeners turn toward the new speaker from the onset on, so the cue "
        "grows; the simulated human looks within 0.3 s)",
        "0.15"},
       {"own-history",
        "what the facilitator's slot of the history shows: live (the human's own motion, as in training; by the "
        "delay the human's head has begun to turn) or held_at_onset (the human's pose at the onset throughout, "
        "and the plan starts from it: only the participants show who speaks)",
        "live"},
       {"seed", "seed of the sampling noise and of the control", "0"},
       {"threads", "libtorch threads (1 is fastest at batch 1)", "1"},
       {"metrics", "also write the figures to this CSV file (measure,who,mean,low,high,count)", ""},
       {"retarget-config", "retargeting settings (the head's geometry)", shippedFile("config/retarget.yaml")}});
  cli.withoutConfig();
  cli.acceptPositional("SESSION", "session folders with a human facilitator and a speaking timeline", 1);
  if (!cli.parse(argc, argv)) return 0;
  const std::string checkpoint = cli.require("checkpoint");
  const std::string metrics_path = cli.get("metrics");
  const int samples = static_cast<int>(cli.getInt("samples"));
  if (samples < 1) throw UsageError("option --samples: needs at least 1");
  const double delay_s = cli.getDouble("delay-s");
  if (!(delay_s >= 0.0 && delay_s <= 1.0)) throw UsageError("option --delay-s: needs 0 to 1 seconds");
  const PlanHistory own_history = parsePlanHistory(cli.get("own-history"), "option --own-history");
  std::vector<std::string> inputs = cli.positional();
  inputs.push_back(checkpoint);
  inputs.push_back(cli.require("dataset"));
  if (!metrics_path.empty()) checkOutputPath(metrics_path, inputs, true, "--metrics");

  PolicyLoadOptions load;
  load.seed = static_cast<std::uint64_t>(cli.getInt("seed"));
  load.threads = static_cast<int>(cli.getInt("threads"));
  std::unique_ptr<FacilitatorPolicy> policy = makeFacilitatorPolicy(checkpoint, load);
  const DatasetReader dataset(cli.get("dataset"));
  std::unique_ptr<FacilitatorPolicy> control =
      std::move(makeBaselinePolicies({cli.get("control")}, dataset, load.seed).front());
  const SkeletonGeometry geometry =
      RetargetConfig::fromConfig(ConfigNode::loadFile(cli.get("retarget-config"))).geometry;

  std::vector<TurnHeadPlan> planned, controlled;
  for (const std::string& folder : cli.positional()) {
    const Session session = Session::open(folder);
    const std::vector<TurnHeadPlan> p = planHeadAtTurnOnsets(session, *policy, geometry, samples, delay_s, own_history);
    const std::vector<TurnHeadPlan> c =
        planHeadAtTurnOnsets(session, *control, geometry, samples, delay_s, own_history);
    std::printf("%-60s %zu turns\n", folder.c_str(), p.size());
    planned.insert(planned.end(), p.begin(), p.end());
    controlled.insert(controlled.end(), c.begin(), c.end());
  }
  const HeadPlanSummary mine = summarizeHeadPlans(planned), theirs = summarizeHeadPlans(controlled);
  const PairedPlanDifference difference = pairedPlanDifference(planned, controlled);
  const std::string control_name = cli.get("control");
  std::printf(
      "head's approach to the new speaker over one chunk planned %.2f s after the turn's onset, degrees (95%% "
      "intervals, turns resampled one by one; %d plans a turn; the facilitator's history %s):\n",
      delay_s, samples, planHistoryName(own_history).c_str());
  std::printf("  policy plans        %s\n", formatInterval(mine.planned_approach_deg, 1).c_str());
  std::printf("  %-19s %s\n", (control_name + " plans").c_str(),
              formatInterval(theirs.planned_approach_deg, 1).c_str());
  std::printf("  the human           %s\n", formatInterval(mine.truth_approach_deg, 1).c_str());
  std::printf("  policy - %-10s %s\n", control_name.c_str(), formatInterval(difference.approach_deg, 1).c_str());
  std::printf("  policy - human      %s\n", formatInterval(mine.planned_minus_truth, 1).c_str());
  std::printf(
      "toward the new speaker minus toward the other participants (a head that only swings back to the middle "
      "scores 0):\n");
  std::printf("  policy              %s\n", formatInterval(mine.planned_speaker_minus_decoy, 1).c_str());
  std::printf("  %-19s %s\n", control_name.c_str(), formatInterval(theirs.planned_speaker_minus_decoy, 1).c_str());
  std::printf("  the human           %s\n", formatInterval(mine.truth_speaker_minus_decoy, 1).c_str());
  std::printf("  policy - %-10s %s\n", control_name.c_str(), formatInterval(difference.speaker_minus_decoy, 1).c_str());

  if (!metrics_path.empty()) {
    IntervalCsv csv;
    csv.add("planned_head_approach_deg", "policy", mine.planned_approach_deg);
    csv.add("planned_head_approach_deg", control_name, theirs.planned_approach_deg);
    csv.add("planned_head_approach_deg", "human", mine.truth_approach_deg);
    csv.add("planned_head_approach_deg", "policy - " + control_name, difference.approach_deg);
    csv.add("planned_head_approach_deg", "policy - human", mine.planned_minus_truth);
    csv.add("speaker_minus_decoy_deg", "policy", mine.planned_speaker_minus_decoy);
    csv.add("speaker_minus_decoy_deg", control_name, theirs.planned_speaker_minus_decoy);
    csv.add("speaker_minus_decoy_deg", "human", mine.truth_speaker_minus_decoy);
    csv.add("speaker_minus_decoy_deg", "policy - " + control_name, difference.speaker_minus_decoy);
    writeFileAtomically(metrics_path, csv.text());
    std::printf("metrics: %s\n", metrics_path.c_str());
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return runTool("plan_head_at_turns", planHeadAtTurns, argc, argv); }
