// Trainer, checkpoints and the policy on a small synthetic session: the loss falls, checkpoints resume to
// the same result as an uninterrupted run, and wrong or damaged checkpoints give typed errors.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <unistd.h>

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "diffusion_facilitator/core/config/config_node.h"
#include "diffusion_facilitator/core/dataset/dataset_builder.h"
#include "diffusion_facilitator/core/dataset/hdf5_dataset.h"
#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/learning/policy/diffusion_policy.h"
#include "diffusion_facilitator/core/learning/training/batch_tensors.h"
#include "diffusion_facilitator/core/learning/training/checkpoint.h"
#include "diffusion_facilitator/core/learning/training/trainer.h"
#include "diffusion_facilitator/core/policy/closed_loop_rollout.h"
#include "diffusion_facilitator/core/session/session.h"
#include "learning_test_session.h"

using namespace diffusion_facilitator;
namespace fs = std::filesystem;

namespace {
const bool kSingleThreaded = [] {
  torch::set_num_threads(1);  // tiny models; see learning_model_test.cpp
  return true;
}();

const char* kTinyModel =
    "kind: diffusion\nencoder_stem_channels: 4\nencoder_channels: [8, 8]\nembed_dim: 32\n"
    "token_dim: 16\nblocks: 2\nheads: 2\nattention_dim: 32\nfeedforward_dim: 32\n";

struct Fixture {
  std::string dir;
  std::string session;
  std::string dataset;
};

// Built once for the whole file: a 120-frame session and its 32x32 plotted dataset (history 2, horizon 4).
const Fixture& fixture() {
  static const Fixture f = [] {
    Fixture x;
    // One folder per process: ctest runs each case as its own process, possibly in parallel.
    x.dir = (fs::temp_directory_path() / ("df_learning_training_test_" + std::to_string(::getpid()))).string();
    fs::remove_all(x.dir);
    fs::create_directories(x.dir);
    test_session::Options so;
    so.frames = 120;
    so.images = false;
    x.session = test_session::writeSession(x.dir + "/session", so);
    DatasetBuildOptions o;
    o.spec.conditioning = Conditioning::kPlotted;
    o.spec.image_size = 32;
    o.spec.horizon = 4;
    o.spec.execute_steps = 2;
    o.block_frames = 20;
    x.dataset = x.dir + "/plotted.h5";
    buildDataset(Session::open(x.session), x.dataset, o);
    return x;
  }();
  return f;
}

TrainerOptions quickOptions(int epochs) {
  TrainerOptions o;
  o.epochs = epochs;
  o.batch_size = 16;
  o.learning_rate = 2e-3;
  o.seed = 11;
  o.progress_interval_s = 1000.0;
  return o;
}

PolicyNetworkConfig tinyModel() { return PolicyNetworkConfig::fromConfig(ConfigNode::fromString(kTinyModel)); }

// The observation a node would give at frame t of the fixture session.
PolicyObservation observationAt(const Session& session, std::int64_t t) {
  PolicyObservation obs;
  for (std::int64_t f : {t, std::max<std::int64_t>(0, t - 3)}) obs.frames.push_back({cv::Mat(), session.keypoints(f)});
  return obs;
}

TrainingResult train(const std::string& folder, int epochs, bool resume, PolicyKind kind = PolicyKind::kDiffusion,
                     int epochs_this_run = 0) {
  const DatasetReader reader(fixture().dataset);
  PolicyNetworkConfig model = tinyModel();
  model.kind = kind;
  TrainerOptions options = quickOptions(epochs);
  options.epochs_this_run = epochs_this_run;
  Trainer trainer(reader, model, options, folder, "model:\n  kind: test\n");
  std::ostringstream log;
  return trainer.run(resume, &log);
}
}  // namespace

TEST(LearningTraining, CosineScheduleByHand) {
  EXPECT_DOUBLE_EQ(cosineLearningRate(1e-4, 0, 100), 1e-4);
  EXPECT_NEAR(cosineLearningRate(1e-4, 50, 100), 0.5e-4, 1e-15);
  EXPECT_NEAR(cosineLearningRate(1e-4, 25, 100), 1e-4 * (1 + std::cos(M_PI / 4)) / 2, 1e-15);
}

TEST(LearningTraining, LossFallsAndCheckpointResumesIdentically) {
  const std::string a = fixture().dir + "/run_a";
  const std::string b = fixture().dir + "/run_b";
  fs::remove_all(a);
  fs::remove_all(b);
  const TrainingResult full = train(a, 8, false);
  ASSERT_EQ(full.epoch_losses.size(), 8u);
  // The noise-prediction loss of 96-d chunks has a high floor (most of each chunk's noise cannot be told
  // from its signal at small t); 48 steps take it from about 1.14 to 1.01. That the observation is used is
  // tested on a learnable session (learning_policy_learns_test.cpp).
  EXPECT_LT(full.epoch_losses.back(), 0.95 * full.epoch_losses.front())
      << "loss did not fall: " << full.epoch_losses.front() << " -> " << full.epoch_losses.back();
  const CheckpointInfo info = readCheckpointInfo(a);
  EXPECT_EQ(info.epochs_done, 8);
  EXPECT_EQ(info.spec.conditioning, Conditioning::kPlotted);
  EXPECT_EQ(info.spec.joints, defaultFacilitatorJoints());
  EXPECT_EQ(info.spec.horizon, 4);
  EXPECT_GT(info.training_seconds, 0.0);
  EXPECT_NE(info.resolved_config.find("kind: test"), std::string::npos);
  EXPECT_TRUE(fs::exists(fs::path(a) / info.weights_file));
  EXPECT_TRUE(fs::exists(fs::path(a) / info.optimizer_file));
  // Only the latest epoch's files remain.
  int pt_files = 0;
  for (const auto& e : fs::directory_iterator(a)) pt_files += e.path().extension() == ".pt";
  EXPECT_EQ(pt_files, 2);

  // Interrupted after 3 epochs, resumed to 8: the same losses as the uninterrupted run.
  train(b, 8, false, PolicyKind::kDiffusion, 3);
  EXPECT_THROW(train(b, 8, false), ConfigError);  // no silent overwrite
  EXPECT_EQ(readCheckpointInfo(b).epochs_done, 3);
  const TrainingResult resumed = train(b, 8, true);
  ASSERT_EQ(resumed.epoch_losses.size(), 8u);
  for (std::size_t e = 0; e < 8; ++e) EXPECT_NEAR(resumed.epoch_losses[e], full.epoch_losses[e], 1e-5) << "epoch " << e;
  EXPECT_EQ(resumed.steps, full.steps);
}

TEST(LearningTraining, PolicyLoadsPredictsAndRejectsWrongCheckpoints) {
  const std::string folder = fixture().dir + "/policy";
  fs::remove_all(folder);
  train(folder, 2, false);
  const Session session = Session::open(fixture().session);
  const PolicyObservation obs = observationAt(session, 10);

  PolicyLoadOptions options;
  options.seed = 5;
  auto p1 = DiffusionPolicy::load(folder, options);
  auto p2 = loadFacilitatorPolicy(folder, options);
  EXPECT_EQ(p1->conditioning(), Conditioning::kPlotted);
  EXPECT_EQ(p1->kindName(), "diffusion");
  const PolicyPrediction a = p1->predict(obs);
  const PolicyPrediction b = p2->predict(obs);
  ASSERT_EQ(a.dx.rows(), 4);  // the dataset's horizon
  ASSERT_EQ(a.dx.cols(), static_cast<Eigen::Index>(defaultFacilitatorJoints().size()));
  EXPECT_TRUE(a.dx.allFinite());
  EXPECT_TRUE(a.dx.isApprox(b.dx) && a.dy.isApprox(b.dy)) << "same checkpoint and seed, different outputs";
  EXPECT_EQ(a.joints, defaultFacilitatorJoints());
  // A plotted policy needs a frame, and a sized people frame.
  EXPECT_THROW(p1->predict(PolicyObservation{}), InputError);
  PolicyObservation unsized = obs;
  unsized.frames[0].people.image_width = 0;
  EXPECT_THROW(p1->predict(unsized), InputError);
  // K samples in one batch: as many chunks, not all the same.
  const std::vector<PolicyPrediction> k = p1->predictSamples(obs, 5);
  ASSERT_EQ(k.size(), 5u);
  EXPECT_FALSE(k[0].dx.isApprox(k[1].dx));
  EXPECT_EQ(p1->networkCallsPerDecision(), 58);

  PolicyLoadOptions raw;
  raw.expected_conditioning = Conditioning::kRaw;
  EXPECT_THROW(DiffusionPolicy::load(folder, raw), ConfigError);
  PolicyLoadOptions joints;
  joints.expected_spec = DatasetReader(fixture().dataset).spec();
  EXPECT_NO_THROW(DiffusionPolicy::load(folder, joints));
  joints.expected_spec->joints = {4, 7};
  EXPECT_THROW(DiffusionPolicy::load(folder, joints), ConfigError);
  // The same trained network, sampled by DDIM with 5 steps: 5 + M calls.
  PolicyLoadOptions ddim;
  ddim.sampler = "ddim";
  ddim.ddim_steps = 5;
  ddim.extra_steps = 0;
  auto fast = DiffusionPolicy::load(folder, ddim);
  EXPECT_EQ(fast->networkCallsPerDecision(), 5);
  EXPECT_TRUE(fast->predict(obs).dx.allFinite());
  EXPECT_THROW(DiffusionPolicy::load(fixture().dir + "/nowhere"), FormatError);
  PolicyLoadOptions cuda;
  cuda.device = "cuda";
  if (!torch::cuda::is_available()) {
    EXPECT_THROW(DiffusionPolicy::load(folder, cuda), ConfigError);
  }

  // Damaged copies: truncated weights, garbage weights of the right size, a corrupt manifest.
  const CheckpointInfo info = readCheckpointInfo(folder);
  auto copyOf = [&](const std::string& name) {
    const std::string c = fixture().dir + "/" + name;
    fs::remove_all(c);
    fs::copy(folder, c);
    return c;
  };
  const std::string truncated = copyOf("truncated");
  fs::resize_file(fs::path(truncated) / info.weights_file, info.weights_bytes / 2);
  EXPECT_THROW(DiffusionPolicy::load(truncated), FormatError);
  const std::string garbage = copyOf("garbage");
  {
    std::ofstream f(fs::path(garbage) / info.weights_file, std::ios::binary | std::ios::trunc);
    f << std::string(info.weights_bytes, 'x');
  }
  EXPECT_THROW(DiffusionPolicy::load(garbage), FormatError);
  const std::string manifest = copyOf("manifest");
  {
    std::ofstream f(fs::path(manifest) / "checkpoint.yaml", std::ios::trunc);
    f << "format: diffusion_facilitator_checkpoint\nformat_version: 2\nobservation_spec: [";
  }
  EXPECT_THROW(DiffusionPolicy::load(manifest), FormatError);
  // A checkpoint of the previous format (one-frame actions) is refused with both versions named.
  const std::string old = copyOf("old_version");
  {
    std::ifstream in(fs::path(folder) / "checkpoint.yaml");
    std::stringstream text;
    text << in.rdbuf();
    std::string yaml = text.str();
    yaml.replace(yaml.find("format_version: 2"), 17, "format_version: 1");
    std::ofstream(fs::path(old) / "checkpoint.yaml", std::ios::trunc) << yaml;
  }
  try {
    DiffusionPolicy::load(old);
    ADD_FAILURE() << "an old checkpoint was loaded";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("version 1, but this software reads version 2"), std::string::npos) << e.what();
  }
  // The original is untouched by all of this.
  EXPECT_NO_THROW(DiffusionPolicy::load(folder));
}

TEST(LearningTraining, CheckpointCarriesTheRestPoseThatClosesTheLoop) {
  const std::string folder = fixture().dir + "/closed_loop";
  fs::remove_all(folder);
  train(folder, 1, false);
  // The training facilitator's typical pose relative to their seat (across the seam in this session).
  const RestPose rest = checkpointRestPose(folder);
  ASSERT_TRUE(rest.has(kNeck) && rest.has(kRWrist) && rest.has(kMidHip));
  EXPECT_NEAR(rest.azimuth[kNeck], 0.0, 0.02);
  EXPECT_NEAR(rest.azimuth[kLWrist], 14.0 * 2.0 * M_PI / test_session::kWidth, 0.02);
  const DatasetReader reader(fixture().dataset);
  const DatasetFrames& frames = reader.frames();
  EXPECT_EQ(rest.frames, std::count(frames.split.begin(), frames.split.end(), 0));  // the training frames only

  // The trained policy closes the loop over the session's participants; the human at the seat is dropped.
  const Session session = Session::open(fixture().session);
  auto policy = DiffusionPolicy::load(folder);
  ClosedLoopOptions options;
  options.seat_azimuth = -M_PI;
  ClosedLoopRollout rollout(*policy, rest, options);
  int decisions = 0;
  for (std::int64_t t = 0; t < 12; ++t) {
    const ClosedLoopStep step = rollout.step(session.keypoints(t));
    EXPECT_EQ(step.dropped, 1) << t;
    ASSERT_EQ(step.observation.people.size(), 6u);
    EXPECT_TRUE(step.remaining.dx.allFinite() && step.remaining.dy.allFinite());
    for (const Keypoint& k : step.facilitator.keypoints)
      if (k.valid()) {
        EXPECT_TRUE(std::isfinite(k.x) && std::isfinite(k.y) && k.x >= 0 && k.x < test_session::kWidth);
      }
    decisions += step.decided ? 1 : 0;
  }
  EXPECT_EQ(decisions, 6);  // execute_steps 2 of the fixture's spec

  // A checkpoint made before rest poses were stored still loads, but cannot drive a robot: it says so.
  const std::string old = fixture().dir + "/no_rest_pose";
  fs::remove_all(old);
  fs::copy(folder, old);
  {
    YAML::Node manifest = YAML::LoadFile(old + "/checkpoint.yaml");
    manifest.remove("rest_pose");
    std::ofstream(old + "/checkpoint.yaml", std::ios::trunc) << YAML::Dump(manifest) << "\n";
  }
  EXPECT_NO_THROW(DiffusionPolicy::load(old));
  try {
    checkpointRestPose(old);
    ADD_FAILURE() << "a checkpoint without a rest pose gave one";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(old), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("retrain"), std::string::npos) << e.what();
  }
}

TEST(LearningTraining, MseBaselineTrainsThroughTheSamePath) {
  const std::string folder = fixture().dir + "/mse";
  fs::remove_all(folder);
  const TrainingResult r = train(folder, 3, false, PolicyKind::kMse);
  EXPECT_LT(r.epoch_losses.back(), r.epoch_losses.front());
  auto p = DiffusionPolicy::load(folder);
  EXPECT_EQ(p->kindName(), "mse");
  EXPECT_EQ(p->networkCallsPerDecision(), 1);
  EXPECT_TRUE(p->predict(observationAt(Session::open(fixture().session), 3)).dy.allFinite());
}

TEST(LearningTraining, TooSmallDatasetIsAnError) {
  const std::string dir = fixture().dir + "/small";
  test_session::Options so;
  so.frames = 2;  // one sample, which lands in training, so the training split has 1 sample
  so.images = false;
  const std::string s = test_session::writeSession(dir, so);
  DatasetBuildOptions o;
  o.spec.conditioning = Conditioning::kPlotted;
  o.spec.image_size = 32;
  buildDataset(Session::open(s), dir + "/one.h5", o);
  const DatasetReader reader(dir + "/one.h5");
  Trainer trainer(reader, tinyModel(), quickOptions(1), dir + "/ckpt", "");
  EXPECT_THROW(trainer.run(false, nullptr), InputError);
  EXPECT_FALSE(hasCheckpoint(dir + "/ckpt"));
}
