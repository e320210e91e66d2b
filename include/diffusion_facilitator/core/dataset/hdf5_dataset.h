// The (o, a) dataset file, HDF5 through the C API (readable with h5py). One row per frame of the session
// (F frames); samples (an observation history and the action chunk that follows it) are assembled from the
// frames by the reader, so one file serves any training batch without storing a window per sample.
//   keypoints          float32 [F, P, 25, 3]  everyone's keypoints (x, y pixels, confidence; 0 = missing)
//   person_id          int32   [F, P]         track id, -1 for an empty slot
//   person_role        uint8   [F, P]         Role (0 unknown, 1 participant, 2 facilitator)
//   facilitator_xy     float32 [F, J, 2]      the action source's facilitator joints (pixels)
//   facilitator_valid  uint8   [F, J]         0 where missing or an estimator failure
//   split              uint8   [F]            0 train, 1 eval
//   block              int32   [F]            time block of the frame (numbered on across sessions)
//   session            int32   [F]            index of the frame's session in session_folders
//   observations       uint8   [F, S, S, 3]   raw / plotted conditioning only: BGR, one frame per chunk
//   normalization/action_mean, normalization/action_std  float32 [H, J, 2] (training samples only)
// Root attributes: format_version (3), software_version, observation_spec (YAML of the ObservationSpec),
// action_source, session_name (the names joined by " + "), session_folders (a YAML list), seed, build_config (YAML),
// block_frames, eval_fraction, frames, train_count, eval_count (samples), failures (joint-frames masked as estimator
// failures).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "diffusion_facilitator/core/dataset/action_normalization.h"
#include "diffusion_facilitator/core/dataset/facilitator_track.h"
#include "diffusion_facilitator/core/observation/observation_spec.h"
#include "diffusion_facilitator/core/pose/keypoint.h"

namespace diffusion_facilitator {

// 3: several sessions per dataset (the session column, session_folders).
constexpr std::int64_t kDatasetFormatVersion = 3;

struct DatasetMetadata {
  std::int64_t format_version = kDatasetFormatVersion;
  std::string software_version;
  ObservationSpec spec;
  std::string action_source;
  std::string session_name;                  // the sessions' names, joined by " + "
  std::vector<std::string> session_folders;  // absolute, one per session, in frame order
  std::uint64_t seed = 0;
  std::string build_config;  // the resolved building options, YAML
  std::int64_t block_frames = 0;
  double eval_fraction = 0.0;
  std::int64_t frames = 0;
  std::int64_t train_count = 0;  // samples
  std::int64_t eval_count = 0;
  std::int64_t failures = 0;
};

// Everything of a dataset but its images: small enough to keep in memory (about 1 KB a frame).
struct DatasetFrames {
  std::int64_t count = 0;
  int slots = 0;                          // P
  std::vector<float> keypoints;           // count x P x 25 x 3
  std::vector<std::int32_t> person_id;    // count x P
  std::vector<std::uint8_t> person_role;  // count x P
  FacilitatorTrack track;                 // count x J
  std::vector<std::uint8_t> split;        // count
  std::vector<std::int32_t> block;        // count
  std::vector<std::int32_t> session;      // count: index into DatasetMetadata::session_folders
  int image_width = 0, image_height = 0;

  // Frame f's people as a PeopleFrame (what the session had, in slot order).
  PeopleFrame people(std::int64_t f) const;
  // The action chunk of frame t (chunkTarget) with the steps past the end of t's session masked, as at the
  // end of a recording: a chunk never reaches into the next session. Returns the number of valid entries.
  int chunk(std::int64_t t, int horizon, std::vector<float>& values, std::vector<std::uint8_t>& mask) const;
};

// The observation history of the sample at frame t, newest first, clamped to the first frame of the sample's
// segment (a run of frames of one session and one split): a training sample never sees held-out frames or
// another session, and the start of a recording is padded by repetition as ObservationHistory pads the start
// of a live stream.
std::vector<std::int64_t> historyFrames(std::int64_t t, std::int64_t segment_start, const ObservationSpec& spec);

// Streams the observation images into `<path>.tmp` (one per frame, in order) and writes the rest in
// finish(), which renames the file to `path`, so an interrupted build leaves any earlier file untouched.
class DatasetWriter {
 public:
  DatasetWriter(const std::string& path, const DatasetMetadata& metadata, int compression_level = 1);
  ~DatasetWriter();  // without finish(): removes the temporary file
  DatasetWriter(const DatasetWriter&) = delete;
  DatasetWriter& operator=(const DatasetWriter&) = delete;

  // Image conditionings: frame `images()`'s observation, S x S CV_8UC3.
  void appendImage(const cv::Mat& observation);
  std::int64_t images() const;
  // Throws InputError if the frames and the images (for image conditioning) disagree in count.
  void finish(const DatasetFrames& frames, const ActionNormalization& normalization, std::int64_t train_count,
              std::int64_t eval_count);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// A batch of samples, flattened row-major.
struct DatasetBatch {
  std::vector<std::int64_t> samples;       // frame index of each sample's current frame
  std::vector<std::uint8_t> images;        // B x history x S x S x 3 (image conditionings), newest first
  std::vector<float> features;             // B x keypointFeatureDim (keypoints conditioning)
  std::vector<float> actions;              // B x actionDim, pixels; 0 where invalid
  std::vector<std::uint8_t> action_valid;  // B x horizon x J
};

enum class DatasetSplit { kTrain, kEval, kAll };

// Opens a finished dataset. The per-frame arrays (and, for keypoints conditioning, the per-frame features)
// are kept in memory; images are read per batch through a bounded chunk cache.
class DatasetReader {
 public:
  // Throws FormatError if the file is missing, not HDF5, truncated, of another format version, or lacks a
  // dataset or attribute.
  explicit DatasetReader(const std::string& path);
  ~DatasetReader();
  DatasetReader(const DatasetReader&) = delete;
  DatasetReader& operator=(const DatasetReader&) = delete;

  const std::string& path() const;
  const DatasetMetadata& metadata() const;
  const ObservationSpec& spec() const { return metadata().spec; }
  const ActionNormalization& normalization() const;
  const DatasetFrames& frames() const;
  // Current frames of the samples of a split, ascending. kAll: every sample (a dataset of a held-out session).
  std::vector<std::int64_t> samples(DatasetSplit split) const;
  std::vector<std::int64_t> historyOf(std::int64_t sample) const;
  DatasetBatch read(const std::vector<std::int64_t>& samples) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The samples of a frame table: frames t whose chunk t+1..t+H lies in t's segment and has a valid entry.
// Shared by the builder (counts, statistics) and the reader, so both agree.
std::vector<std::int64_t> sampleFrames(const DatasetFrames& frames, const ObservationSpec& spec,
                                       int split);  // split -1: all
// The first frame of each frame's segment: a segment ends where the split or the session changes.
std::vector<std::int64_t> segmentStarts(const DatasetFrames& frames);

}  // namespace diffusion_facilitator
