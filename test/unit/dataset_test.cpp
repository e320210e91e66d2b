// Dataset building: action chunks (seam-aware, masked, estimator failures, smoothing), time-block split,
// statistics, observation histories, HDF5 round trip, format versions, errors.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>

#include <gtest/gtest.h>
#include <hdf5.h>
#include <opencv2/imgproc.hpp>

#include "diffusion_facilitator/core/config/config_node.h"
#include "diffusion_facilitator/core/config/software_version.h"
#include "diffusion_facilitator/core/dataset/action_normalization.h"
#include "diffusion_facilitator/core/dataset/dataset_builder.h"
#include "diffusion_facilitator/core/dataset/facilitator_track.h"
#include "diffusion_facilitator/core/dataset/hdf5_dataset.h"
#include "diffusion_facilitator/core/dataset/time_block_split.h"
#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/observation/image_observation.h"
#include "diffusion_facilitator/core/observation/keypoint_features.h"
#include "diffusion_facilitator/core/observation/observation_spec.h"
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

namespace {
// The facilitator track of a test session's estimator keypoints.
FacilitatorTrack trackOf(const Session& session, const std::vector<int>& joints, FacilitatorTrackOptions o = {}) {
  return facilitatorTrack(
      session.frameCount(), [&](std::int64_t t) -> const PeopleFrame& { return session.keypoints(t); }, joints,
      session.info().image_width, o);
}
}  // namespace

TEST(DatasetChunk, SeamAwareCumulativeAndMasked) {
  const std::string dir = tempDir("chunk");
  test_session::Options so;
  so.frames = 30;
  so.images = false;
  so.missing_left_wrist_frame = 12;
  const Session session = Session::open(test_session::writeSession(dir + "/session", so));
  const std::vector<int> joints{kNose, kRWrist, kLWrist};
  const FacilitatorTrack track = trackOf(session, joints);
  std::vector<float> values;
  std::vector<std::uint8_t> mask;
  const int H = 4;
  ASSERT_GT(chunkTarget(track, 10, H, test_session::kWidth, values, mask), 0);
  ASSERT_EQ(values.size(), 2u * H * 3);
  for (int s = 0; s < H; ++s) {
    // The nose sways across the seam: the displacement is the sway difference, never a frame width.
    const double expect = test_session::facilitatorSway(10 + s + 1) - test_session::facilitatorSway(10);
    EXPECT_NEAR(values[(s * 3 + 0) * 2], expect, 1e-3) << "step " << s;
    EXPECT_EQ(mask[s * 3 + 0], 1);
  }
  // The left wrist is missing at frame 12 = step 1 of the chunk at 10; the other steps stay valid.
  EXPECT_EQ(mask[0 * 3 + 2], 1);
  EXPECT_EQ(mask[1 * 3 + 2], 0);
  EXPECT_EQ(mask[2 * 3 + 2], 1);
  EXPECT_EQ(values[(1 * 3 + 2) * 2], 0.f);
  // From the frame where it is missing, the whole chunk of that joint is invalid.
  chunkTarget(track, 12, H, test_session::kWidth, values, mask);
  for (int s = 0; s < H; ++s) EXPECT_EQ(mask[s * 3 + 2], 0);
  // Past the end of the session: masked.
  chunkTarget(track, 28, H, test_session::kWidth, values, mask);
  EXPECT_EQ(mask[0 * 3 + 0], 1);
  EXPECT_EQ(mask[1 * 3 + 0], 0);
}

TEST(DatasetChunk, EstimatorFailuresAreMaskedAndSmoothingHasNoLag) {
  // A straight track at 1 px per frame with one 100 px spike at frame 10.
  std::vector<PeopleFrame> frames(40);
  for (int t = 0; t < 40; ++t) {
    frames[t].image_width = 480;
    frames[t].image_height = 240;
    Person p;
    p.role = Role::kFacilitator;
    p.keypoints[kNose] = {100.0 + t + (t == 10 ? 100.0 : 0.0), 50.0, 0.9};
    frames[t].people.push_back(p);
  }
  auto frame = [&](std::int64_t t) -> const PeopleFrame& { return frames[static_cast<std::size_t>(t)]; };
  FacilitatorTrackOptions o;
  o.max_step_px = 20.0;
  const FacilitatorTrack masked = facilitatorTrack(40, frame, {kNose}, 480, o);
  EXPECT_EQ(masked.failures, 1);
  EXPECT_EQ(masked.valid[10], 0);
  EXPECT_EQ(masked.valid[11], 1) << "the frame after a spike is compared with the last accepted one";
  o.max_step_px = 0.0;
  EXPECT_EQ(facilitatorTrack(40, frame, {kNose}, 480, o).failures, 0);
  // Smoothing a linear track (spike masked) leaves it where it was: zero lag.
  o.max_step_px = 20.0;
  o.smoothing_sigma_frames = 2.0;
  const FacilitatorTrack smooth = facilitatorTrack(40, frame, {kNose}, 480, o);
  for (int t = 8; t < 30; ++t)
    if (t != 10) {
      EXPECT_NEAR(smooth.x[t], 100.0 + t, 1e-3) << "frame " << t;
    }
  // A jittery track gets smoother.
  for (int t = 0; t < 40; ++t) frames[t].people[0].keypoints[kNose].x = 100.0 + t + (t % 2 ? 1.0 : -1.0);
  const FacilitatorTrack jitter = facilitatorTrack(40, frame, {kNose}, 480, o);
  for (int t = 8; t < 30; ++t) EXPECT_NEAR(jitter.x[t], 100.0 + t, 0.3) << "frame " << t;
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
  ActionStatsAccumulator acc(2);
  const std::vector<float> xs{1.f, 2.f, 4.f, 7.f};
  for (float x : xs) acc.add({x, -x}, {1});
  acc.add({1000.f, 1000.f}, {0});  // invalid: ignored
  const ActionNormalization n = acc.finish();
  EXPECT_NEAR(n.mean[0], 3.5, 1e-6);
  EXPECT_NEAR(n.mean[1], -3.5, 1e-6);
  // sample std of 1, 2, 4, 7: sqrt(21 / 3)
  EXPECT_NEAR(n.std[0], std::sqrt(7.0), 1e-5);
  EXPECT_EQ(n.count[0], 4);
  EXPECT_THROW(acc.add({1.f}, {1}), InputError);
  const ActionNormalization back = ActionNormalization::fromYaml(n.toYaml(), "test");
  EXPECT_EQ(back.mean, n.mean);
  EXPECT_EQ(back.std, n.std);
}

TEST(DatasetBuild, PlottedRoundTripWithHistoryAndChunks) {
  const std::string dir = tempDir("plotted");
  test_session::Options so;
  so.frames = 50;
  so.images = false;
  so.missing_left_wrist_frame = 20;
  const Session session = Session::open(test_session::writeSession(dir + "/session", so));
  DatasetBuildOptions o;
  o.spec.conditioning = Conditioning::kPlotted;
  o.spec.image_size = 32;
  o.spec.history = 2;
  o.spec.history_stride = 2;
  o.spec.horizon = 4;
  o.spec.execute_steps = 2;
  o.block_frames = 10;
  o.seed = 3;
  const std::string path = dir + "/plotted.h5";
  std::int64_t last_progress = 0;
  const DatasetBuildSummary summary = buildDataset(session, path, o, [&](std::int64_t done, std::int64_t total) {
    EXPECT_EQ(total, 50);
    last_progress = done;
  });
  EXPECT_EQ(last_progress, 50);
  EXPECT_EQ(summary.frames, 50);
  EXPECT_FALSE(fs::exists(path + ".tmp"));

  DatasetReader reader(path);
  const DatasetMetadata& m = reader.metadata();
  EXPECT_EQ(m.spec.conditioning, Conditioning::kPlotted);
  EXPECT_EQ(m.spec.horizon, 4);
  EXPECT_EQ(m.spec.frame_width, 480);
  EXPECT_EQ(m.software_version, softwareVersion());
  EXPECT_EQ(m.seed, 3u);
  EXPECT_NE(m.build_config.find("conditioning: plotted"), std::string::npos);
  EXPECT_EQ(static_cast<std::int64_t>(reader.samples(DatasetSplit::kEval).size()), m.eval_count);
  EXPECT_EQ(static_cast<std::int64_t>(reader.samples(DatasetSplit::kTrain).size()), m.train_count);
  EXPECT_EQ(m.train_count, summary.train_samples);
  // A training chunk never reaches into a held-out block.
  const auto& split = reader.frames().split;
  for (std::int64_t t : reader.samples(DatasetSplit::kTrain))
    for (std::int64_t u = t; u <= std::min<std::int64_t>(t + 4, 49); ++u) EXPECT_EQ(split[u], 0) << "sample " << t;

  const std::size_t J = m.spec.joints.size();
  const std::vector<std::int64_t> picked{5, 19, 30};
  for (std::int64_t t : picked)
    ASSERT_NE(std::find(reader.samples(DatasetSplit::kAll).begin(), reader.samples(DatasetSplit::kAll).end(), t),
              reader.samples(DatasetSplit::kAll).end());
  const DatasetBatch b = reader.read(picked);
  const std::size_t image = 32 * 32 * 3;
  ASSERT_EQ(b.images.size(), 3u * 2 * image);
  // Sample 5's history is frames 5 and 3 (unless clamped at its segment's start), drawn by plotPeople.
  const std::vector<std::int64_t> h = reader.historyOf(5);
  ASSERT_EQ(h.size(), 2u);
  EXPECT_EQ(h[0], 5);
  for (std::size_t k = 0; k < 2; ++k) {
    const cv::Mat expected = plotPeople(session.keypoints(h[k]), m.spec.plotOptions());
    EXPECT_EQ(std::memcmp(expected.data, b.images.data() + k * image, image), 0) << "history frame " << k;
  }
  // The chunk is cumulative from the current frame: step s of the nose is sway(t + s + 1) - sway(t).
  for (std::size_t k = 0; k < picked.size(); ++k)
    for (int s = 0; s < 4; ++s) {
      const long long t = picked[k];
      const double expect_dx = test_session::facilitatorSway(t + s + 1) - test_session::facilitatorSway(t);
      EXPECT_NEAR(b.actions[k * 4 * J * 2 + (s * J + 0) * 2], expect_dx, 1e-3) << "frame " << t << " step " << s;
    }
  // The left wrist (column 7) is missing in frame 20: step 0 of the chunk at 19 is masked, step 1 is not.
  EXPECT_EQ(b.action_valid[1 * 4 * J + 0 * J + 7], 0);
  EXPECT_EQ(b.action_valid[1 * 4 * J + 1 * J + 7], 1);

  // Statistics: recomputed from the training samples (right wrist dy, step 2).
  double sum = 0;
  int n = 0;
  const DatasetBatch train = reader.read(reader.samples(DatasetSplit::kTrain));
  const std::size_t e = 2 * J + 4;
  for (std::size_t k = 0; k < train.samples.size(); ++k)
    if (train.action_valid[k * 4 * J + e]) {
      sum += train.actions[k * 4 * J * 2 + e * 2 + 1];
      ++n;
    }
  ASSERT_GT(n, 0);
  EXPECT_NEAR(reader.normalization().mean[e * 2 + 1], sum / n, 1e-3);
  EXPECT_THROW(reader.read({50}), InputError);
}

TEST(DatasetBuild, KeypointsDatasetStoresNoImagesAndGivesTheNodesFeatures) {
  const std::string dir = tempDir("keypoints");
  test_session::Options so;
  so.frames = 40;
  so.images = false;
  const Session session = Session::open(test_session::writeSession(dir + "/session", so));
  DatasetBuildOptions o;
  o.spec.history = 3;
  o.spec.history_stride = 2;
  o.spec.horizon = 5;
  o.spec.execute_steps = 3;
  o.block_frames = 10;
  const std::string path = dir + "/keypoints.h5";
  buildDataset(session, path, o);
  DatasetReader reader(path);
  EXPECT_EQ(reader.spec().conditioning, Conditioning::kKeypoints);
  const DatasetBatch b = reader.read({25});
  EXPECT_TRUE(b.images.empty());
  const int dim = keypointFrameFeatureDim(reader.spec());
  ASSERT_EQ(b.features.size(), static_cast<std::size_t>(3 * dim));
  const std::vector<std::int64_t> h = reader.historyOf(25);
  for (std::size_t k = 0; k < 3; ++k) {
    const std::vector<float> expected = keypointFrameFeatures(session.keypoints(h[k]), reader.spec());
    for (int i = 0; i < dim; ++i)
      ASSERT_NEAR(b.features[k * dim + i], expected[i], 1e-5) << "frame " << h[k] << " feature " << i;
  }
  // A dataset of a held-out session: every sample is held out, none trains.
  o.eval_fraction = 1.0;
  buildDataset(session, dir + "/test.h5", o);
  DatasetReader test(dir + "/test.h5");
  EXPECT_TRUE(test.samples(DatasetSplit::kTrain).empty());
  EXPECT_EQ(test.samples(DatasetSplit::kEval).size(), test.samples(DatasetSplit::kAll).size());
  EXPECT_GT(test.samples(DatasetSplit::kAll).size(), 30u);
  // One block (40 frames in blocks of 50) holds nothing out: refused before anything is written, unless
  // the dataset is declared training-only (eval_fraction 0).
  o.eval_fraction = 0.2;
  o.block_frames = 50;
  try {
    buildDataset(session, dir + "/no_eval.h5", o);
    ADD_FAILURE() << "a dataset with no held-out sample was built";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no sample fell into the evaluation split"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(dir + "/no_eval.h5"));
  EXPECT_FALSE(std::filesystem::exists(dir + "/no_eval.h5.tmp"));
  o.eval_fraction = 0.0;
  buildDataset(session, dir + "/train_only.h5", o);
  EXPECT_TRUE(DatasetReader(dir + "/train_only.h5").samples(DatasetSplit::kEval).empty());
}

TEST(KeypointFeatures, RelativeToTheFacilitatorAndSeamAware) {
  ObservationSpec spec;
  spec.max_people = 3;
  PeopleFrame f;
  f.image_width = 480;
  f.image_height = 240;
  f.people.push_back(test_session::makePerson(0, Role::kFacilitator, 2.0, 120.0));  // at the seam
  f.people.push_back(test_session::makePerson(1, Role::kParticipant, 162.0, 120.0));
  f.people.push_back(test_session::makePerson(2, Role::kParticipant, 322.0, 120.0));
  const std::vector<float> a = keypointFrameFeatures(f, spec);
  ASSERT_EQ(a.size(), 3u * kKeypointFeaturesPerPerson);
  // The whole group turned by 100 px (75 degrees): the features do not change.
  PeopleFrame g = f;
  for (Person& p : g.people)
    for (Keypoint& k : p.keypoints)
      if (k.valid()) k.x = std::fmod(k.x + 100.0, 480.0);
  const std::vector<float> b = keypointFrameFeatures(g, spec);
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_NEAR(a[i], b[i], 1e-4) << "feature " << i;
  // Slot 0 is the facilitator at relative azimuth 0; the nose is 20 px above the neck.
  EXPECT_EQ(a[0], 1.f);
  EXPECT_NEAR(a[1], 0.f, 1e-6);
  EXPECT_NEAR(a[2], 1.f, 1e-6);
  EXPECT_GT(a[4 + 3 * kNose + 1], 0.f);
  EXPECT_NEAR(a[4 + 3 * kNose + 2], 0.9f, 1e-6);
  // Slot 1: the person at -120 degrees (x = 322 is left of the facilitator across the seam), sorted first.
  EXPECT_NEAR(a[kKeypointFeaturesPerPerson + 1], std::sin(-2.0 * M_PI / 3.0), 0.02);
  // No facilitator: slot 0 is empty; a missing keypoint is zeros; no image size is an error.
  f.people[0].role = Role::kParticipant;
  f.people.erase(f.people.begin() + 2);
  const std::vector<float> c = keypointFrameFeatures(f, spec);
  for (int i = 0; i < kKeypointFeaturesPerPerson; ++i) EXPECT_EQ(c[i], 0.f);
  EXPECT_EQ(c[2 * kKeypointFeaturesPerPerson], 1.f);
  f.image_width = 0;
  EXPECT_THROW(keypointFrameFeatures(f, spec), InputError);
}

TEST(DatasetBuild, RawObservationIsTheResizedFrame) {
  const std::string dir = tempDir("raw");
  test_session::Options so;
  so.frames = 12;
  const Session session = Session::open(test_session::writeSession(dir + "/session", so));
  DatasetBuildOptions o;
  o.spec.conditioning = Conditioning::kRaw;
  o.spec.image_size = 64;
  o.spec.history = 1;
  o.spec.horizon = 2;
  o.spec.execute_steps = 1;
  o.block_frames = 4;
  o.compression = 0;
  const std::string path = dir + "/raw.h5";
  buildDataset(session, path, o);
  DatasetReader reader(path);
  EXPECT_EQ(reader.spec().conditioning, Conditioning::kRaw);
  const DatasetBatch b = reader.read({5});
  cv::Mat expected;
  cv::resize(session.image(5), expected, cv::Size(64, 64), 0, 0, cv::INTER_AREA);
  EXPECT_EQ(std::memcmp(expected.data, b.images.data(), 64 * 64 * 3), 0);
}

TEST(DatasetBuild, ErrorsLeaveExistingFilesAlone) {
  const std::string dir = tempDir("errors");
  const std::string path = dir + "/existing.h5";
  { std::ofstream(path) << "precious"; }
  // One frame: no sample.
  test_session::Options so;
  so.frames = 1;
  so.images = false;
  const Session one = Session::open(test_session::writeSession(dir + "/one", so));
  EXPECT_THROW(buildDataset(one, path, DatasetBuildOptions()), InputError);
  // Raw conditioning without frames.
  so.frames = 40;
  const Session no_images = Session::open(test_session::writeSession(dir + "/noimg", so));
  DatasetBuildOptions raw;
  raw.spec.conditioning = Conditioning::kRaw;
  EXPECT_THROW(buildDataset(no_images, path, raw), InputError);
  // Ground truth asked of a session that has none.
  DatasetBuildOptions truth;
  truth.action_source = ActionSource::kGroundTruth;
  EXPECT_THROW(buildDataset(no_images, path, truth), InputError);
  // A session without a facilitator gives no sample.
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
  DatasetBuildOptions small;
  small.block_frames = 10;
  small.spec.horizon = 5;  // a chunk fits in a 10-frame held-out block
  small.spec.execute_steps = 3;
  buildDataset(Session::open(dir + "/noimg"), dir + "/good.h5", small);
  const auto size = fs::file_size(dir + "/good.h5");
  fs::copy_file(dir + "/good.h5", dir + "/truncated.h5");
  fs::resize_file(dir + "/truncated.h5", size / 2);
  EXPECT_THROW(DatasetReader{dir + "/truncated.h5"}, FormatError);

  // A dataset of the previous format (one-frame pairs) is refused, naming both versions.
  fs::copy_file(dir + "/good.h5", dir + "/old.h5");
  {
    const hid_t file = H5Fopen((dir + "/old.h5").c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(file, 0);
    const hid_t attr = H5Aopen(file, "format_version", H5P_DEFAULT);
    const std::int64_t one = 1;
    H5Awrite(attr, H5T_NATIVE_INT64, &one);
    H5Aclose(attr);
    H5Fclose(file);
  }
  try {
    DatasetReader old(dir + "/old.h5");
    ADD_FAILURE() << "a format-1 dataset was read";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("format version 1, but this software reads version 3"), std::string::npos)
        << e.what();
  }
}

TEST(DatasetBuild, SeveralSessionsKeepTheirOwnSplitsAndNoSampleCrossesBetweenThem) {
  const std::string dir = tempDir("sessions");
  test_session::Options so;
  so.images = false;
  so.frames = 40;
  const Session a = Session::open(test_session::writeSession(dir + "/a", so));
  so.frames = 30;
  so.missing_left_wrist_frame = 3;  // b differs from a's first frames
  const Session b = Session::open(test_session::writeSession(dir + "/b", so));
  DatasetBuildOptions o;
  o.spec.history = 3;
  o.spec.history_stride = 2;
  o.spec.horizon = 5;
  o.spec.execute_steps = 3;
  o.block_frames = 10;
  o.seed = 4;
  std::int64_t last_progress = 0;
  const DatasetBuildSummary summary =
      buildDataset({&a, &b}, dir + "/both.h5", o, [&](std::int64_t done, std::int64_t total) {
        EXPECT_EQ(total, 70);
        last_progress = done;
      });
  EXPECT_EQ(summary.frames, 70);
  EXPECT_EQ(last_progress, 70);
  buildDataset(a, dir + "/a.h5", o);
  DatasetBuildOptions b_alone = o;
  b_alone.seed = o.seed + 1;  // the second session's split seed
  buildDataset(b, dir + "/b.h5", b_alone);
  const DatasetReader both(dir + "/both.h5"), ra(dir + "/a.h5"), rb(dir + "/b.h5");

  EXPECT_EQ(both.metadata().session_name, "a + b");
  ASSERT_EQ(both.metadata().session_folders.size(), 2u);
  EXPECT_EQ(fs::path(both.metadata().session_folders[1]).filename(), "b");
  EXPECT_EQ(ra.metadata().session_folders.size(), 1u);
  const DatasetFrames& fr = both.frames();
  for (std::int64_t t = 0; t < 70; ++t) {
    const auto at = static_cast<std::size_t>(t);
    EXPECT_EQ(fr.session[at], t < 40 ? 0 : 1) << "frame " << t;
    // Each session splits as it would alone, and its blocks are numbered on from the previous session's.
    const std::uint8_t alone = t < 40 ? ra.frames().split[at] : rb.frames().split[at - 40];
    EXPECT_EQ(fr.split[at], alone) << "frame " << t;
    EXPECT_EQ(fr.block[at], t < 40 ? t / 10 : 4 + (t - 40) / 10) << "frame " << t;
  }
  // The samples are the two sessions' own: the last frames of the first session are samples with the steps
  // past its end masked, as at the end of a recording, and its very last frame (no next frame) is none.
  std::vector<std::int64_t> expected = ra.samples(DatasetSplit::kAll);
  for (std::int64_t t : rb.samples(DatasetSplit::kAll)) expected.push_back(t + 40);
  EXPECT_EQ(both.samples(DatasetSplit::kAll), expected);
  EXPECT_EQ(
      both.metadata().train_count + both.metadata().eval_count,
      ra.metadata().train_count + ra.metadata().eval_count + rb.metadata().train_count + rb.metadata().eval_count);
  // Histories stop at the session's first frame; chunks are the session's own.
  for (std::int64_t f : both.historyOf(42)) EXPECT_GE(f, 40);
  EXPECT_EQ(both.historyOf(40), (std::vector<std::int64_t>{40, 40, 40}));
  const DatasetBatch from_both = both.read({43});
  const DatasetBatch from_b = rb.read({3});
  EXPECT_EQ(from_both.actions, from_b.actions);
  EXPECT_EQ(from_both.action_valid, from_b.action_valid);
  EXPECT_EQ(from_both.features, from_b.features);
  const DatasetBatch end_of_a = both.read({37});
  const DatasetBatch end_alone = ra.read({37});
  EXPECT_EQ(end_of_a.actions, end_alone.actions);
  EXPECT_EQ(end_of_a.action_valid, end_alone.action_valid);
  EXPECT_EQ(std::count(end_of_a.action_valid.begin(), end_of_a.action_valid.end(), 1),
            2 * static_cast<long>(o.spec.joints.size()));  // steps to frames 38 and 39 only

  // Another camera (here another frame rate) is refused before anything is written.
  {
    const std::string yaml = dir + "/b/session.yaml";
    std::ifstream in(yaml);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const std::size_t at = text.find("fps:");
    ASSERT_NE(at, std::string::npos) << text;
    text.replace(at, text.find('\n', at) - at, "fps: 15");
    std::ofstream(yaml) << text;
  }
  const Session slower = Session::open(dir + "/b");
  try {
    buildDataset({&a, &slower}, dir + "/mixed.h5", o);
    ADD_FAILURE() << "sessions of two frame rates made one dataset";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("one dataset holds sessions of one camera"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir + "/mixed.h5"));
  EXPECT_THROW(buildDataset(std::vector<const Session*>{}, dir + "/none.h5", o), InputError);
}

TEST(DatasetBuild, OptionsFromConfig) {
  ConfigNode c = ConfigNode::fromString(
      "conditioning: raw\njoints: [4, 7]\nblock_frames: 90\nhorizon: 16\nhistory: 3\naction_source: smoothed\n");
  DatasetBuildOptions o = DatasetBuildOptions::fromConfig(c);
  EXPECT_EQ(o.spec.conditioning, Conditioning::kRaw);
  EXPECT_EQ(o.spec.joints, (std::vector<int>{4, 7}));
  EXPECT_EQ(o.spec.horizon, 16);
  EXPECT_EQ(o.spec.history, 3);
  EXPECT_EQ(o.action_source, ActionSource::kSmoothed);
  EXPECT_EQ(o.block_frames, 90);
  EXPECT_THROW(DatasetBuildOptions::fromConfig(ConfigNode::fromString("joints: [30]\n")), ConfigError);
  EXPECT_THROW(DatasetBuildOptions::fromConfig(ConfigNode::fromString("conditioning: video\n")), ConfigError);
  EXPECT_THROW(DatasetBuildOptions::fromConfig(ConfigNode::fromString("blocks: 3\n")), ConfigError);
  EXPECT_THROW(DatasetBuildOptions::fromConfig(ConfigNode::fromString("horizon: 4\nexecute_steps: 8\n")), ConfigError);
  EXPECT_THROW(DatasetBuildOptions::fromConfig(ConfigNode::fromString("skip_missing_facilitator: true\n")),
               ConfigError);
}

TEST(ObservationSpec, MismatchNamesTheFieldAndYamlRoundTrips) {
  ObservationSpec a;
  ObservationSpec b = a;
  EXPECT_NO_THROW(a.requireSame(b, "checkpoint c", "dataset d"));
  b.execute_steps = 4;  // how a chunk is used, not what the network saw
  EXPECT_NO_THROW(a.requireSame(b, "checkpoint c", "dataset d"));
  auto message = [&](const ObservationSpec& other) {
    try {
      a.requireSame(other, "checkpoint c", "dataset d");
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  b = a;
  b.horizon = 16;
  EXPECT_NE(message(b).find("horizon 30, but dataset d: horizon 16"), std::string::npos) << message(b);
  b = a;
  b.history = 3;
  EXPECT_NE(message(b).find("history"), std::string::npos);
  b = a;
  b.conditioning = Conditioning::kPlotted;
  EXPECT_NE(message(b).find("conditioning keypoints"), std::string::npos);
  b = a;
  b.frame_width = 3840;
  EXPECT_NE(message(b).find("frame size"), std::string::npos);
  b = a;
  b.joints = {4};
  EXPECT_NE(message(b).find("joints"), std::string::npos);
  // The image size matters to image conditionings only.
  b = a;
  b.image_size = 128;
  EXPECT_NO_THROW(a.requireSame(b, "c", "d"));
  ObservationSpec img = a;
  img.conditioning = Conditioning::kRaw;
  ObservationSpec img2 = img;
  img2.image_size = 128;
  EXPECT_THROW(img.requireSame(img2, "c", "d"), ConfigError);

  const ObservationSpec back = ObservationSpec::fromYaml(a.toYaml(), "test");
  EXPECT_NO_THROW(back.requireSame(a, "back", "a"));
  EXPECT_EQ(back.execute_steps, a.execute_steps);
  YAML::Node broken = a.toYaml();
  broken.remove("horizon");
  EXPECT_THROW(ObservationSpec::fromYaml(broken, "test"), FormatError);
}
