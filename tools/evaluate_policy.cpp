// evaluate_policy: trained policies on a dataset's held-out samples, beside predict-no-motion and the simple
// baselines (core/evaluation/baseline_policies.h), with 95% block-bootstrap confidence intervals.
//   evaluate_policy --dataset FILE.h5 --checkpoint DIR [--baseline DIR] [--session DIR] --output PREFIX
//                   [--baselines LIST] [--config config/learning.yaml] [--set evaluation.key=value]...
//                   [--overwrite]
// Every policy gets the observation history as a node would (the session's frames, or its keypoints), so
// the time per decision covers pre-processing (resize or plotting) through the chunk; all policies are
// scored on the same samples (core/evaluation/policy_evaluation.h lists the metrics).
// Writes PREFIX.csv (policy, metric, mean and interval), PREFIX_samples.csv (per sample) and PREFIX.md.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "diffusion_facilitator/core/config/command_line.h"
#include "diffusion_facilitator/core/config/config_node.h"
#include "diffusion_facilitator/core/config/output_path.h"
#include "diffusion_facilitator/core/dataset/hdf5_dataset.h"
#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/evaluation/baseline_policies.h"
#include "diffusion_facilitator/core/evaluation/block_bootstrap.h"
#include "diffusion_facilitator/core/evaluation/policy_evaluation.h"
#include "diffusion_facilitator/core/policy/facilitator_policy.h"
#include "diffusion_facilitator/core/session/session.h"
#include "diffusion_facilitator/learning/policy/policy_factory.h"
#include "diffusion_facilitator/learning/tool/libtorch_errors.h"
#include "diffusion_facilitator/learning/training/best_epoch.h"

using namespace diffusion_facilitator;

namespace {

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// "a,b,c" -> {a, b, c}; "none" or "" -> {}.
std::vector<std::string> baselineNames(const std::string& list) {
  std::vector<std::string> names;
  if (list == "none") return names;
  std::stringstream in(list);
  for (std::string name; std::getline(in, name, ',');)
    if (!name.empty()) names.push_back(name);
  return names;
}

int evaluatePolicy(int argc, char** argv) {
  CommandLine cli(
      "evaluate_policy",
      "Trained policies on a dataset's held-out samples beside predict-no-motion and --baselines: next-frame MPJPE,\n"
      "average and final displacement error at 0.5 s and 1 s (one sample, the mean of K, the best of K),\n"
      "the samples' diversity, and the time per decision, each metric with a 95% block-bootstrap\n"
      "interval over the held-out time blocks. Writes PREFIX.csv, PREFIX_samples.csv and PREFIX.md.",
      {{"dataset", "dataset file (.h5) made by build_dataset", ""},
       {"checkpoint", "checkpoint folder of the policy to evaluate", ""},
       {"baseline", "checkpoint folder of a second policy to evaluate beside it (e.g. the MSE baseline)", ""},
       {"baselines",
        "simple baselines beside no_motion, comma-separated: constant_velocity, nearest_chunk (retrieval of "
        "the training chunk with the nearest keypoint features), random_chunk (a random training chunk); "
        "or none",
        "constant_velocity,nearest_chunk,random_chunk"},
       {"train-dataset",
        "dataset whose training split gives the chunk baselines their chunks (default: --dataset; give the "
        "training dataset when --dataset is a held-out session's, whose samples are all held out)",
        ""},
       {"session", "session folder the dataset was built from (default: the one the dataset names)", ""},
       {"output", "PREFIX of the result files", ""},
       {"config",
        "learning configuration, e.g. config/learning.yaml (its evaluation section is used; "
        "default: the built-in settings)",
        ""},
       {"set", "override a setting, e.g. --set evaluation.max_samples=150 (repeatable)", ""},
       {"overwrite", "replace existing result files of this PREFIX (each kept until its new one is complete)", "",
        true}});
  if (!cli.parse(argc, argv)) return 0;
  const std::string dataset_path = cli.require("dataset");
  const std::string checkpoint = cli.require("checkpoint");
  const std::string output = cli.require("output");
  const std::string baseline = cli.get("baseline");
  const std::string session_dir = cli.get("session");
  // The result files, checked before minutes of evaluation: none replaced without --overwrite, none an input.
  const std::vector<std::string> outputs = {output + ".csv", output + ".md", output + "_samples.csv"};
  for (const std::string& file : outputs)
    checkOutputPath(
        file,
        {dataset_path, checkpoint + "/checkpoint.yaml", baseline.empty() ? "" : baseline + "/checkpoint.yaml",
         session_dir, cli.get("config"), cli.get("train-dataset")},
        cli.flag("overwrite"), "--output");
  const ConfigNode config = cli.config();
  config.rejectUnknownKeys({"dataset", "model", "training", "evaluation"});
  const ConfigNode ev = config.child("evaluation");
  ev.rejectUnknownKeys({"split", "max_samples", "samples", "horizons_s", "bootstrap_resamples", "seed", "device",
                        "threads", "sampler", "extra_steps", "ddim_steps", "guidance_scale", "mean_scale", "inference",
                        "shuffled_observations", "facilitator_lag_frames"});
  EvaluationOptions options;
  options.split = ev.getChoice("split", {"eval", "all"}, "eval") == "all" ? DatasetSplit::kAll : DatasetSplit::kEval;
  options.max_samples = ev.getInt("max_samples", 0, 0);
  options.samples = static_cast<int>(ev.getInt("samples", 20, 1, 1000));
  options.horizons_s = ev.getDoubleList("horizons_s", {0.5, 1.0});
  options.shuffled_observations = ev.getBool("shuffled_observations", false);
  options.facilitator_lag_frames = static_cast<int>(ev.getInt("facilitator_lag_frames", 0, 0, 300));
  const int resamples = static_cast<int>(ev.getInt("bootstrap_resamples", 2000, 1, 1000000));

  const DatasetReader dataset(dataset_path);
  // A dataset of several sessions is refused by evaluatePolicies, which replays one session's frames.
  const Session session = Session::open(session_dir.empty() ? dataset.metadata().session_folders.front() : session_dir);
  if (!session.keypointWarning().empty())
    std::cerr << "evaluate_policy: warning: " << session.keypointWarning() << "\n";
  PolicyLoadOptions load;
  load.expected_spec = dataset.spec();
  load.device = ev.getString("device", "cpu");
  load.seed = static_cast<std::uint64_t>(ev.getInt("seed", 0, 0));
  load.threads = static_cast<int>(ev.getInt("threads", 0, 0, 256));
  load.inference = ev.getChoice("inference", {"auto", "eigen", "libtorch"}, "auto");
  load.sampler = ev.has("sampler") ? ev.getChoice("sampler", {"diffusion_x", "ddpm", "ddim"}, "diffusion_x") : "";
  load.extra_steps = static_cast<int>(ev.getInt("extra_steps", -1, -1, 1000));
  load.ddim_steps = static_cast<int>(ev.getInt("ddim_steps", -1, -1, 10000));
  load.guidance_scale = ev.getDouble("guidance_scale", -1.0, -1.0, 100.0);
  // The learned policy's only: the --baseline checkpoint (an MSE model) has no mean to scale.
  const double mean_scale = ev.getDouble("mean_scale", -1.0, -1.0, 1.0);

  std::vector<std::unique_ptr<FacilitatorPolicy>> owned;
  for (const std::string& folder : {checkpoint, baseline}) {
    if (folder.empty()) continue;
    PolicyLoadOptions options_here = load;
    if (folder == checkpoint) options_here.mean_scale = mean_scale;
    auto p = makeFacilitatorPolicy(folder, options_here);
    std::cerr << "loaded " << describePolicy(*p) << "\n";
    owned.push_back(std::move(p));
  }
  // A checkpoint whose served epoch was chosen on these very rows (training.best_epoch) is not scored on
  // held-out rows here: said on stderr and in the table's caption, not refused (the check is for the reader).
  const std::string selected_here = selectedOnTheseRows(readCheckpointInfo(checkpoint), dataset.metadata());
  if (!selected_here.empty()) std::cerr << "evaluate_policy: warning: " << selected_here << "\n";
  owned.push_back(std::make_unique<NoMotionPolicy>(dataset.spec()));
  {
    // The chunk baselines' chunks: never a row scored here (a held-out session's dataset has no training
    // split; its training session's dataset is given instead).
    std::unique_ptr<DatasetReader> train_dataset;
    if (!cli.get("train-dataset").empty()) {
      train_dataset = std::make_unique<DatasetReader>(cli.get("train-dataset"));
      dataset.spec().requireSame(train_dataset->spec(), dataset_path, cli.get("train-dataset"));
    }
    for (auto& p :
         makeBaselinePolicies(baselineNames(cli.get("baselines")), train_dataset ? *train_dataset : dataset, load.seed))
      owned.push_back(std::move(p));
  }
  std::vector<FacilitatorPolicy*> policies;
  for (auto& p : owned) policies.push_back(p.get());

  const EvaluationResult r =
      evaluatePolicies(policies, dataset, session, options, [](std::size_t done, std::size_t total) {
        if (done % 20 == 0 || done == total) std::fprintf(stderr, "\r%zu/%zu held-out samples", done, total);
      });
  std::fprintf(stderr, "\n");

  const std::filesystem::path prefix(output);
  if (!prefix.parent_path().empty()) std::filesystem::create_directories(prefix.parent_path());
  const ObservationSpec& spec = dataset.spec();
  std::ostringstream csv;
  csv << "policy,conditioning,metric,mean,low,high,count,network_calls,ms_median\n";
  // The Markdown table shows the headline metrics; the CSV has all of them.
  std::vector<std::string> shown;
  for (const char* m : {"next_frame", "ade@0.5s", "fde@0.5s", "fde@1.0s", "mean_fde@1.0s", "best_fde@1.0s", "apd@1.0s"})
    if (std::find(r.metric_names.begin(), r.metric_names.end(), m) != r.metric_names.end()) shown.push_back(m);
  std::ostringstream md;
  md << "Held-out samples: " << r.frames.size() << " of " << dataset.path() << " ("
     << conditioningName(spec.conditioning) << ", horizon " << spec.horizon << " frames, history " << spec.history
     << " x " << spec.history_stride << "); pixels of the " << spec.frame_width << "x" << spec.frame_height
     << " frame; mean [95% block-bootstrap interval]; K = " << options.samples << " samples.\n";
  if (options.facilitator_lag_frames > 0)
    md << "The facilitator is shown " << options.facilitator_lag_frames
       << " frames late (evaluation.facilitator_lag_frames), as a robot that lags the scene; the target is the "
          "human's future from that pose.\n";
  if (!selected_here.empty()) md << "**" << selected_here << "**\n";
  const std::set<std::int64_t> blocks(r.blocks.begin(), r.blocks.end());
  if (blocks.size() < 2)
    md << "Only one held-out time block: the intervals are degenerate (a longer session or smaller "
          "dataset.block_frames gives real ones).\n";
  md << "\n";
  md << "| policy | calls/decision | ms/decision (median) |";
  for (const std::string& m : shown) md << " " << m << " |";
  md << "\n|---|---|---|";
  for (std::size_t i = 0; i < shown.size(); ++i) md << "---|";
  md << "\n";
  for (const PolicyScores& s : r.policies) {
    char ms[32];
    std::snprintf(ms, sizeof(ms), "%.2f", median(s.ms));
    md << "| " << s.name << " | " << s.network_calls << " | " << ms << " |";
    for (std::size_t m = 0; m < r.metric_names.size(); ++m) {
      const Interval iv = blockBootstrapMean(s.metrics[m], r.blocks, resamples, 0);
      char line[512];
      std::snprintf(line, sizeof(line), "%s,%s,%s,%.5f,%.5f,%.5f,%lld,%d,%.3f", s.name.c_str(),
                    conditioningName(spec.conditioning).c_str(), r.metric_names[m].c_str(), iv.mean, iv.low, iv.high,
                    static_cast<long long>(iv.count), s.network_calls, median(s.ms));
      csv << line << "\n";
      if (std::find(shown.begin(), shown.end(), r.metric_names[m]) != shown.end())
        md << " " << formatInterval(iv, 3) << " |";
    }
    md << "\n";
  }
  std::cout << md.str();
  std::ostringstream per;
  per << "frame,block,policy,ms";
  for (const std::string& m : r.metric_names) per << "," << m;
  per << "\n";
  for (const PolicyScores& s : r.policies)
    for (std::size_t i = 0; i < r.frames.size(); ++i) {
      per << r.frames[i] << "," << r.blocks[i] << "," << s.name << "," << s.ms[i];
      for (std::size_t m = 0; m < r.metric_names.size(); ++m) per << "," << s.metrics[m][i];
      per << "\n";
    }
  writeFileAtomically(outputs[0], csv.str());
  writeFileAtomically(outputs[1], md.str());
  writeFileAtomically(outputs[2], per.str());
  std::cerr << "wrote " << output << ".csv, " << output << ".md, " << output << "_samples.csv\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return runTool("evaluate_policy", withLibtorchErrors<evaluatePolicy>, argc, argv); }
