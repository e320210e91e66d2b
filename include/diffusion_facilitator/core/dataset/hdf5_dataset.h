// The (o, a) dataset file, HDF5 through the C API (readable with h5py). Layout, N rows:
//   observations     uint8   [N, S, S, 3]  BGR, chunked one row per chunk (optionally deflated)
//   actions          float32 [N, J, 2]     (dx, dy) pixels; 0 where invalid
//   action_valid     uint8   [N, J]
//   current_position float32 [N, J, 2]     facilitator joints at the observation's frame (pixels)
//   current_valid    uint8   [N, J]
//   frame_index      int64   [N]           frame of the observation in the session
//   split            uint8   [N]           0 train, 1 eval
//   block            int32   [N]           time block of the row
//   normalization/action_mean, normalization/action_std  float32 [J, 2] (training rows only)
// Root attributes: format_version, software_version, conditioning, joints, observation_size,
// channel_order, image_width, image_height, fps, session_name, session_folder, seed, build_config (YAML),
// block_frames, eval_fraction, train_count, eval_count.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "diffusion_facilitator/core/dataset/action_normalization.h"
#include "diffusion_facilitator/core/dataset/facilitator_motion.h"
#include "diffusion_facilitator/core/policy/facilitator_policy.h"

namespace diffusion_facilitator {

struct DatasetMetadata {
  std::int64_t format_version = 1;
  std::string software_version;
  Conditioning conditioning = Conditioning::kPlotted;
  std::vector<int> joints;
  int observation_size = 128;
  int image_width = 1920;
  int image_height = 960;
  double fps = 29.97;
  std::string session_name;
  std::string session_folder;
  std::uint64_t seed = 0;
  std::string build_config;  // the resolved building options, YAML
  std::int64_t block_frames = 0;
  double eval_fraction = 0.0;
  std::int64_t train_count = 0;
  std::int64_t eval_count = 0;
};

// Streams rows into `<path>.tmp` and renames it to `path` in finish(), so an interrupted build leaves any
// earlier file at `path` untouched and never a half-written file under the final name.
class DatasetWriter {
 public:
  DatasetWriter(const std::string& path, const DatasetMetadata& metadata, int compression_level = 1);
  ~DatasetWriter();  // without finish(): removes the temporary file
  DatasetWriter(const DatasetWriter&) = delete;
  DatasetWriter& operator=(const DatasetWriter&) = delete;

  // `observation` must be S x S CV_8UC3; `motion` must have J joints.
  void append(const cv::Mat& observation, const FacilitatorMotion& motion, std::int64_t frame_index, bool eval,
              std::int32_t block);
  std::int64_t rows() const;
  // Writes the statistics and the final counts, closes and renames. Throws InputError if no row was added.
  void finish(const ActionNormalization& normalization);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// A batch of rows, flattened row-major as in the file.
struct DatasetBatch {
  std::vector<std::int64_t> rows;
  std::vector<std::uint8_t> observations;  // B * S * S * 3
  std::vector<float> actions;              // B * J * 2
  std::vector<std::uint8_t> action_valid;  // B * J
  std::vector<float> current_position;     // B * J * 2
  std::vector<std::uint8_t> current_valid; // B * J
  std::vector<std::int64_t> frame_index;   // B
};

// Opens a finished dataset. The per-row vectors (a few bytes per row) are kept in memory; images are read
// per batch through a bounded chunk cache, so memory does not grow with the dataset.
class DatasetReader {
 public:
  // Throws FormatError if the file is missing, not HDF5, truncated or lacks a dataset/attribute.
  explicit DatasetReader(const std::string& path);
  ~DatasetReader();
  DatasetReader(const DatasetReader&) = delete;
  DatasetReader& operator=(const DatasetReader&) = delete;

  const std::string& path() const;
  const DatasetMetadata& metadata() const;
  const ActionNormalization& normalization() const;
  std::int64_t rows() const;
  std::size_t joints() const { return metadata().joints.size(); }
  // Rows of the training (eval = false) or evaluation split, ascending.
  std::vector<std::int64_t> splitRows(bool eval) const;
  DatasetBatch read(const std::vector<std::int64_t>& rows) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace diffusion_facilitator
