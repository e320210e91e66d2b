// Dataset building: actions (seam-aware, masked), time-block split, statistics, HDF5 round trip, errors.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "diffusion_facilitator/core/config/config_node.h"
#include "diffusion_facilitator/core/config/software_version.h"
#include "diffusion_facilitator/core/dataset/action_normalization.h"
#include "diffusion_facilitator/core/dataset/dataset_builder.h"
#include "diffusion_facilitator/core/dataset/facilitator_motion.h"
#include "diffusion_facilitator/core/dataset/hdf5_dataset.h"
#include "diffusion_facilitator/core/dataset/observation.h"
#include "diffusion_facilitator/core/dataset/time_block_split.h"
#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/pose/keypoint_formats.h"
#include "diffusion_facilitator/core/pose/pose_plot.h"
#include "diffusion_facilitator/core/session/session.h"
#include "learning_test_session.h"

using namespace diffusion_facilitator;
namespace fs = std::filesystem;

namespace {
std::string tempDir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("df_dataset_test_" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p.string();
}
}  // namespace

TEST(DatasetMotion, SeamAwareAndMasked) {
  PeopleFrame a, b;
  a.image_width = b.image_width = 480;
  a.image_height = b.image_height = 240;
  Person pa, pb;
  pa.role = pb.role = Role::kFacilitator;
  pa.keypoints[kNose] = {478.0, 100.0, 0.9};
  pb.keypoints[kNose] = {1.0, 98.0, 0.9};  // crossed the seam: moved +3 px, not -477
  pa.keypoints[kRWrist] = {200.0, 150.0, 0.9};
  pb.keypoints[kRWrist] = {0.0, 0.0, 0.0};  // missing in the next frame
  pa.keypoints[kLWrist] = {210.0, 150.0, 0.01};  // below min_confidence
  pb.keypoints[kLWrist] = {211.0, 150.0, 0.9};
  a.people = {pa};
  b.people = {pb};
  const FacilitatorMotion m = facilitatorMotion(a, b, {kNose, kRWrist, kLWrist}, 0.05);
  EXPECT_EQ(m.valid, (std::vector<std::uint8_t>{1, 0, 0}));
  EXPECT_EQ(m.current_valid, (std::vector<std::uint8_t>{1, 1, 0}));
  EXPECT_FLOAT_EQ(m.dx[0], 3.0f);
  EXPECT_FLOAT_EQ(m.dy[0], -2.0f);
  EXPECT_FLOAT_EQ(m.dx[1], 0.0f);
  // No facilitator in the next frame: everything invalid.
  b.people[0].role = Role::kParticipant;
  EXPECT_EQ(facilitatorMotion(a, b, {kNose}).validCount(), 0);
  EXPECT_THROW(facilitatorMotion(a, b, {25}), InputError);
}

TEST(DatasetSplit, ContiguousSeededBlocks) {
  TimeBlockSplitOptions o;
  o.block_frames = 10;
  o.eval_fraction = 0.2;
  o.seed = 5;
  const auto s = timeBlockSplit(95, o);  // 10 blocks, the last one short
  ASSERT_EQ(s.size(), 95u);
  std::set<int> eval_blocks;
  for (int i = 0; i < 95; ++i) {
    EXPECT_EQ(s[i], s[(i / 10) * 10]) << "a block is split at item " << i;
    if (s[i]) eval_blocks.insert(i / 10);
  }
  EXPECT_EQ(eval_blocks.size(), 2u);
  EXPECT_EQ(timeBlockSplit(95, o), s);  // same seed, same split
  o.seed = 6;
  EXPECT_EQ(timeBlockSplit(95, o).size(), 95u);
  // Two blocks: one of each; a single block: all training.
  o.block_frames = 50;
  auto two = timeBlockSplit(100, o);
  EXPECT_EQ(std::count(two.begin(), two.end(), 1), 50);
  const auto one = timeBlockSplit(40, o);
  EXPECT_EQ(std::count(one.begin(), one.end(), 1), 0);
  o.block_frames = 0;
  EXPECT_THROW(timeBlockSplit(10, o), ConfigError);
}

TEST(DatasetStats, WelfordMatchesDirectComputation) {
  ActionStatsAccumulator acc(1);
  const std::vector<float> xs{1.f, 2.f, 4.f, 7.f};
  for (float x : xs) {
    FacilitatorMotion m;
    m.dx = {x};
    m.dy = {-x};
    m.valid = {1};
    m.current_valid = {1};
    m.x = m.y = {0.f};
    acc.add(m);
  }
  FacilitatorMotion invalid;
  invalid.dx = {1000.f};
  invalid.dy = {1000.f};
  invalid.valid = {0};
  acc.add(invalid);  // ignored
  const ActionNormalization n = acc.finish();
  EXPECT_NEAR(n.mean[0], 3.5, 1e-6);
  EXPECT_NEAR(n.mean[1], -3.5, 1e-6);
  // sample std of 1, 2, 4, 7: sqrt(21 / 3)
  EXPECT_NEAR(n.std[0], std::sqrt(7.0), 1e-5);
  EXPECT_EQ(n.count[0], 4);
  const ActionNormalization back = ActionNormalization::fromYaml(n.toYaml(), "test");
  EXPECT_EQ(back.mean, n.mean);
  EXPECT_EQ(back.std, n.std);
}

TEST(DatasetBuild, PlottedRoundTripThroughHdf5) {
  const std::string dir = tempDir("plotted");
  test_session::Options so;
  so.frames = 50;
  so.images = false;
  so.missing_left_wrist_frame = 20;
  const Session session = Session::open(test_session::writeSession(dir + "/session", so));
  DatasetBuildOptions o;
  o.block_frames = 10;
  o.seed = 3;
  const std::string path = dir + "/plotted.h5";
  std::int64_t last_progress = 0;
  const DatasetBuildSummary summary = buildDataset(session, path, o, [&](std::int64_t done, std::int64_t total) {
    EXPECT_EQ(total, 49);
    last_progress = done;
  });
  EXPECT_EQ(last_progress, 49);
  EXPECT_EQ(summary.rows, 49);
  EXPECT_TRUE(summary.eval_rows == 9 || summary.eval_rows == 10) << summary.eval_rows;  // one of 5 blocks
  EXPECT_FALSE(fs::exists(path + ".tmp"));

  DatasetReader reader(path);
  const DatasetMetadata& m = reader.metadata();
  EXPECT_EQ(reader.rows(), 49);
  EXPECT_EQ(m.conditioning, Conditioning::kPlotted);
  EXPECT_EQ(m.joints, defaultFacilitatorJoints());
  EXPECT_EQ(m.software_version, softwareVersion());
  EXPECT_EQ(m.seed, 3u);
  EXPECT_EQ(m.image_width, 480);
  EXPECT_NE(m.build_config.find("conditioning: plotted"), std::string::npos);
  EXPECT_EQ(static_cast<std::int64_t>(reader.splitRows(true).size()), m.eval_count);
  EXPECT_EQ(static_cast<std::int64_t>(reader.splitRows(false).size()), m.train_count);

  const std::size_t J = reader.joints();
  const DatasetBatch b = reader.read({0, 19, 20, 30});
  ASSERT_EQ(b.observations.size(), 4u * 128 * 128 * 3);
  // Row 0's observation is the plot of frame 0.
  const cv::Mat expected = plotPeople(session.keypoints(0));
  EXPECT_EQ(std::memcmp(expected.data, b.observations.data(), 128 * 128 * 3), 0);
  // Nose (column 0) moves with the sway, across the seam, never by a frame width.
  for (std::size_t k = 0; k < 4; ++k) {
    const long long t = b.frame_index[k];
    const double expect_dx = test_session::facilitatorSway(t + 1) - test_session::facilitatorSway(t);
    EXPECT_NEAR(b.actions[k * J * 2 + 0], expect_dx, 1e-3) << "frame " << t;
    EXPECT_EQ(b.action_valid[k * J + 0], 1);
  }
  // Right wrist (column 4) moves at the speed set by the cue.
  EXPECT_NEAR(b.actions[0 * J * 2 + 4 * 2 + 1], test_session::facilitatorSpeed(test_session::cueHeight(0)), 1e-3);
  // The left wrist (column 7) is missing in frame 20: pairs 19->20 and 20->21 are masked.
  EXPECT_EQ(b.action_valid[1 * J + 7], 0);
  EXPECT_EQ(b.action_valid[2 * J + 7], 0);
  EXPECT_EQ(b.current_valid[2 * J + 7], 0);
  EXPECT_EQ(b.action_valid[3 * J + 7], 1);

  // Statistics: recomputed from the training rows.
  double sum = 0;
  int n = 0;
  const DatasetBatch train = reader.read(reader.splitRows(false));
  for (std::size_t k = 0; k < train.rows.size(); ++k)
    if (train.action_valid[k * J + 4]) {
      sum += train.actions[k * J * 2 + 4 * 2 + 1];
      ++n;
    }
  EXPECT_NEAR(reader.normalization().mean[4 * 2 + 1], sum / n, 1e-4);
  EXPECT_THROW(reader.read({49}), InputError);
}

TEST(DatasetBuild, RawObservationIsTheResizedFrame) {
  const std::string dir = tempDir("raw");
  test_session::Options so;
  so.frames = 12;
  const Session session = Session::open(test_session::writeSession(dir + "/session", so));
  DatasetBuildOptions o;
  o.conditioning = Conditioning::kRaw;
  o.observation_size = 64;
  o.block_frames = 4;
  o.compression = 0;
  const std::string path = dir + "/raw.h5";
  buildDataset(session, path, o);
  DatasetReader reader(path);
  EXPECT_EQ(reader.metadata().conditioning, Conditioning::kRaw);
  const DatasetBatch b = reader.read({5});
  cv::Mat expected;
  cv::resize(session.image(5), expected, cv::Size(64, 64), 0, 0, cv::INTER_AREA);
  EXPECT_EQ(std::memcmp(expected.data, b.observations.data(), 64 * 64 * 3), 0);
}

TEST(DatasetBuild, ErrorsLeaveExistingFilesAlone) {
  const std::string dir = tempDir("errors");
  const std::string path = dir + "/existing.h5";
  { std::ofstream(path) << "precious"; }
  // One frame: no pair.
  test_session::Options so;
  so.frames = 1;
  so.images = false;
  const Session one = Session::open(test_session::writeSession(dir + "/one", so));
  EXPECT_THROW(buildDataset(one, path, DatasetBuildOptions()), InputError);
  // Raw conditioning without frames.
  so.frames = 5;
  const Session no_images = Session::open(test_session::writeSession(dir + "/noimg", so));
  DatasetBuildOptions raw;
  raw.conditioning = Conditioning::kRaw;
  EXPECT_THROW(buildDataset(no_images, path, raw), InputError);
  // A session without a facilitator gives no row.
  so.facilitator_present = false;
  EXPECT_THROW(buildDataset(Session::open(test_session::writeSession(dir + "/nofac", so)), path, DatasetBuildOptions()),
               InputError);
  std::ifstream in(path);
  std::string content;
  in >> content;
  EXPECT_EQ(content, "precious");
  EXPECT_FALSE(fs::exists(path + ".tmp"));

  // Not HDF5, missing, truncated.
  EXPECT_THROW(DatasetReader{path}, FormatError);
  EXPECT_THROW(DatasetReader{dir + "/missing.h5"}, FormatError);
  buildDataset(Session::open(dir + "/noimg"), dir + "/good.h5", DatasetBuildOptions());
  const auto size = fs::file_size(dir + "/good.h5");
  fs::copy_file(dir + "/good.h5", dir + "/truncated.h5");
  fs::resize_file(dir + "/truncated.h5", size / 2);
  EXPECT_THROW(DatasetReader{dir + "/truncated.h5"}, FormatError);
}

TEST(DatasetBuild, OptionsFromConfig) {
  ConfigNode c = ConfigNode::fromString("conditioning: raw\njoints: [4, 7]\nblock_frames: 90\n");
  DatasetBuildOptions o = DatasetBuildOptions::fromConfig(c);
  EXPECT_EQ(o.conditioning, Conditioning::kRaw);
  EXPECT_EQ(o.joints, (std::vector<int>{4, 7}));
  EXPECT_EQ(o.block_frames, 90);
  EXPECT_THROW(DatasetBuildOptions::fromConfig(ConfigNode::fromString("joints: [30]\n")), ConfigError);
  EXPECT_THROW(DatasetBuildOptions::fromConfig(ConfigNode::fromString("conditioning: video\n")), ConfigError);
  EXPECT_THROW(DatasetBuildOptions::fromConfig(ConfigNode::fromString("blocks: 3\n")), ConfigError);
}
