// evaluate_modes: mode coverage at invitations. Simulates sessions (the simulator's settings, e.g. a raised
// invitation rate), and at every invitation the four counterfactual copies (which candidate, which hand;
// core/sim/invitation_counterfactuals.h); then asks each policy for K samples on the observation before the
// invitation and scores them against the four known futures (core/evaluation/mode_coverage.h): the share of
// the modes reached, the hand balance, and the share of samples between modes. Intervals: 95% bootstrap over
// the invitations.
//   evaluate_modes --checkpoint DIR [--baseline DIR] [--train-dataset FILE.h5] --output PREFIX
//                  [--sessions N] [--samples K] [--config config/simulator.yaml] [--set key=value]...
// Writes PREFIX.csv (policy,metric,mean,low,high,count), PREFIX_invitations.csv and PREFIX.md.
#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "diffusion_facilitator/core/config/command_line.h"
#include "diffusion_facilitator/core/config/config_node.h"
#include "diffusion_facilitator/core/config/output_path.h"
#include "diffusion_facilitator/core/config/shipped_files.h"
#include "diffusion_facilitator/core/dataset/discussion_timeline.h"
#include "diffusion_facilitator/core/dataset/hdf5_dataset.h"
#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/evaluation/baseline_policies.h"
#include "diffusion_facilitator/core/evaluation/block_bootstrap.h"
#include "diffusion_facilitator/core/evaluation/mode_coverage.h"
#include "diffusion_facilitator/core/policy/facilitator_policy.h"
#include "diffusion_facilitator/core/policy/observation_history.h"
#include "diffusion_facilitator/core/sim/invitation_counterfactuals.h"
#include "diffusion_facilitator/core/sim/sim_config.h"
#include "diffusion_facilitator/learning/policy/policy_factory.h"
#include "diffusion_facilitator/learning/tool/libtorch_errors.h"

using namespace diffusion_facilitator;

namespace {

// One policy's scores, one entry per invitation.
struct PolicyModes {
  std::string name;
  std::vector<ModeCoverage> at;
};

PolicyObservation observationBefore(const InvitationCounterfactual& c, const ObservationSpec& spec) {
  ObservationHistory history(spec);
  for (const PeopleFrame& frame : c.observed) history.push(ObservedFrame{cv::Mat(), frame});
  PolicyObservation o = history.observation();
  if (spec.discussion_context == DiscussionContext::kOracle)
    o.discussion = discussionMomentAt(c.turns, c.participants, c.observed.back().stamp);
  return o;
}

std::string number(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.6g", v);
  return buffer;
}

int evaluateModes(int argc, char** argv) {
  const std::string shipped = shippedFile("config/simulator.yaml");
  CommandLine cli(
      "evaluate_modes",
      "Mode coverage at invitations: simulated sessions with every invitation's four counterfactual copies\n"
      "(which candidate, which hand), each policy's K samples on the observation before it, scored against\n"
      "the four known futures: share of modes reached, hand balance, share of samples between modes.",
      {{"checkpoint", "checkpoint folder of the policy to evaluate (keypoints or plotted conditioning)", ""},
       {"baseline", "checkpoint folder of a second policy beside it (e.g. the MSE model)", ""},
       {"train-dataset", "the policies' training dataset: the random_chunk and nearest_chunk controls play its chunks",
        ""},
       {"output", "PREFIX of the result files", ""},
       {"sessions", "simulated sessions (seeds seed, seed + 1, ...)", "3"},
       {"samples", "K, samples per policy and invitation", "20"},
       {"threads", "libtorch threads", "1"},
       {"sampling-seed", "seed of the policies' sampling noise", "0"},
       {"sampler", "diffusion_x, ddpm or ddim instead of the checkpoint's sampler (an ablation)", ""},
       {"extra-steps", "Diffusion-X / DDIM extra steps M instead of the checkpoint's (-1: keep)", "-1"},
       {"guidance-scale",
        "classifier-free guidance w instead of the checkpoint's (needs one trained with model.condition_dropout > 0; "
        "-1: keep)",
        "-1"},
       {"mean-scale",
        "the factor on the regressed mean of a checkpoint trained with model.mean_residual (0..1; -1: keep 1)", "-1"},
       {"config", "simulator settings", shipped},
       {"set",
        "override a simulator setting (repeatable), e.g. --set style=musician --set duration_s=240 "
        "--set discussion.invite_pause_prob=0.8",
        ""},
       {"overwrite", "replace existing result files of this PREFIX", "", true}});
  if (!cli.parse(argc, argv)) return 0;
  const std::string checkpoint = cli.require("checkpoint");
  const std::string baseline = cli.get("baseline");
  const std::string output = cli.require("output");
  const long sessions = cli.getInt("sessions");
  const long samples = cli.getInt("samples");
  if (sessions < 1) throw UsageError("option --sessions: at least 1, got " + std::to_string(sessions));
  if (samples < 2) throw UsageError("option --samples: at least 2, got " + std::to_string(samples));
  const std::vector<std::string> outputs = {output + ".csv", output + "_invitations.csv", output + ".md"};
  for (const std::string& file : outputs)
    checkOutputPath(file,
                    {checkpoint + "/checkpoint.yaml", baseline.empty() ? "" : baseline + "/checkpoint.yaml",
                     cli.get("train-dataset"), cli.get("config")},
                    cli.flag("overwrite"), "--output");
  ConfigNode sim_config = cli.config(shipped);
  sim_config.set("render", "false");
  const SimulatorConfig first = loadSimulatorConfig(sim_config);

  PolicyLoadOptions load;
  load.seed = static_cast<std::uint64_t>(cli.getInt("sampling-seed"));
  load.threads = static_cast<int>(cli.getInt("threads"));
  load.sampler = cli.get("sampler");
  load.extra_steps = static_cast<int>(cli.getInt("extra-steps"));
  load.guidance_scale = cli.getDouble("guidance-scale");
  const double mean_scale = cli.getDouble("mean-scale");  // --checkpoint's only: the baseline may have no mean
  std::vector<std::unique_ptr<FacilitatorPolicy>> owned;
  for (const std::string& folder : {checkpoint, baseline}) {
    if (folder.empty()) continue;
    PolicyLoadOptions options_here = load;
    if (folder == checkpoint) options_here.mean_scale = mean_scale;
    owned.push_back(makeFacilitatorPolicy(folder, options_here));
    std::cerr << "loaded " << describePolicy(*owned.back()) << "\n";
  }
  const ObservationSpec spec = owned.front()->spec();
  if (spec.conditioning == Conditioning::kRaw)
    throw ConfigError(checkpoint + ": raw conditioning needs rendered frames; evaluate_modes simulates keypoints only");
  for (const auto& p : owned) spec.requireSame(p->spec(), checkpoint, p->name());
  owned.push_back(std::make_unique<NoMotionPolicy>(spec));
  if (!cli.get("train-dataset").empty()) {
    const DatasetReader train(cli.get("train-dataset"));
    spec.requireSame(train.spec(), checkpoint, cli.get("train-dataset"));
    for (auto& p : makeBaselinePolicies({"random_chunk", "nearest_chunk"}, train, load.seed))
      owned.push_back(std::move(p));
  }
  std::vector<PolicyModes> scores;
  scores.reserve(owned.size());
  for (const auto& p : owned) scores.push_back({p->name(), {}});

  std::ostringstream rows;
  rows << "seed,invitation,frame,drawn_target,drawn_hand,separation,policy,coverage,right_hand_share,between_share,"
          "reached_0,reached_1,reached_2,reached_3\n";
  int invitations = 0;
  for (long n = 0; n < sessions; ++n) {
    SimulatorConfig config = first;
    config.seed = first.seed + static_cast<std::uint64_t>(n);
    const std::vector<InvitationCounterfactual> found =
        simulateInvitationCounterfactuals(config, spec.lookbackFrames(), spec.horizon);
    std::fprintf(stderr, "session seed %llu: %zu invitations\n", static_cast<unsigned long long>(config.seed),
                 found.size());
    for (const InvitationCounterfactual& c : found) {
      std::array<WristTrack, kCoverageModes> modes;
      for (int m = 0; m < kCoverageModes; ++m)
        modes[static_cast<std::size_t>(m)] =
            wristTrack(c.current, c.futures[static_cast<std::size_t>(m)], config.image_width);
      const PolicyObservation observation = observationBefore(c, spec);
      for (std::size_t i = 0; i < owned.size(); ++i) {
        std::vector<WristTrack> tracks;
        for (const PolicyPrediction& p : owned[i]->predictSamples(observation, static_cast<int>(samples)))
          tracks.push_back(wristTrack(p));
        const ModeCoverage mc = modeCoverage(tracks, modes);
        scores[i].at.push_back(mc);
        rows << config.seed << ',' << c.index << ',' << c.frame << ',' << c.drawn.target << ','
             << (c.drawn.right_hand ? 0 : 1) << ',' << number(mc.separation) << ',' << scores[i].name << ','
             << number(mc.coverage) << ',' << number(mc.right_hand_share) << ',' << number(mc.between_share);
        for (int r : mc.reached) rows << ',' << r;
        rows << '\n';
      }
      ++invitations;
    }
  }
  if (invitations == 0)
    throw InputError("no invitation with a full observation and a full horizon in " + std::to_string(sessions) +
                     " sessions: raise duration_s, --sessions or discussion.invite_pause_prob");

  std::ostringstream csv, md;
  csv << "policy,metric,mean,low,high,count\n";
  md << "Mode coverage at " << invitations << " invitations (" << sessions << " simulated " << styleName(first.style)
     << " sessions of " << first.duration_s << " s from seed " << first.seed
     << ", four counterfactual copies each); K = " << samples
     << " samples; mean [95% bootstrap interval over the invitations].\n\n"
     << "| policy | modes reached (of 4) | right-hand share of the samples that reached a mode | samples between "
        "modes |\n|---|---|---|---|\n";
  for (const PolicyModes& s : scores) {
    std::vector<double> coverage, right, between;
    std::vector<std::int64_t> ids;
    for (std::size_t k = 0; k < s.at.size(); ++k) {
      coverage.push_back(s.at[k].coverage);
      right.push_back(s.at[k].right_hand_share);
      between.push_back(s.at[k].between_share);
      ids.push_back(static_cast<std::int64_t>(k));
    }
    const Interval c = blockBootstrapMean(coverage, ids), r = blockBootstrapMean(right, ids),
                   b = blockBootstrapMean(between, ids);
    for (const auto& [metric, iv] :
         {std::pair<const char*, Interval>{"coverage", c}, {"right_hand_share", r}, {"between_share", b}})
      csv << s.name << ',' << metric << ',' << number(iv.mean) << ',' << number(iv.low) << ',' << number(iv.high) << ','
          << iv.count << '\n';
    md << "| " << s.name << " | " << formatInterval(c, 2) << " | " << formatInterval(r, 2) << " | "
       << formatInterval(b, 2) << " |\n";
  }
  writeFileAtomically(outputs[0], csv.str());
  writeFileAtomically(outputs[1], rows.str());
  writeFileAtomically(outputs[2], md.str());
  std::cout << md.str();
  std::cerr << "wrote " << outputs[0] << ", " << outputs[1] << ", " << outputs[2] << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return runTool("evaluate_modes", withLibtorchErrors<evaluateModes>, argc, argv); }
