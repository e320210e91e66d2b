// Builds the dataset of one session, or of several (one behaviour, more discussions and bodies): the frames'
// everyone-keypoints, the facilitator's target track
// (estimator keypoints, ground truth or smoothed keypoints, failures masked), the time-block split, the
// observation images for raw and plotted conditioning (streamed, one frame at a time), and the training
// statistics of the action chunks. Writes HDF5 (hdf5_dataset.h).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "diffusion_facilitator/core/dataset/facilitator_track.h"
#include "diffusion_facilitator/core/observation/observation_spec.h"

namespace diffusion_facilitator {

class ConfigNode;
class Session;

enum class ActionSource { kKeypoints, kGroundTruth, kSmoothed };
std::string actionSourceName(ActionSource source);  // "keypoints", "ground_truth", "smoothed"

struct DatasetBuildOptions {
  // What the policy will observe and predict; frame size and fps are taken from the session.
  ObservationSpec spec;
  // Where the facilitator's target joints come from: the estimator's keypoints (as in the paper), a
  // simulated session's clean poses, or the keypoints through a zero-lag smoother (real recordings have no
  // ground truth, and the estimator's frame-to-frame jitter is no behaviour to imitate). Observations always
  // use the estimator keypoints, as the live pose node will.
  ActionSource action_source = ActionSource::kKeypoints;
  // min_confidence is the spec's; the smoother's width (used with action_source: smoothed) is 2 frames.
  FacilitatorTrackOptions track = [] {
    FacilitatorTrackOptions t;
    t.smoothing_sigma_frames = 2.0;
    return t;
  }();
  std::int64_t block_frames = 300;
  double eval_fraction = 0.2;  // 1: the whole session is held out (a test session)
  std::uint64_t seed = 0;
  int compression = 1;          // deflate level 0-9 of the observation chunks
  std::int64_t max_frames = 0;  // 0: the whole session

  // Reads the `dataset:` section; unknown keys are errors.
  static DatasetBuildOptions fromConfig(const ConfigNode& section);
  std::string toYaml() const;
};

struct DatasetBuildSummary {
  std::int64_t frames = 0;
  std::int64_t train_samples = 0;
  std::int64_t eval_samples = 0;
  std::int64_t failures = 0;         // joint-frames masked as estimator failures
  double valid_target_fraction = 0;  // valid facilitator joint-frames
};

using BuildProgress = std::function<void(std::int64_t done, std::int64_t total)>;

// Throws InputError for a session that gives no sample (too short, no facilitator) or lacks images for raw
// conditioning, ConfigError for bad options, FormatError for unreadable frames. `output_path` is only
// replaced once the new file is complete.
DatasetBuildSummary buildDataset(const Session& session, const std::string& output_path,
                                 const DatasetBuildOptions& options, const BuildProgress& progress = {});

// Several sessions, one after the other in one dataset. Each session keeps its own time-block split
// (session i is split with seed + i, so the first session splits as it would alone), its blocks are numbered
// on from the previous session's, and no history or action chunk crosses from one session into the next.
// The sessions must agree in frame size and fps (InputError otherwise); max_frames applies to each.
// Progress counts the frames of all sessions.
DatasetBuildSummary buildDataset(const std::vector<const Session*>& sessions, const std::string& output_path,
                                 const DatasetBuildOptions& options, const BuildProgress& progress = {});

}  // namespace diffusion_facilitator
