// Trainer, checkpoints and the policy on a small synthetic session: the loss falls, checkpoints resume to
// the same result as an uninterrupted run, and wrong or damaged checkpoints give typed errors.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <regex>
#include <sstream>

#include <unistd.h>

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "diffusion_facilitator/core/config/config_node.h"
#include "diffusion_facilitator/core/dataset/dataset_builder.h"
#include "diffusion_facilitator/core/dataset/hdf5_dataset.h"
#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/policy/closed_loop_rollout.h"
#include "diffusion_facilitator/core/pose/sha256.h"
#include "diffusion_facilitator/core/session/session.h"
#include "diffusion_facilitator/learning/policy/diffusion_policy.h"
#include "diffusion_facilitator/learning/training/batch_tensors.h"
#include "diffusion_facilitator/learning/training/best_epoch.h"
#include "diffusion_facilitator/learning/training/checkpoint.h"
#include "diffusion_facilitator/learning/training/trainer.h"
#include "diffusion_facilitator/learning/training/validation_loss.h"
#include "diffusion_facilitator/learning/training/weight_average.h"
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

// The fixture session as a keypoints dataset (built once).
std::string keypointsDataset() {
  const std::string dataset = fixture().dir + "/keypoints.h5";
  if (!fs::exists(dataset)) {
    DatasetBuildOptions o;
    o.spec.horizon = 4;
    o.spec.execute_steps = 2;
    o.block_frames = 20;
    buildDataset(Session::open(fixture().session), dataset, o);
  }
  return dataset;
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

TrainingResult trainOn(const std::string& dataset, const std::string& folder, int epochs, bool resume,
                       PolicyKind kind = PolicyKind::kDiffusion, int epochs_this_run = 0) {
  const DatasetReader reader(dataset);
  PolicyNetworkConfig model = tinyModel();
  model.kind = kind;
  TrainerOptions options = quickOptions(epochs);
  options.epochs_this_run = epochs_this_run;
  Trainer trainer(reader, model, options, folder, "model:\n  kind: test\n");
  std::ostringstream log;
  return trainer.run(resume, &log);
}

TrainingResult train(const std::string& folder, int epochs, bool resume, PolicyKind kind = PolicyKind::kDiffusion,
                     int epochs_this_run = 0) {
  return trainOn(fixture().dataset, folder, epochs, resume, kind, epochs_this_run);
}

std::string readAll(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

std::vector<std::string> listing(const std::string& folder) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(folder)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}
}  // namespace

TEST(LearningTraining, CosineScheduleByHand) {
  EXPECT_DOUBLE_EQ(cosineLearningRate(1e-4, 0, 100), 1e-4);
  EXPECT_NEAR(cosineLearningRate(1e-4, 50, 100), 0.5e-4, 1e-15);
  EXPECT_NEAR(cosineLearningRate(1e-4, 25, 100), 1e-4 * (1 + std::cos(M_PI / 4)) / 2, 1e-15);
}

TEST(LearningTraining, GradientClippingChangesTheStepsOnlyWhenOn) {
  // training.max_grad_norm: read from the configuration, off by default. With a bound far below every
  // gradient's norm, Adam's steps shrink (the gradient meets its epsilon), so the same seed trains another
  // network; off, two runs are identical.
  EXPECT_EQ(TrainerOptions::fromConfig(ConfigNode::fromString("{}")).max_grad_norm, 0.0);
  EXPECT_EQ(TrainerOptions::fromConfig(ConfigNode::fromString("max_grad_norm: 1.5\n")).max_grad_norm, 1.5);
  EXPECT_THROW(TrainerOptions::fromConfig(ConfigNode::fromString("max_grad_norm: -1\n")), ConfigError);
  const DatasetReader reader(fixture().dataset);
  auto run = [&](const std::string& name, double max_grad_norm) {
    const std::string folder = fixture().dir + "/" + name;
    fs::remove_all(folder);
    TrainerOptions options = quickOptions(2);
    options.max_grad_norm = max_grad_norm;
    return Trainer(reader, tinyModel(), options, folder, "").run(false, nullptr).epoch_losses;
  };
  const std::vector<double> off = run("clip_off", 0.0);
  EXPECT_EQ(run("clip_off_again", 0.0), off);
  const std::vector<double> clipped = run("clip_tiny", 1e-12);
  ASSERT_EQ(clipped.size(), off.size());
  EXPECT_NE(clipped.back(), off.back());
}

TEST(LearningTraining, OversamplingTheMovingRowsLengthensEachEpochByTheirRepeats) {
  // training.oversample_moving_*: off by default; on, a quarter of the rows listed 3 times makes each epoch
  // half as long again, the progress says so, and a resumed run draws the same epochs as an uninterrupted one.
  const TrainerOptions defaults = TrainerOptions::fromConfig(ConfigNode::fromString("{}"));
  EXPECT_EQ(defaults.oversample_moving_fraction, 0.0);
  EXPECT_THROW(TrainerOptions::fromConfig(ConfigNode::fromString("oversample_moving_fraction: 2\n")), ConfigError);
  EXPECT_THROW(TrainerOptions::fromConfig(ConfigNode::fromString("oversample_moving_repeats: 0\n")), ConfigError);
  const DatasetReader reader(fixture().dataset);
  const std::size_t rows = reader.samples(DatasetSplit::kTrain).size();
  const std::size_t listed = rows + 2 * ((rows + 3) / 4);
  const std::int64_t steps = static_cast<std::int64_t>(listed / 16 + (listed % 16 >= 2 ? 1 : 0));
  auto run = [&](const std::string& name, int epochs_this_run, bool resume, std::ostream* log) {
    const std::string folder = fixture().dir + "/" + name;
    if (!resume) fs::remove_all(folder);
    TrainerOptions options = quickOptions(3);
    options.oversample_moving_fraction = 0.25;
    options.oversample_moving_repeats = 3;
    options.epochs_this_run = epochs_this_run;
    return Trainer(reader, tinyModel(), options, folder, "").run(resume, log);
  };
  std::ostringstream log;
  const TrainingResult full = run("oversampled", 0, false, &log);
  EXPECT_EQ(full.steps, 3 * steps);
  EXPECT_NE(log.str().find("oversampling " + std::to_string((rows + 3) / 4) + " of " + std::to_string(rows)),
            std::string::npos)
      << log.str();
  run("oversampled_resumed", 1, false, nullptr);
  EXPECT_EQ(run("oversampled_resumed", 0, true, nullptr).epoch_losses, full.epoch_losses);
}

// True when every parameter and buffer of the two networks is bitwise equal.
bool sameWeights(const PolicyNetwork& a, const PolicyNetwork& b) {
  const auto pa = a->named_parameters();
  const auto pb = b->named_parameters();
  const auto ba = a->named_buffers();
  const auto bb = b->named_buffers();
  if (pa.size() != pb.size() || ba.size() != bb.size()) return false;
  for (const auto& p : pa)
    if (!pb.find(p.key()) || !torch::equal(p.value(), *pb.find(p.key()))) return false;
  for (const auto& q : ba)
    if (!bb.find(q.key()) || !torch::equal(q.value(), *bb.find(q.key()))) return false;
  return true;
}

TEST(LearningTraining, WeightAverageByHand) {
  EXPECT_EQ(averageDecay(0, 0.999), 0.0);                  // the first update makes the average the network
  EXPECT_DOUBLE_EQ(averageDecay(15, 0.999), 1.0 - 0.125);  // 1 - 16^-0.75
  EXPECT_EQ(averageDecay(100000000, 0.999), 0.999);
  EXPECT_EQ(TrainerOptions::fromConfig(ConfigNode::fromString("{}")).ema_decay, 0.0);
  EXPECT_THROW(TrainerOptions::fromConfig(ConfigNode::fromString("ema_decay: 1\n")), ConfigError);

  PolicyNetworkConfig model = tinyModel();
  model.configureFor(DatasetReader(fixture().dataset).metadata().spec);
  torch::manual_seed(1);
  PolicyNetwork average(model);
  torch::manual_seed(2);
  PolicyNetwork network(model);
  {
    torch::NoGradGuard no_grad;
    for (auto& b : network->buffers()) b.add_(1);  // buffers that differ, to see them copied
  }
  PolicyNetwork before(model);
  copyWeights(before, average);
  ASSERT_TRUE(sameWeights(before, average));
  updateAverage(average, network, 0.25);
  const auto was = before->named_parameters();
  const auto now = network->named_parameters();
  for (const auto& p : average->named_parameters()) {
    const torch::Tensor expected = 0.25 * *was.find(p.key()) + 0.75 * *now.find(p.key());
    EXPECT_TRUE(torch::allclose(p.value(), expected, 1e-6, 1e-7)) << p.key();
  }
  const auto buffers = network->named_buffers();
  for (const auto& b : average->named_buffers())
    EXPECT_TRUE(torch::equal(b.value(), *buffers.find(b.key()))) << b.key();
}

TEST(LearningTraining, WeightAverageIsTheCheckpointsWeightsAndResumesIdentically) {
  const DatasetReader reader(fixture().dataset);
  auto run = [&](const std::string& name, double ema_decay, int epochs_this_run, bool resume) {
    const std::string folder = fixture().dir + "/" + name;
    if (!resume) fs::remove_all(folder);
    TrainerOptions options = quickOptions(4);
    options.ema_decay = ema_decay;
    options.epochs_this_run = epochs_this_run;
    Trainer(reader, tinyModel(), options, folder, "").run(resume, nullptr);
    return folder;
  };
  const std::string plain = run("ema_off", 0.0, 0, false);
  const std::string averaged = run("ema_on", 0.9, 0, false);
  const std::string resumed = run("ema_resumed", 0.9, 2, false);
  run("ema_resumed", 0.9, 0, true);

  const CheckpointInfo info = readCheckpointInfo(averaged);
  EXPECT_EQ(info.training_weights_file, "training_e0004.pt");
  EXPECT_EQ(listing(averaged),
            (std::vector<std::string>{"checkpoint.yaml", "model_e0004.pt", "optimizer_e0004.pt", "training_e0004.pt"}));
  EXPECT_TRUE(readCheckpointInfo(plain).training_weights_file.empty());
  auto load = [&](const std::string& folder, bool training) {
    PolicyNetwork network(info.model);
    if (training)
      loadTrainingWeights(folder, readCheckpointInfo(folder), network);
    else
      loadCheckpointWeights(folder, readCheckpointInfo(folder), network);
    return network;
  };
  // The average leaves the optimisation as it was: its training weights are those of the run without it.
  EXPECT_TRUE(sameWeights(load(averaged, true), load(plain, false)));
  EXPECT_FALSE(sameWeights(load(averaged, false), load(averaged, true)));
  // Interrupted after 2 epochs and resumed: the same average and the same training weights.
  EXPECT_TRUE(sameWeights(load(resumed, false), load(averaged, false)));
  EXPECT_TRUE(sameWeights(load(resumed, true), load(averaged, true)));
  // A damaged training-weights file is named, not loaded.
  {
    std::fstream f(fs::path(averaged) / info.training_weights_file, std::ios::in | std::ios::out | std::ios::binary);
    f.seekg(100);
    const char byte = static_cast<char>(f.get());
    f.seekp(100);
    f.put(static_cast<char>(~byte));
  }
  PolicyNetwork network(info.model);
  try {
    loadTrainingWeights(averaged, info, network);
    ADD_FAILURE() << "a corrupt training-weights file loaded";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("training_e0004.pt"), std::string::npos) << e.what();
  }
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
  // Four flipped bytes in the middle of the weights, size unchanged: the manifest's sha256 catches them.
  EXPECT_EQ(info.weights_sha256, sha256FileHex((fs::path(folder) / info.weights_file).string()));
  EXPECT_EQ(info.optimizer_sha256, sha256FileHex((fs::path(folder) / info.optimizer_file).string()));
  const std::string flipped = copyOf("flipped");
  {
    const fs::path w = fs::path(flipped) / info.weights_file;
    std::string bytes = readAll(w);
    for (std::size_t i = bytes.size() / 2; i < bytes.size() / 2 + 4; ++i) bytes[i] = static_cast<char>(~bytes[i]);
    std::ofstream(w, std::ios::binary | std::ios::trunc) << bytes;
    ASSERT_EQ(fs::file_size(w), info.weights_bytes);
  }
  try {
    DiffusionPolicy::load(flipped);
    ADD_FAILURE() << "weights with flipped bytes were loaded";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find((fs::path(flipped) / info.weights_file).string()), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("corrupt"), std::string::npos) << e.what();
  }
  // A manifest written before checksums were recorded still loads (size check only).
  const std::string unchecked = copyOf("no_sha256");
  {
    YAML::Node m = YAML::LoadFile(unchecked + "/checkpoint.yaml");
    m["files"].remove("weights_sha256");
    m["files"].remove("optimizer_sha256");
    std::ofstream(unchecked + "/checkpoint.yaml", std::ios::trunc) << YAML::Dump(m) << "\n";
  }
  EXPECT_TRUE(readCheckpointInfo(unchecked).weights_sha256.empty());
  EXPECT_NO_THROW(DiffusionPolicy::load(unchecked));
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
    EXPECT_NE(std::string(e.what()).find("version 1, but this software reads version 2"), std::string::npos)
        << e.what();
  }
  // An edited model section (attention_dim doubled, still divisible by heads) makes other shapes than the
  // stored weights: a FormatError naming the parameter, not a libtorch assertion at the first prediction.
  const std::string edited = copyOf("edited_attention_dim");
  {
    std::string yaml = readAll(fs::path(edited) / "checkpoint.yaml");
    const std::regex attention("attention_dim: ([0-9]+)");
    std::smatch m;
    ASSERT_TRUE(std::regex_search(yaml, m, attention));
    yaml = std::regex_replace(yaml, attention, "attention_dim: " + std::to_string(2 * std::stoi(m[1].str())));
    std::ofstream(fs::path(edited) / "checkpoint.yaml", std::ios::trunc) << yaml;
  }
  try {
    DiffusionPolicy::load(edited);
    ADD_FAILURE() << "weights of other sizes were loaded";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("do not fit the model settings"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("checkpoint.yaml"), std::string::npos) << e.what();
  }
  // The original is untouched by all of this.
  EXPECT_NO_THROW(DiffusionPolicy::load(folder));
}

namespace {
// The checkpoint in `folder` on the libtorch and the Eigen path with one seed: the same noise, so the same
// samples up to float rounding, at frames `frames` of the fixture session.
void expectBothInferencePathsAgree(const std::string& folder, const std::vector<int>& frames,
                                   double guidance_scale = -1.0) {
  const Session session = Session::open(fixture().session);
  PolicyLoadOptions options;
  options.seed = 3;
  options.guidance_scale = guidance_scale;
  options.inference = "libtorch";
  auto torch_policy = DiffusionPolicy::load(folder, options);
  EXPECT_EQ(torch_policy->inferenceName(), "libtorch");
  options.inference = "eigen";
  auto eigen_policy = DiffusionPolicy::load(folder, options);
  for (int t : frames) {
    const std::vector<PolicyPrediction> a = torch_policy->predictSamples(observationAt(session, t), 3);
    const std::vector<PolicyPrediction> b = eigen_policy->predictSamples(observationAt(session, t), 3);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t k = 0; k < a.size(); ++k) {
      EXPECT_LT((a[k].dx - b[k].dx).cwiseAbs().maxCoeff(), 1e-3) << "frame " << t << " sample " << k;
      EXPECT_LT((a[k].dy - b[k].dy).cwiseAbs().maxCoeff(), 1e-3) << "frame " << t << " sample " << k;
    }
  }
}

// One epoch of the tiny model, changed by `adjust`, into a fresh `folder`.
void trainTinyModel(const std::string& folder, const std::function<void(PolicyNetworkConfig&)>& adjust) {
  fs::remove_all(folder);
  const DatasetReader reader(fixture().dataset);
  PolicyNetworkConfig model = tinyModel();
  adjust(model);
  Trainer trainer(reader, model, quickOptions(1), folder, "model:\n  kind: test\n");
  std::ostringstream log;
  trainer.run(false, &log);
}
}  // namespace

TEST(LearningTraining, EigenAndLibtorchInferenceGiveTheSameActions) {
  // The same checkpoint and seed on both paths give the same chunk, and "auto" picks the Eigen path on the CPU.
  const std::string folder = fixture().dir + "/inference";
  fs::remove_all(folder);
  train(folder, 1, false);
  expectBothInferencePathsAgree(folder, {10, 20});
  PolicyLoadOptions options;
  options.inference = "auto";
  EXPECT_EQ(DiffusionPolicy::load(folder, options)->inferenceName(), "eigen");
  options.inference = "fast";
  EXPECT_THROW(DiffusionPolicy::load(folder, options), ConfigError);
}

TEST(LearningTraining, GuidanceScaleIsChosenAtLoadForACheckpointTrainedForIt) {
  // A network trained with model.condition_dropout knows the null observation, so a caller (rollout_policy
  // --guidance-scale, policy_node ~guidance_scale) guides it at any w without editing checkpoint.yaml.
  const auto trainWithDropout = [](const std::string& folder, double dropout) {
    trainTinyModel(folder, [&](PolicyNetworkConfig& model) { model.condition_dropout = dropout; });
  };
  const std::string folder = fixture().dir + "/guidance";
  trainWithDropout(folder, 0.2);
  const PolicyObservation obs = observationAt(Session::open(fixture().session), 10);
  const auto firstChunk = [&](double w) {
    PolicyLoadOptions options;
    options.seed = 3;
    options.guidance_scale = w;
    return DiffusionPolicy::load(folder, options)->predict(obs);
  };
  PolicyLoadOptions guided;
  guided.guidance_scale = 3.0;
  EXPECT_EQ(DiffusionPolicy::load(folder)->networkCallsPerDecision(), 58);  // the checkpoint's w = 1
  const auto policy = DiffusionPolicy::load(folder, guided);
  EXPECT_EQ(policy->networkCallsPerDecision(), 116);
  EXPECT_NE(policy->description().find("guidance w = 3"), std::string::npos) << policy->description();
  // w = 1 is the checkpoint's own model; w = 3 samples another chunk from the same noise.
  const PolicyPrediction kept = firstChunk(-1.0), one = firstChunk(1.0), three = firstChunk(3.0);
  EXPECT_TRUE(one.dx.isApprox(kept.dx) && one.dy.isApprox(kept.dy));
  EXPECT_TRUE(three.dx.allFinite() && three.dy.allFinite());
  EXPECT_GT((three.dx - kept.dx).cwiseAbs().maxCoeff(), 1e-4);
  expectBothInferencePathsAgree(folder, {10, 40}, 3.0);

  guided.guidance_scale = 101.0;
  EXPECT_THROW(DiffusionPolicy::load(folder, guided), ConfigError);
  // Without the dropout the null observation's noise was never learned: guiding it is refused, naming the
  // checkpoint; w = 1 still loads.
  const std::string plain = fixture().dir + "/unguidable";
  trainWithDropout(plain, 0.0);
  guided.guidance_scale = 3.0;
  try {
    DiffusionPolicy::load(plain, guided);
    ADD_FAILURE() << "guidance on a checkpoint trained without condition_dropout was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(plain), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("condition_dropout"), std::string::npos) << e.what();
  }
  guided.guidance_scale = 1.0;
  EXPECT_NO_THROW(DiffusionPolicy::load(plain, guided));
}

TEST(LearningTraining, MeanScaleIsChosenAtLoadForACheckpointWithAMean) {
  // rollout_policy --mean-scale and policy_node ~mean_scale shrink a trained mean without retraining: the
  // same noise gives the residual plus the factor times the mean, on both inference paths.
  const auto trainWithMean = [](const std::string& folder, bool mean) {
    trainTinyModel(folder, [&](PolicyNetworkConfig& model) { model.mean_residual = mean; });
  };
  const std::string folder = fixture().dir + "/mean_scale";
  trainWithMean(folder, true);
  const PolicyObservation obs = observationAt(Session::open(fixture().session), 10);
  const auto firstChunk = [&](double scale) {
    PolicyLoadOptions options;
    options.seed = 3;
    options.mean_scale = scale;
    return DiffusionPolicy::load(folder, options)->predict(obs);
  };
  const PolicyPrediction kept = firstChunk(-1.0), one = firstChunk(1.0), half = firstChunk(0.5), none = firstChunk(0.0);
  EXPECT_TRUE(one.dx.isApprox(kept.dx) && one.dy.isApprox(kept.dy));
  // Linear in the factor: half way between the residual alone and the model as trained (pixels, float).
  EXPECT_LT((half.dx - 0.5 * (none.dx + one.dx)).cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_LT((half.dy - 0.5 * (none.dy + one.dy)).cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_GT((none.dx - one.dx).cwiseAbs().maxCoeff(), 1e-4);
  PolicyLoadOptions scaled;
  scaled.mean_scale = 0.5;
  EXPECT_NE(DiffusionPolicy::load(folder, scaled)->description().find("mean x 0.5"), std::string::npos);
  scaled.mean_scale = 1.5;
  EXPECT_THROW(DiffusionPolicy::load(folder, scaled), ConfigError);
  // A checkpoint without a mean has nothing to scale: refused, naming it; 1 still loads.
  const std::string plain = fixture().dir + "/no_mean";
  trainWithMean(plain, false);
  scaled.mean_scale = 0.5;
  try {
    DiffusionPolicy::load(plain, scaled);
    ADD_FAILURE() << "mean_scale on a checkpoint without a mean was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(plain), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("mean_residual"), std::string::npos) << e.what();
  }
  scaled.mean_scale = 1.0;
  EXPECT_NO_THROW(DiffusionPolicy::load(plain, scaled));
}

TEST(LearningTraining, AsinhActionTransformShowsTheNetworkTheCompandedChunkAndInvertsIt) {
  // model.action_transform asinh: the network trains on asinh of the standardised chunk, and a policy's
  // samples are turned back by sinh, so a 10-std reach is asinh(10) = 3.0 (inside clip_sample 3) and the
  // pixels come back exactly.
  const DatasetReader reader(fixture().dataset);
  const ObservationSpec spec = reader.spec();
  const BatchNormalizer plain(reader.normalization(), spec);
  const BatchNormalizer companded(reader.normalization(), spec, ActionTransform::kAsinh);
  const std::string unknown = std::string(kTinyModel) + "action_transform: log\n";
  EXPECT_THROW(PolicyNetworkConfig::fromConfig(ConfigNode::fromString(unknown)), ConfigError);
  std::vector<std::int64_t> rows(20);
  for (std::size_t i = 0; i < rows.size(); ++i) rows[i] = static_cast<std::int64_t>(3 * i);
  const DatasetBatch batch = reader.read(rows);
  const BatchTensors z = plain.toTensors(batch, torch::kCPU), y = companded.toTensors(batch, torch::kCPU);
  EXPECT_TRUE(torch::allclose(y.actions, torch::asinh(z.actions), 1e-5, 1e-6));
  EXPECT_TRUE(torch::equal(y.mask, z.mask));
  EXPECT_GT(z.actions.abs().max().item<float>(), y.actions.abs().max().item<float>());
  const torch::Tensor pixels = plain.denormalize(z.actions);
  EXPECT_TRUE(torch::allclose(companded.denormalize(y.actions), pixels, 1e-4, 1e-3));
  // A sampled 3 (clip_sample's bound) is sinh(3) = 10.02 std of every entry in pixels, where the plain
  // normaliser gives 3 std.
  const torch::Tensor zero = torch::zeros({1, spec.actionDim()}), one = torch::ones({1, spec.actionDim()});
  const torch::Tensor std_px = plain.denormalize(one) - plain.denormalize(zero);
  const torch::Tensor at_three = (companded.denormalize(3 * one) - plain.denormalize(zero)) / std_px;
  EXPECT_NEAR(at_three.min().item<float>(), 10.018f, 1e-2);
  EXPECT_NEAR(at_three.max().item<float>(), 10.018f, 1e-2);

  // Trained with it, stored in the checkpoint, used at load time.
  const std::string folder = fixture().dir + "/asinh";
  fs::remove_all(folder);
  PolicyNetworkConfig model = tinyModel();
  model.action_transform = ActionTransform::kAsinh;
  Trainer trainer(reader, model, quickOptions(1), folder, "model:\n  kind: test\n");
  std::ostringstream log;
  trainer.run(false, &log);
  EXPECT_EQ(readCheckpointInfo(folder).model.action_transform, ActionTransform::kAsinh);
  const PolicyPrediction p =
      DiffusionPolicy::load(folder)->predict(observationAt(Session::open(fixture().session), 10));
  EXPECT_TRUE(p.dx.allFinite() && p.dy.allFinite());
  // A checkpoint written before the setting existed reads as none.
  EXPECT_EQ(PolicyNetworkConfig::fromConfig(ConfigNode::fromString(kTinyModel)).action_transform,
            ActionTransform::kNone);
}

TEST(LearningTraining, NonFiniteWeightsGiveAnErrorNotANonFiniteAction) {
  // Weights that are NaN but intact on disk (the manifest's sha256 matches: a training run that diverged
  // and was saved, or a bad conversion) pass every file check; the prediction itself must refuse to hand
  // a NaN to a robot.
  const std::string folder = fixture().dir + "/nan_weights";
  fs::remove_all(folder);
  train(folder, 1, false);
  CheckpointInfo info = readCheckpointInfo(folder);
  PolicyNetwork network(info.model);
  loadCheckpointWeights(folder, info, network);
  {
    torch::NoGradGuard no_grad;
    for (auto& p : network->parameters()) p.fill_(std::numeric_limits<float>::quiet_NaN());
  }
  writeCheckpoint(folder, info, network, nullptr);
  auto policy = DiffusionPolicy::load(folder);  // the files are intact
  const Session session = Session::open(fixture().session);
  try {
    policy->predict(observationAt(session, 10));
    ADD_FAILURE() << "a NaN action was returned";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("non-finite action"), std::string::npos) << e.what();
  }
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

TEST(LearningTraining, KeypointInputsAreStandardisedWithTheTrainingSplitsStatistics) {
  // model.keypoint_inputs standardized_motion: the trainer sets the network's input statistics from the
  // training rows (the newest frame's features and the motion to the older one); they travel in the
  // checkpoint, and the Eigen path is given the standardised features as the libtorch path is.
  const DatasetReader reader(keypointsDataset());
  const std::string folder = fixture().dir + "/standardized";
  fs::remove_all(folder);
  PolicyNetworkConfig model = tinyModel();
  model.keypoint_inputs = "standardized_motion";
  Trainer(reader, model, quickOptions(1), folder, "model:\n  kind: test\n").run(false, nullptr);

  // The statistics by hand, over the training rows only.
  const std::vector<std::int64_t> rows = reader.samples(DatasetSplit::kTrain);
  const DatasetBatch batch = reader.read(rows);
  const auto n = static_cast<int64_t>(rows.size());
  const torch::Tensor f = torch::tensor(batch.features).reshape({n, 2, -1}).to(torch::kDouble);
  const torch::Tensor motion = torch::cat({f.select(1, 0), f.select(1, 0) - f.select(1, 1)}, 1);
  const torch::Tensor mean = motion.mean(0);
  torch::Tensor spread = motion.std(0, /*unbiased=*/false);
  spread = torch::where(spread < 1e-6, torch::ones_like(spread), spread);

  const CheckpointInfo info = readCheckpointInfo(folder);
  EXPECT_EQ(info.model.keypoint_inputs, "standardized_motion");
  PolicyNetworkConfig loaded_config = info.model;
  loaded_config.configureFor(info.spec);
  PolicyNetwork network(loaded_config);
  loadCheckpointWeights(folder, info, network, nullptr);
  torch::Tensor stored_mean, stored_std;
  for (const auto& b : network->named_buffers()) {
    if (b.key() == "input_mean") stored_mean = b.value();
    if (b.key() == "input_std") stored_std = b.value();
  }
  ASSERT_TRUE(stored_mean.defined() && stored_std.defined());
  EXPECT_TRUE(torch::allclose(stored_mean.to(torch::kDouble), mean, 1e-4, 1e-5));
  EXPECT_TRUE(torch::allclose(stored_std.to(torch::kDouble), spread, 1e-4, 1e-5));
  // Empty person slots never change: centred, not divided by zero.
  EXPECT_GT((stored_std == 1.0).sum().item<int64_t>(), 0);

  expectBothInferencePathsAgree(folder, {30});
}

TEST(LearningTraining, TheFacilitatorAugmentationsTrainOnKeypointsAndAreErrorsForImageConditionings) {
  // training.own_motion_dropout hides the facilitator's motion in the keypoint features and
  // training.facilitator_lag_share shows it late; an image conditioning has no facilitator slot to change, so
  // either is refused before anything is written.
  const DatasetReader plotted(fixture().dataset), keypoints(keypointsDataset());
  for (const char* key : {"own_motion_dropout", "facilitator_lag_share"}) {
    SCOPED_TRACE(key);
    TrainerOptions options = quickOptions(1);
    (std::string(key) == "own_motion_dropout" ? options.own_motion_dropout : options.facilitator_lag_share) = 0.5;
    options.facilitator_max_lag_frames = 3;
    const std::string images = fixture().dir + "/augmented_plotted";
    fs::remove_all(images);
    EXPECT_THROW(Trainer(plotted, tinyModel(), options, images, "").run(false, nullptr), ConfigError);
    EXPECT_FALSE(hasCheckpoint(images));
    const std::string folder = fixture().dir + "/augmented";
    fs::remove_all(folder);
    const TrainingResult r = Trainer(keypoints, tinyModel(), options, folder, "").run(false, nullptr);
    EXPECT_EQ(r.epochs_done, 1);
    EXPECT_TRUE(std::isfinite(r.epoch_losses.back()));
  }
  const TrainerOptions read = TrainerOptions::fromConfig(
      ConfigNode::fromString("own_motion_dropout: 0.3\nfacilitator_lag_share: 0.4\nfacilitator_max_lag_frames: 12"));
  EXPECT_EQ(read.own_motion_dropout, 0.3);
  EXPECT_EQ(read.facilitator_lag_share, 0.4);
  EXPECT_EQ(read.facilitator_max_lag_frames, 12);
  EXPECT_THROW(TrainerOptions::fromConfig(ConfigNode::fromString("own_motion_dropout: 2")), ConfigError);
  EXPECT_THROW(TrainerOptions::fromConfig(ConfigNode::fromString("facilitator_max_lag_frames: 0")), ConfigError);
}

TEST(LearningTraining, TheMeanLearnsOnTheLaggedRowsOnlyWhenAskedAndNeedsTheLagAndTheMean) {
  // training.mean_loss_rows lagged: the mean head's loss counts the rows the lag drew late. Without the lag or
  // without a mean head there is nothing to keep it to, so it is refused before anything is written.
  const DatasetReader keypoints(keypointsDataset());
  PolicyNetworkConfig with_mean = tinyModel();
  with_mean.mean_residual = true;
  TrainerOptions options = quickOptions(1);
  options.mean_loss_rows = "lagged";
  const std::string refused = fixture().dir + "/mean_lagged_refused";
  fs::remove_all(refused);
  EXPECT_THROW(Trainer(keypoints, with_mean, options, refused, "").run(false, nullptr), ConfigError);
  options.facilitator_lag_share = 0.5;
  options.facilitator_max_lag_frames = 3;
  EXPECT_THROW(Trainer(keypoints, tinyModel(), options, refused, "").run(false, nullptr), ConfigError);
  EXPECT_FALSE(hasCheckpoint(refused));
  const std::string folder = fixture().dir + "/mean_lagged";
  fs::remove_all(folder);
  const TrainingResult r = Trainer(keypoints, with_mean, options, folder, "").run(false, nullptr);
  EXPECT_EQ(r.epochs_done, 1);
  EXPECT_TRUE(std::isfinite(r.epoch_losses.back()));
  // With a lag share so small that no row is drawn late, lagged leaves the mean head as initialised (Adam
  // moves no weight whose gradient is 0), while all trains it.
  options.facilitator_lag_share = 1e-12;
  auto meanHeadAfterTraining = [&](const std::string& rows) {
    options.mean_loss_rows = rows;
    const std::string trained = fixture().dir + "/mean_rows_" + rows;
    fs::remove_all(trained);
    Trainer(keypoints, with_mean, options, trained, "").run(false, nullptr);
    const CheckpointInfo info = readCheckpointInfo(trained);
    PolicyNetwork network(info.model);
    loadCheckpointWeights(trained, info, network);
    return std::make_pair(network, info.model);
  };
  auto sameMeanHead = [](const PolicyNetwork& a, const PolicyNetwork& b) {
    const auto pa = a->meanHead()->parameters(), pb = b->meanHead()->parameters();
    for (std::size_t i = 0; i < pa.size(); ++i)
      if (!torch::equal(pa[i], pb[i])) return false;
    return true;
  };
  const auto [untouched, model] = meanHeadAfterTraining("lagged");
  torch::manual_seed(options.seed);  // the trainer's initialisation
  const PolicyNetwork initial(model);
  EXPECT_TRUE(sameMeanHead(untouched, initial));
  EXPECT_FALSE(sameMeanHead(meanHeadAfterTraining("all").first, initial));
  EXPECT_EQ(TrainerOptions::fromConfig(ConfigNode::fromString("mean_loss_rows: lagged")).mean_loss_rows, "lagged");
  EXPECT_EQ(TrainerOptions::fromConfig(ConfigNode::fromString("epochs: 2")).mean_loss_rows, "all");
  EXPECT_THROW(TrainerOptions::fromConfig(ConfigNode::fromString("mean_loss_rows: moving")), ConfigError);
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
  o.eval_fraction = 0.0;  // training-only: one block holds nothing out
  buildDataset(Session::open(s), dir + "/one.h5", o);
  const DatasetReader reader(dir + "/one.h5");
  Trainer trainer(reader, tinyModel(), quickOptions(1), dir + "/ckpt", "");
  EXPECT_THROW(trainer.run(false, nullptr), InputError);
  EXPECT_FALSE(hasCheckpoint(dir + "/ckpt"));
}

TEST(LearningTraining, FailedSaveLeavesThePreviousCheckpointResumable) {
  const std::string folder = fixture().dir + "/failed_save";
  fs::remove_all(folder);
  train(folder, 2, false, PolicyKind::kDiffusion, 1);
  const std::string manifest_before = readAll(fs::path(folder) / "checkpoint.yaml");
  // Make the next save fail: an unwritable folder, or (root ignores permissions) a directory where the
  // optimiser's temporary file would go, so the weights are saved and renamed but the optimiser state is not.
  const bool root = ::geteuid() == 0;
  const fs::path blocker = fs::path(folder) / "optimizer_e0002.pt.tmp";
  if (root) {
    fs::create_directory(blocker);
  } else {
    fs::permissions(folder, fs::perms::owner_read | fs::perms::owner_exec | fs::perms::group_read |
                                fs::perms::group_exec | fs::perms::others_read | fs::perms::others_exec);
  }
  try {
    train(folder, 2, true);
    ADD_FAILURE() << "a failed save went unnoticed";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find(folder), std::string::npos) << e.what();
  }
  if (root) {
    fs::remove(blocker);
  } else {
    fs::permissions(folder, fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec |
                                fs::perms::others_read | fs::perms::others_exec);
  }
  for (const std::string& name : listing(folder))
    EXPECT_NE(fs::path(name).extension(), ".tmp") << name << " left behind";
  EXPECT_FALSE(fs::exists(fs::path(folder) / "model_e0002.pt")) << "this epoch's renamed weights left behind";
  EXPECT_EQ(readAll(fs::path(folder) / "checkpoint.yaml"), manifest_before);
  EXPECT_EQ(readCheckpointInfo(folder).epochs_done, 1);
  EXPECT_NO_THROW(DiffusionPolicy::load(folder));

  // Leftovers of a save killed midway (not named by the manifest) neither break the resume nor survive it.
  std::ofstream(fs::path(folder) / "model_e0002.pt") << "partial";
  std::ofstream(fs::path(folder) / "optimizer_e0002.pt.tmp") << "partial";
  std::ofstream(fs::path(folder) / "model_e0007.pt") << "stale";
  const TrainingResult resumed = train(folder, 2, true);
  EXPECT_EQ(resumed.epochs_done, 2);
  const CheckpointInfo info = readCheckpointInfo(folder);
  EXPECT_EQ(info.epochs_done, 2);
  EXPECT_EQ(listing(folder), (std::vector<std::string>{"checkpoint.yaml", "model_e0002.pt", "optimizer_e0002.pt"}));
  EXPECT_NO_THROW(DiffusionPolicy::load(folder));
}

TEST(LearningTraining, ADivergingRunStopsAndKeepsTheLastGoodCheckpoint) {
  const std::string folder = fixture().dir + "/diverged";
  fs::remove_all(folder);
  train(folder, 3, false, PolicyKind::kDiffusion, 1);
  const std::string manifest_before = readAll(fs::path(folder) / "checkpoint.yaml");
  // The next epoch at the largest learning rate allowed: Adam moves every weight by about 1 a step, and
  // the loss leaves its best far behind (or stops being finite: either way the run must stop unsaved).
  const DatasetReader reader(fixture().dataset);
  TrainerOptions options = quickOptions(3);
  options.learning_rate = 1.0;
  Trainer trainer(reader, tinyModel(), options, folder, "model:\n  kind: test\n");
  std::ostringstream log;
  try {
    trainer.run(true, &log);
    ADD_FAILURE() << "a diverging run went on";
  } catch (const InputError& e) {
    const std::string what = e.what();
    std::printf("[ stopped  ] %s\n", what.c_str());
    EXPECT_TRUE(what.find("diverged") != std::string::npos || what.find("loss became") != std::string::npos) << what;
  }
  EXPECT_EQ(readAll(fs::path(folder) / "checkpoint.yaml"), manifest_before);
  EXPECT_EQ(readCheckpointInfo(folder).epochs_done, 1);
  EXPECT_NO_THROW(DiffusionPolicy::load(folder));
}

TEST(LearningTraining, ResumeOnAnotherDatasetIsRefusedAndChangesNothing) {
  const std::string folder = fixture().dir + "/other_dataset";
  fs::remove_all(folder);
  train(folder, 3, false, PolicyKind::kDiffusion, 1);
  const CheckpointInfo info = readCheckpointInfo(folder);
  const DatasetReader reader(fixture().dataset);
  const DatasetMetadata& meta = reader.metadata();
  EXPECT_EQ(info.dataset_session, meta.session_name);
  EXPECT_EQ(info.dataset_seed, meta.seed);
  EXPECT_EQ(info.dataset_frames, meta.frames);
  const std::string manifest = readAll(fs::path(folder) / "checkpoint.yaml");
  const std::vector<std::string> files = listing(folder);

  // Another session, built with the same options.
  const std::string dir = fixture().dir + "/other";
  test_session::Options so;
  so.frames = 100;
  so.images = false;
  const std::string s = test_session::writeSession(dir + "/session", so);
  DatasetBuildOptions o;
  o.spec.conditioning = Conditioning::kPlotted;
  o.spec.image_size = 32;
  o.spec.horizon = 4;
  o.spec.execute_steps = 2;
  o.block_frames = 20;
  const std::string other = dir + "/plotted.h5";
  buildDataset(Session::open(s), other, o);
  try {
    trainOn(other, folder, 3, true);
    ADD_FAILURE() << "resumed on another dataset";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(other), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(info.dataset), std::string::npos) << e.what();
  }
  EXPECT_EQ(readAll(fs::path(folder) / "checkpoint.yaml"), manifest);
  EXPECT_EQ(listing(folder), files);

  // Statistics and spec alike but another session (here: the manifest says so): refused by the identity check.
  const std::string renamed = fixture().dir + "/other_session_name";
  fs::remove_all(renamed);
  fs::copy(folder, renamed);
  {
    YAML::Node m = YAML::LoadFile(renamed + "/checkpoint.yaml");
    m["training"]["dataset_session"] = "another_session";
    std::ofstream(renamed + "/checkpoint.yaml", std::ios::trunc) << YAML::Dump(m) << "\n";
  }
  const std::string renamed_manifest = readAll(fs::path(renamed) / "checkpoint.yaml");
  try {
    train(renamed, 3, true);
    ADD_FAILURE() << "resumed on a dataset of another session";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("another_session"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(fixture().dataset), std::string::npos) << e.what();
  }
  EXPECT_EQ(readAll(fs::path(renamed) / "checkpoint.yaml"), renamed_manifest);

  // A checkpoint made before the identity was recorded resumes (the check is skipped), and records it.
  const std::string old = fixture().dir + "/no_dataset_identity";
  fs::remove_all(old);
  fs::copy(folder, old);
  {
    YAML::Node m = YAML::LoadFile(old + "/checkpoint.yaml");
    for (const char* key : {"dataset_session", "dataset_seed", "dataset_frames"}) m["training"].remove(key);
    std::ofstream(old + "/checkpoint.yaml", std::ios::trunc) << YAML::Dump(m) << "\n";
  }
  EXPECT_EQ(readCheckpointInfo(old).dataset_frames, 0);
  EXPECT_EQ(train(old, 2, true).epochs_done, 2);
  EXPECT_EQ(readCheckpointInfo(old).dataset_frames, meta.frames);

  // The right dataset still resumes.
  EXPECT_EQ(train(folder, 3, true).epochs_done, 3);
}

TEST(LearningTraining, TheLossProbeScoresEveryEpochOnHeldOutAndTrainingRowsAndLeavesTheTrainingAlone) {
  // training.validation_rows: after every epoch the loss on held-out rows and on as many training rows, kept
  // in the checkpoint. The probe draws its noise afresh from a fixed seed and the trainer seeds every epoch,
  // so the same run with and without the probe trains the same weights.
  EXPECT_EQ(TrainerOptions::fromConfig(ConfigNode::fromString("{}")).validation_rows, 512);
  EXPECT_EQ(TrainerOptions::fromConfig(ConfigNode::fromString("validation_rows: 0\n")).validation_rows, 0);
  EXPECT_THROW(TrainerOptions::fromConfig(ConfigNode::fromString("validation_rows: -1\n")), ConfigError);
  const DatasetReader keypoints(keypointsDataset());
  PolicyNetworkConfig with_mean = tinyModel();
  with_mean.mean_residual = true;
  auto run = [&](const std::string& name, std::int64_t rows, const DatasetReader* held_out = nullptr) {
    const std::string folder = fixture().dir + "/" + name;
    fs::remove_all(folder);
    TrainerOptions options = quickOptions(2);
    options.validation_rows = rows;
    options.facilitator_lag_share = 0.5;
    options.facilitator_max_lag_frames = 3;
    return Trainer(keypoints, with_mean, options, folder, "", held_out).run(false, nullptr);
  };
  const TrainingResult off = run("probe_off", 0), on = run("probe_on", 8);
  EXPECT_TRUE(off.validation.empty());
  EXPECT_EQ(on.epoch_losses, off.epoch_losses);
  ASSERT_EQ(on.validation.size(), 2u);
  for (int k = 0; k < 2; ++k) {
    const EpochValidation& v = on.validation[static_cast<std::size_t>(k)];
    EXPECT_EQ(v.epoch, k + 1);
    for (double x : {v.held_out, v.held_out_mean_head, v.training, v.training_mean_head}) {
      EXPECT_TRUE(std::isfinite(x));
      EXPECT_GT(x, 0.0);
    }
    EXPECT_GT(v.held_out, v.held_out_mean_head);  // the total holds the diffusion's term as well
  }
  EXPECT_NE(on.validation[0].held_out, on.validation[1].held_out);  // the network changed, the draws did not
  const CheckpointInfo saved = readCheckpointInfo(fixture().dir + "/probe_on");
  ASSERT_EQ(saved.validation.size(), 2u);
  EXPECT_NEAR(saved.validation[1].held_out, on.validation[1].held_out, 1e-6 * on.validation[1].held_out);
  EXPECT_NEAR(saved.validation[1].training_mean_head, on.validation[1].training_mean_head,
              1e-6 * on.validation[1].training_mean_head);
  // A held-out dataset of other sessions replaces the eval split; one with another observation spec is
  // refused before anything is written.
  const TrainingResult other = run("probe_other", 8, &keypoints);
  ASSERT_EQ(other.validation.size(), 2u);
  EXPECT_EQ(other.epoch_losses, off.epoch_losses);
  EXPECT_NE(other.validation[1].held_out, on.validation[1].held_out);
  const DatasetReader plotted(fixture().dataset);
  EXPECT_THROW(run("probe_refused", 8, &plotted), ConfigError);
  EXPECT_FALSE(hasCheckpoint(fixture().dir + "/probe_refused"));
}

TEST(LearningTraining, TheLossProbeRepeatsItsDrawsAndSplitsTheLossIntoItsTerms) {
  const DatasetReader keypoints(keypointsDataset());
  PolicyNetworkConfig model = tinyModel();
  model.mean_residual = true;
  model.configureFor(keypoints.spec());
  torch::manual_seed(3);
  PolicyNetwork network(model);
  const BatchNormalizer normalizer(keypoints.normalization(), keypoints.spec());
  const torch::Device cpu(torch::kCPU);
  const std::vector<std::int64_t> rows = keypoints.samples(DatasetSplit::kEval);
  ASSERT_GE(rows.size(), 8u);
  const LossProbe probe(keypoints, rows, 8, ProbeLag{}, false, 5);
  EXPECT_EQ(probe.rows(), 8u);
  const LossParts a = probe.measure(network, normalizer, 3, cpu), b = probe.measure(network, normalizer, 3, cpu);
  EXPECT_EQ(a.chunk, b.chunk);
  EXPECT_EQ(a.mean_head, b.mean_head);
  EXPECT_GT(a.mean_head, 0.0);
  EXPECT_EQ(a.auxiliary, 0.0);
  EXPECT_DOUBLE_EQ(a.total(), a.chunk + a.mean_head);
  // One batch of all eight rows: the terms are loss()'s, which returns their sum.
  const LossProbe whole(keypoints, rows, 8, ProbeLag{}, false, 5);
  const LossParts one = whole.measure(network, normalizer, 8, cpu);
  torch::manual_seed(5);
  LossParts parts;
  const BatchTensors t = normalizer.toTensors(
      keypoints.read(
          std::vector<std::int64_t>({rows[0], rows[rows.size() / 8], rows[2 * rows.size() / 8],
                                     rows[3 * rows.size() / 8], rows[4 * rows.size() / 8], rows[5 * rows.size() / 8],
                                     rows[6 * rows.size() / 8], rows[7 * rows.size() / 8]})),
      cpu);
  torch::NoGradGuard no_grad;
  const double total = network->loss(t.observation, t.actions, t.mask, {}, {}, {}, &parts).item<double>();
  EXPECT_NEAR(parts.total(), total, 1e-6 * total);
  EXPECT_NEAR(one.chunk, parts.chunk, 1e-6 * parts.chunk);
  EXPECT_NEAR(one.mean_head, parts.mean_head, 1e-6 * parts.mean_head);
  // The lag as training draws it changes what is scored.
  const LossParts lagged =
      LossProbe(keypoints, rows, 8, ProbeLag{1.0, 3, false}, false, 5).measure(network, normalizer, 8, cpu);
  EXPECT_NE(lagged.mean_head, one.mean_head);
  EXPECT_THROW(LossProbe(keypoints, {}, 8, ProbeLag{}, false, 5), InputError);
  EXPECT_THROW(LossProbe(keypoints, rows, 0, ProbeLag{}, false, 5), InputError);
}

namespace {

bool inMeanHead(const std::string& name) { return name.rfind("mean_head.", 0) == 0; }

// Whether a and b hold the same parameters and buffers among those `which` accepts.
bool sameWeightsWhere(const PolicyNetwork& a, const PolicyNetwork& b,
                      const std::function<bool(const std::string&)>& which) {
  const auto pb = b->named_parameters();
  const auto bb = b->named_buffers();
  bool any = false;
  for (const auto& p : a->named_parameters())
    if (which(p.key())) {
      any = true;
      if (!pb.find(p.key()) || !torch::equal(p.value(), *pb.find(p.key()))) return false;
    }
  for (const auto& q : a->named_buffers())
    if (which(q.key()) && (!bb.find(q.key()) || !torch::equal(q.value(), *bb.find(q.key())))) return false;
  return any;
}

// The tiny model with a mean head on its own encoder of the keypoints (model.mean_input features).
PolicyNetworkConfig tinyModelWithOwnMean() {
  PolicyNetworkConfig model = tinyModel();
  model.mean_residual = true;
  model.mean_input = "features";
  return model;
}

}  // namespace

TEST(LearningTraining, BestEpochWeightsTakeThePartTheirProbeImproved) {
  EXPECT_EQ(TrainerOptions::fromConfig(ConfigNode::fromString("{}")).best_epoch, "none");
  EXPECT_EQ(TrainerOptions::fromConfig(ConfigNode::fromString("best_epoch: mean_head\n")).best_epoch, "mean_head");
  EXPECT_THROW(TrainerOptions::fromConfig(ConfigNode::fromString("best_epoch: best\n")), ConfigError);
  EXPECT_THROW(bestEpochNamed("last"), ConfigError);
  EXPECT_EQ(bestEpochNamed("mean_head"), BestEpoch::kMeanHead);

  const DatasetReader keypoints(keypointsDataset());
  PolicyNetworkConfig model = tinyModelWithOwnMean();
  model.configureFor(keypoints.spec());
  EXPECT_NO_THROW(requireSelectable(BestEpoch::kMeanHead, model));
  PolicyNetworkConfig on_token = tinyModel();
  on_token.mean_residual = true;
  on_token.configureFor(keypoints.spec());
  EXPECT_THROW(requireSelectable(BestEpoch::kMeanHead, on_token), ConfigError);  // the token changes under it
  EXPECT_NO_THROW(requireSelectable(BestEpoch::kNetwork, on_token));
  PolicyNetworkConfig on_images = tinyModelWithOwnMean();
  on_images.configureFor(DatasetReader(fixture().dataset).spec());
  EXPECT_THROW(requireSelectable(BestEpoch::kMeanHead, on_images), ConfigError);  // the encoder changes under it

  std::vector<PolicyNetwork> epochs;
  for (int seed : {1, 2, 3}) {
    torch::manual_seed(seed);
    epochs.emplace_back(model);
  }
  // Held-out totals 3, 1, 2; the mean head's terms 2, 3, 1.
  const std::vector<EpochValidation> probes = {
      {1, 3.0, 2.0, 1.0, 1.0}, {2, 1.0, 3.0, 1.0, 1.0}, {3, 2.0, 1.0, 1.0, 1.0}};
  const torch::Device cpu(torch::kCPU);
  const auto all = [](const std::string&) { return true; };
  const auto rest = [](const std::string& name) { return !inMeanHead(name); };

  BestEpochWeights network(BestEpoch::kNetwork, model, cpu);
  EXPECT_TRUE(network.update(epochs[0], probes[0]));
  EXPECT_TRUE(network.update(epochs[1], probes[1]));
  EXPECT_FALSE(network.update(epochs[2], probes[2]));
  EXPECT_EQ(network.epoch(), 2);
  EXPECT_EQ(network.loss(), 1.0);
  EXPECT_TRUE(sameWeightsWhere(network.served(), epochs[1], all));

  BestEpochWeights mean(BestEpoch::kMeanHead, model, cpu);
  EXPECT_TRUE(mean.update(epochs[0], probes[0]));
  EXPECT_FALSE(mean.update(epochs[1], probes[1]));
  EXPECT_EQ(mean.epoch(), 1);
  EXPECT_TRUE(sameWeightsWhere(mean.served(), epochs[0], inMeanHead));  // the mean head of epoch 1,
  EXPECT_TRUE(sameWeightsWhere(mean.served(), epochs[1], rest));        // the rest of epoch 2
  EXPECT_FALSE(sameWeightsWhere(mean.served(), epochs[1], inMeanHead));
  // Restored from a save, the selection goes on from the saved epoch's loss.
  BestEpochWeights restored(BestEpoch::kMeanHead, model, cpu);
  restored.restore(mean.served(), probes[0]);
  EXPECT_EQ(restored.epoch(), 1);
  EXPECT_EQ(restored.loss(), 2.0);
  EXPECT_TRUE(restored.update(epochs[2], probes[2]));
  EXPECT_EQ(restored.epoch(), 3);
  EXPECT_TRUE(sameWeightsWhere(restored.served(), epochs[2], all));
}

TEST(LearningTraining, BestEpochServesTheSelectedEpochKeepsTheLastForResumingAndNeedsTheProbe) {
  // training.best_epoch: the checkpoint's weights are those of the epoch with the lowest held-out probe loss
  // (whole, or the mean head's alone), its training weights the last epoch's; the optimisation is the run's
  // without it, and an interrupted run resumes to the same served and training weights.
  const DatasetReader keypoints(keypointsDataset());
  auto run = [&](const std::string& name, const std::string& best, int epochs_this_run = 0, bool resume = false,
                 std::int64_t validation_rows = 16, PolicyNetworkConfig model = tinyModelWithOwnMean()) {
    const std::string folder = fixture().dir + "/" + name;
    if (!resume) fs::remove_all(folder);
    // Fast enough that the probe's held-out loss stops falling within 10 epochs on the fixture's few rows.
    TrainerOptions options = quickOptions(10);
    options.learning_rate = 3e-2;
    options.batch_size = 4;
    options.validation_rows = validation_rows;
    options.best_epoch = best;
    options.epochs_this_run = epochs_this_run;
    Trainer(keypoints, model, options, folder, "").run(resume, nullptr);
    return folder;
  };
  auto load = [](const std::string& folder, bool training) {
    const CheckpointInfo info = readCheckpointInfo(folder);
    PolicyNetwork network(info.model);
    if (training)
      loadTrainingWeights(folder, info, network);
    else
      loadCheckpointWeights(folder, info, network);
    return network;
  };
  auto lowest = [](const std::vector<EpochValidation>& probes, BestEpoch part) {
    const auto it = std::min_element(probes.begin(), probes.end(), [part](const auto& a, const auto& b) {
      return selectingLoss(part, a) < selectingLoss(part, b);
    });
    return it->epoch;
  };
  const auto all = [](const std::string&) { return true; };
  const auto rest = [](const std::string& name) { return !inMeanHead(name); };

  const std::string last = run("best_none", "none");
  EXPECT_EQ(readCheckpointInfo(last).best_epoch, 0);
  EXPECT_TRUE(readCheckpointInfo(last).training_weights_file.empty());

  const std::string whole = run("best_network", "network");
  const CheckpointInfo info = readCheckpointInfo(whole);
  ASSERT_EQ(info.validation.size(), 10u);
  EXPECT_EQ(info.best_epoch_part, "network");
  EXPECT_EQ(info.best_epoch, lowest(info.validation, BestEpoch::kNetwork));
  EXPECT_LT(info.best_epoch, 10) << "the fixture should overfit before the last epoch, or this shows nothing";
  // Selected on the training dataset's eval split: scoring those rows is flagged as not held out.
  EXPECT_EQ(info.best_epoch_dataset, fs::absolute(keypoints.path()).lexically_normal().string());
  EXPECT_NE(selectedOnTheseRows(info, keypoints.metadata()).find("not held out"), std::string::npos);
  DatasetMetadata another_session = keypoints.metadata();
  another_session.seed += 1;
  EXPECT_EQ(selectedOnTheseRows(info, another_session), "");
  EXPECT_EQ(selectedOnTheseRows(readCheckpointInfo(last), keypoints.metadata()), "");
  EXPECT_EQ(listing(whole),
            (std::vector<std::string>{"checkpoint.yaml", "model_e0010.pt", "optimizer_e0010.pt", "training_e0010.pt"}));
  // Served: the weights a run stopped at the selected epoch has; kept for resuming: the last epoch's.
  const std::string stopped = run("best_stopped", "none", info.best_epoch);
  EXPECT_TRUE(sameWeightsWhere(load(whole, false), load(stopped, false), all));
  EXPECT_TRUE(sameWeightsWhere(load(whole, true), load(last, false), all));
  EXPECT_FALSE(sameWeightsWhere(load(whole, false), load(last, false), all));

  // Interrupted after the selected epoch and resumed: the selection goes on from the saved one.
  const std::string resumed = run("best_resumed", "network", info.best_epoch + 1);
  run("best_resumed", "network", 0, true);
  EXPECT_EQ(readCheckpointInfo(resumed).best_epoch, info.best_epoch);
  EXPECT_TRUE(sameWeightsWhere(load(resumed, false), load(whole, false), all));
  EXPECT_TRUE(sameWeightsWhere(load(resumed, true), load(whole, true), all));

  // The mean head alone: its selected epoch's head, the last epoch's rest.
  const std::string head = run("best_mean_head", "mean_head");
  const CheckpointInfo head_info = readCheckpointInfo(head);
  EXPECT_EQ(head_info.best_epoch_part, "mean_head");
  EXPECT_EQ(head_info.best_epoch, lowest(head_info.validation, BestEpoch::kMeanHead));
  EXPECT_LT(head_info.best_epoch, 10) << "the fixture should overfit before the last epoch, or this shows nothing";
  const std::string head_stopped = run("best_head_stopped", "none", head_info.best_epoch);
  EXPECT_TRUE(sameWeightsWhere(load(head, false), load(head_stopped, false), inMeanHead));
  EXPECT_TRUE(sameWeightsWhere(load(head, false), load(last, false), rest));
  EXPECT_TRUE(sameWeightsWhere(load(head, true), load(last, false), all));

  // Refused before anything is written: no probe to select by, a weight average beside it, a mean head on
  // the shared token.
  EXPECT_THROW(run("best_refused", "network", 0, false, 0), ConfigError);
  EXPECT_FALSE(hasCheckpoint(fixture().dir + "/best_refused"));
  PolicyNetworkConfig on_token = tinyModel();
  on_token.mean_residual = true;
  EXPECT_THROW(run("best_refused", "mean_head", 0, false, 16, on_token), ConfigError);
  EXPECT_FALSE(hasCheckpoint(fixture().dir + "/best_refused"));
  {
    TrainerOptions options = quickOptions(2);
    options.validation_rows = 16;
    options.best_epoch = "network";
    options.ema_decay = 0.9;
    EXPECT_THROW(
        Trainer(keypoints, tinyModelWithOwnMean(), options, fixture().dir + "/best_refused", "").run(false, nullptr),
        ConfigError);
    EXPECT_FALSE(hasCheckpoint(fixture().dir + "/best_refused"));
  }
}
