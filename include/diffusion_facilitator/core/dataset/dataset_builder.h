// Builds the (o, a) dataset of one session: streams frames one at a time (observation, facilitator motion
// to the next frame), assigns time-block splits, accumulates the training statistics and writes HDF5.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "diffusion_facilitator/core/policy/facilitator_policy.h"

namespace diffusion_facilitator {

class ConfigNode;
class Session;

struct DatasetBuildOptions {
  Conditioning conditioning = Conditioning::kPlotted;
  std::vector<int> joints = defaultFacilitatorJoints();
  int observation_size = 128;
  // Where the facilitator's joints (the actions) come from: "keypoints" (what an estimator gave, as in the
  // paper) or "ground_truth" (a simulated session's clean poses). Plotted observations always draw
  // `keypoints`, since that is what the live pose node will have.
  std::string action_source = "keypoints";
  double min_confidence = 0.05;
  std::int64_t block_frames = 300;
  double eval_fraction = 0.2;
  std::uint64_t seed = 0;
  int compression = 1;            // deflate level 0-9 of the observation chunks
  std::int64_t max_frames = 0;    // 0: the whole session
  bool skip_missing_facilitator = true;  // drop pairs where no facilitator joint is valid

  // Reads the `dataset:` section; unknown keys are errors.
  static DatasetBuildOptions fromConfig(const ConfigNode& section);
  std::string toYaml() const;
};

struct DatasetBuildSummary {
  std::int64_t frames = 0;          // frames read
  std::int64_t rows = 0;            // pairs written
  std::int64_t train_rows = 0;
  std::int64_t eval_rows = 0;
  std::int64_t skipped_pairs = 0;   // no valid facilitator joint
  double valid_joint_fraction = 0;  // over written rows
};

using BuildProgress = std::function<void(std::int64_t done, std::int64_t total)>;

// Throws InputError for a session that gives no pair (too short, no facilitator) or lacks images for raw
// conditioning, ConfigError for bad options, FormatError for unreadable frames. `output_path` is only
// replaced once the new file is complete.
DatasetBuildSummary buildDataset(const Session& session, const std::string& output_path,
                                 const DatasetBuildOptions& options, const BuildProgress& progress = {});

}  // namespace diffusion_facilitator
