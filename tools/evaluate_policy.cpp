// evaluate_policy: MPJPE of trained policies on a dataset's held-out time blocks, beside predict-no-motion.
//   evaluate_policy --dataset FILE.h5 --checkpoint DIR [--baseline DIR] [--session DIR] --output PREFIX
//                   [--config config/learning.yaml] [--set evaluation.key=value]...
// For every evaluation row the policy gets the observation as a node would (the session's frame, or its
// keypoints), so the time per frame covers pre-processing (resize or plotting) through prediction. MPJPE is
// the mean over the facilitator's valid joints of |current + predicted delta - true next position|, i.e.
// |predicted delta - true delta|, averaged over rows; in pixels and divided by the frame width.
// Writes PREFIX.csv (one line per policy), PREFIX_frames.csv (per row) and PREFIX.md.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "diffusion_facilitator/core/config/command_line.h"
#include "diffusion_facilitator/core/config/config_node.h"
#include "diffusion_facilitator/core/dataset/hdf5_dataset.h"
#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/learning/policy/diffusion_policy.h"
#include "diffusion_facilitator/core/learning/tool/libtorch_errors.h"
#include "diffusion_facilitator/core/policy/facilitator_policy.h"
#include "diffusion_facilitator/core/session/session.h"

using namespace diffusion_facilitator;

namespace {

struct Candidate {
  std::string name;
  std::unique_ptr<FacilitatorPolicy> policy;
  double error_sum = 0.0;
  std::int64_t rows = 0;
  std::vector<double> ms;
  std::vector<double> row_error;  // NaN where the row has no valid joint
};

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

int evaluatePolicy(int argc, char** argv) {
  CommandLine cli("evaluate_policy",
                  "MPJPE of trained policies on a dataset's held-out time blocks, beside predict-no-motion. Each\n"
                  "policy gets the observation as a node would (the session's frame, or its keypoints), so the time\n"
                  "per frame covers pre-processing through prediction. MPJPE: the mean over the facilitator's valid\n"
                  "joints of |predicted delta - true delta|, averaged over rows, in pixels and divided by the frame\n"
                  "width. Writes PREFIX.csv (one line per policy), PREFIX_frames.csv (per row) and PREFIX.md.",
                  {{"dataset", "dataset file (.h5) made by build_dataset", ""},
                   {"checkpoint", "checkpoint folder of the policy to evaluate", ""},
                   {"baseline", "checkpoint folder of a second policy to evaluate beside it (e.g. the MSE baseline)",
                    ""},
                   {"session", "session folder the dataset was built from (default: the one the dataset names)", ""},
                   {"output", "PREFIX of the result files", ""},
                   {"config", "learning configuration, e.g. config/learning.yaml (its evaluation section is used; "
                              "default: the built-in settings)", ""},
                   {"set", "override a setting, e.g. --set evaluation.max_rows=150 (repeatable)", ""}});
  if (!cli.parse(argc, argv)) return 0;
  const std::string dataset_path = cli.require("dataset");
  const std::string checkpoint = cli.require("checkpoint");
  const std::string output = cli.require("output");
  const std::string baseline = cli.get("baseline");
  const std::string session_dir = cli.get("session");
  const ConfigNode config = cli.config();
  const ConfigNode ev = config.child("evaluation");
  ev.rejectUnknownKeys({"max_rows", "seed", "device", "threads"});
  const std::int64_t max_rows = ev.getInt("max_rows", 0, 0);

  const DatasetReader dataset(dataset_path);
  const DatasetMetadata& meta = dataset.metadata();
  const Session session = Session::open(session_dir.empty() ? meta.session_folder : session_dir);
  if (session.info().image_width != meta.image_width || session.info().image_height != meta.image_height)
    throw InputError("the session's frames are " + std::to_string(session.info().image_width) + "x" +
                     std::to_string(session.info().image_height) + " but the dataset was built from " +
                     std::to_string(meta.image_width) + "x" + std::to_string(meta.image_height));
  PolicyLoadOptions load;
  load.expected_conditioning = meta.conditioning;
  load.expected_joints = meta.joints;
  load.device = ev.getString("device", "cpu");
  load.seed = static_cast<std::uint64_t>(ev.getInt("seed", 0, 0));
  load.threads = static_cast<int>(ev.getInt("threads", 0, 0, 256));

  std::vector<Candidate> candidates;
  auto addPolicy = [&](const std::string& folder) {
    auto p = DiffusionPolicy::load(folder, load);
    std::cerr << "loaded " << p->description() << "\n";
    Candidate c;
    c.name = p->kindName() + ":" + std::filesystem::path(folder).filename().string();
    c.policy = std::move(p);
    candidates.push_back(std::move(c));
  };
  addPolicy(checkpoint);
  if (!baseline.empty()) addPolicy(baseline);
  {
    Candidate c;
    c.name = "no_motion";
    c.policy = std::make_unique<NoMotionPolicy>(meta.joints, meta.conditioning);
    candidates.push_back(std::move(c));
  }

  std::vector<std::int64_t> rows = dataset.splitRows(true);
  if (rows.empty()) throw InputError(dataset_path + ": the dataset has no evaluation rows");
  if (max_rows > 0 && static_cast<std::int64_t>(rows.size()) > max_rows) {
    // An even spread over the held-out blocks rather than the first rows only.
    std::vector<std::int64_t> picked;
    for (std::int64_t k = 0; k < max_rows; ++k)
      picked.push_back(rows[static_cast<std::size_t>(k * static_cast<std::int64_t>(rows.size()) / max_rows)]);
    rows = picked;
  }
  const std::size_t J = meta.joints.size();
  std::vector<std::int64_t> frames;
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const DatasetBatch b = dataset.read({rows[r]});
    frames.push_back(b.frame_index[0]);
    PolicyObservation obs;
    obs.people = session.keypoints(b.frame_index[0]);
    if (meta.conditioning == Conditioning::kRaw) obs.image = session.image(b.frame_index[0]);
    for (Candidate& c : candidates) {
      const auto start = std::chrono::steady_clock::now();
      const PolicyPrediction p = c.policy->predict(obs);
      c.ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
      double sum = 0.0;
      int n = 0;
      for (std::size_t j = 0; j < J; ++j) {
        if (!b.action_valid[j]) continue;
        const double ex = p.dx(0, static_cast<Eigen::Index>(j)) - b.actions[2 * j];
        const double ey = p.dy(0, static_cast<Eigen::Index>(j)) - b.actions[2 * j + 1];
        sum += std::sqrt(ex * ex + ey * ey);
        ++n;
      }
      if (n > 0) {
        c.error_sum += sum / n;
        ++c.rows;
        c.row_error.push_back(sum / n);
      } else {
        c.row_error.push_back(std::nan(""));
      }
    }
    if ((r + 1) % 20 == 0 || r + 1 == rows.size())
      std::fprintf(stderr, "\r%zu/%zu held-out rows", r + 1, rows.size());
  }
  std::fprintf(stderr, "\n");

  const std::filesystem::path prefix(output);
  if (!prefix.parent_path().empty()) std::filesystem::create_directories(prefix.parent_path());
  std::ofstream csv(output + ".csv");
  csv << "policy,conditioning,rows,mpjpe_px,mpjpe_normalized,ms_per_frame_mean,ms_per_frame_median\n";
  std::ofstream md(output + ".md");
  md << "| policy | conditioning | rows | MPJPE (px, " << meta.image_width << "x" << meta.image_height
     << ") | MPJPE / width | ms/frame (mean) | ms/frame (median) |\n|---|---|---|---|---|---|---|\n";
  for (const Candidate& c : candidates) {
    const double mpjpe = c.rows ? c.error_sum / c.rows : std::nan("");
    double ms_mean = 0.0;
    for (double v : c.ms) ms_mean += v;
    ms_mean /= std::max<std::size_t>(c.ms.size(), 1);
    char line[512];
    std::snprintf(line, sizeof(line), "%s,%s,%lld,%.4f,%.6f,%.3f,%.3f", c.name.c_str(),
                  conditioningName(meta.conditioning).c_str(), static_cast<long long>(c.rows), mpjpe,
                  mpjpe / meta.image_width, ms_mean, median(c.ms));
    csv << line << "\n";
    std::snprintf(line, sizeof(line), "| %s | %s | %lld | %.3f | %.5f | %.2f | %.2f |", c.name.c_str(),
                  conditioningName(meta.conditioning).c_str(), static_cast<long long>(c.rows), mpjpe,
                  mpjpe / meta.image_width, ms_mean, median(c.ms));
    md << line << "\n";
    std::printf("%s\n", line);
  }
  std::ofstream per(output + "_frames.csv");
  per << "row,frame,policy,mpjpe_px,ms\n";
  for (const Candidate& c : candidates)
    for (std::size_t r = 0; r < rows.size(); ++r)
      per << rows[r] << "," << frames[r] << "," << c.name << "," << c.row_error[r] << "," << c.ms[r] << "\n";
  if (!csv || !md || !per) throw FormatError(output + ": cannot write the results (disk full?)");
  std::cerr << "wrote " << output << ".csv, " << output << ".md, " << output << "_frames.csv\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return runTool("evaluate_policy", withLibtorchErrors<evaluatePolicy>, argc, argv); }
