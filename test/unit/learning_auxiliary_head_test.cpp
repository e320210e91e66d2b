// The auxiliary head (model.auxiliary_weight): its labels come from the simulated sessions' speaking timeline
// and invitations, frame by frame and session by session; a session without them is refused by name; the
// head learns what the observation holds; and a policy trained with it is stored, loaded and sampled.
#include <algorithm>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "diffusion_facilitator/core/config/config_node.h"
#include "diffusion_facilitator/core/dataset/dataset_builder.h"
#include "diffusion_facilitator/core/dataset/hdf5_dataset.h"
#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/session/session.h"
#include "diffusion_facilitator/core/session/speaking_timeline.h"
#include "diffusion_facilitator/learning/model/policy_network.h"
#include "diffusion_facilitator/learning/policy/diffusion_policy.h"
#include "diffusion_facilitator/learning/training/checkpoint.h"
#include "diffusion_facilitator/learning/training/speaking_state_labels.h"
#include "diffusion_facilitator/learning/training/trainer.h"
#include "inviting_dataset.h"
#include "learning_test_session.h"
#include "test_temp_dir.h"

using namespace diffusion_facilitator;

namespace {
const bool kSingleThreaded = [] {
  torch::set_num_threads(1);  // tiny models; see learning_model_test.cpp
  return true;
}();

const char* kTinyModel =
    "kind: diffusion\nembed_dim: 32\ntoken_dim: 16\nblocks: 1\nheads: 2\nattention_dim: 32\nfeedforward_dim: 32\n"
    "keypoint_inputs: standardized_motion\nauxiliary_weight: 1\n";

// Two simulated teacher sessions of 60 s with the invitation rate raised, each with its own seed, in one
// keypoints dataset.
const InvitingDataset& simulated() {
  static const InvitingDataset d({5, 6}, 60.0);
  return d;
}

// A keypoints dataset of the synthetic learning session, which has a facilitator but neither a
// speaking_timeline nor invitations, as a real recording imported with import_recording; its path.
std::string recordedDataset(const TestTempDir& dir) {
  test_session::Options so;
  so.frames = 60;
  so.images = false;
  const std::string folder = test_session::writeSession(dir.str() + "/recorded", so);
  DatasetBuildOptions o;
  o.spec.conditioning = Conditioning::kKeypoints;
  o.spec.horizon = 4;
  o.spec.execute_steps = 2;
  o.block_frames = 20;
  buildDataset(Session::open(folder), dir.str() + "/recorded.h5", o);
  return dir.str() + "/recorded.h5";
}
}  // namespace

TEST(AuxiliaryHead, LabelsFollowEachSessionsTimelineAndInvitations) {
  const DatasetReader reader(simulated().path);
  const torch::Tensor labels = speakingStateLabels(reader);
  ASSERT_EQ(labels.size(0), reader.frames().count);
  ASSERT_EQ(labels.size(1), kSpeakingStateLabels);
  std::int64_t first = 0, invitations = 0;
  for (const Session& s : simulated().sessions) {
    const std::vector<bool> speaking = speakingFrames(s);
    ASSERT_EQ(static_cast<std::int64_t>(speaking.size()), s.frameCount());
    std::int64_t silent = 0, coming = 0;
    for (std::int64_t i = 0; i < s.frameCount(); ++i) {
      ASSERT_EQ(labels[first + i][kSilenceLabel].item<float>(), speaking[static_cast<std::size_t>(i)] ? 0.0f : 1.0f)
          << "frame " << i;
      silent += speaking[static_cast<std::size_t>(i)] ? 0 : 1;
      // Coming: an invitation after this frame and at most one second later.
      bool expected = false;
      for (const Invitation& inv : sessionInvitations(s))
        expected = expected || (s.stamp(i) < inv.time_s && inv.time_s <= s.stamp(i) + kInvitationLeadSeconds);
      ASSERT_EQ(labels[first + i][kInvitationComingLabel].item<float>(), expected ? 1.0f : 0.0f) << "frame " << i;
      coming += expected ? 1 : 0;
    }
    EXPECT_GT(silent, 0);
    EXPECT_LT(silent, s.frameCount());
    invitations += static_cast<std::int64_t>(sessionInvitations(s).size());
    // About 30 frames (one second) before each invitation.
    EXPECT_NEAR(static_cast<double>(coming), 29.97 * static_cast<double>(sessionInvitations(s).size()),
                1.0 + static_cast<double>(sessionInvitations(s).size()));
    first += s.frameCount();
  }
  EXPECT_GE(invitations, 2) << "the raised rate gives invitations in two minutes";
}

TEST(AuxiliaryHead, ADatasetOfSessionsWithoutATimelineIsRefusedByName) {
  const TestTempDir dir;
  const DatasetReader reader(recordedDataset(dir));
  try {
    speakingStateLabels(reader);
    ADD_FAILURE() << "labels were made for a session without a speaking timeline";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("recorded"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("speaking_timeline"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("auxiliary_weight"), std::string::npos) << e.what();
  }
}

TEST(AuxiliaryHead, TheHeadLearnsWhatTheObservationHolds) {
  // Features whose first two entries decide the two labels: the head, trained through the loss alone, tells
  // them on new rows. Without the head's term in the loss it would stay at chance.
  torch::manual_seed(3);
  PolicyNetworkConfig config = PolicyNetworkConfig::fromConfig(
      ConfigNode::fromString("kind: diffusion\nembed_dim: 32\ntoken_dim: 16\nblocks: 1\nheads: 2\nattention_dim: 32\n"
                             "feedforward_dim: 32\nauxiliary_weight: 1\n"));
  config.action_dim = 4;
  config.keypoint_features = 8;
  PolicyNetwork network(config);
  torch::optim::Adam optimizer(network->parameters(), torch::optim::AdamOptions(3e-3));
  const auto labelsOf = [](const torch::Tensor& x) {
    return torch::stack({(x.select(1, 0) > 0), (x.select(1, 1) > 0.8)}, 1).to(torch::kFloat32);
  };
  network->train();
  for (int step = 0; step < 300; ++step) {
    const torch::Tensor x = torch::randn({64, 8});
    const torch::Tensor actions = torch::randn({64, 4}), mask = torch::ones({64, 4});
    optimizer.zero_grad();
    network->loss(x, actions, mask, labelsOf(x), torch::tensor({1.0f, 4.0f})).backward();
    optimizer.step();
  }
  network->eval();
  torch::NoGradGuard no_grad;
  const torch::Tensor x = torch::randn({500, 8});
  const torch::Tensor said = (network->auxiliaryLogits(x) > 0).to(torch::kFloat32);
  const torch::Tensor accuracy = (said == labelsOf(x)).to(torch::kFloat32).mean(0);
  EXPECT_GT(accuracy[0].item<float>(), 0.9f);
  EXPECT_GT(accuracy[1].item<float>(), 0.9f);
  // Labels are required by a network with the head.
  EXPECT_THROW(network->loss(x, torch::zeros({500, 4}), torch::ones({500, 4})), c10::Error);
}

TEST(AuxiliaryHead, APolicyTrainedWithTheHeadIsStoredLoadedAndSampled) {
  const TestTempDir dir;
  const DatasetReader reader(simulated().path);
  PolicyNetworkConfig model = PolicyNetworkConfig::fromConfig(ConfigNode::fromString(kTinyModel));
  TrainerOptions options;
  options.epochs = 1;
  options.batch_size = 32;
  options.max_steps_per_epoch = 20;
  options.seed = 4;
  options.progress_interval_s = 1000.0;
  Trainer trainer(reader, model, options, dir.str() + "/policy", "model:\n  kind: test\n");
  std::ostringstream log;
  trainer.run(false, &log);
  EXPECT_NE(log.str().find("speaking-state labels: silence in"), std::string::npos) << log.str();
  EXPECT_DOUBLE_EQ(readCheckpointInfo(dir.str() + "/policy").model.auxiliary_weight, 1.0);
  const auto policy = DiffusionPolicy::load(dir.str() + "/policy");
  PolicyObservation obs;
  const Session& s = simulated().sessions[0];
  for (std::int64_t f : {std::int64_t{40}, std::int64_t{37}}) obs.frames.push_back({cv::Mat(), s.keypoints(f)});
  const PolicyPrediction p = policy->predict(obs);
  EXPECT_GT(p.dx.size(), 0);
  EXPECT_TRUE(p.dx.allFinite() && p.dy.allFinite());
  // A checkpoint written before the setting existed reads as 0: no head.
  EXPECT_DOUBLE_EQ(PolicyNetworkConfig::fromConfig(ConfigNode::fromString("kind: diffusion\n")).auxiliary_weight, 0.0);
}

TEST(AuxiliaryHead, TheRowsBeforeAnInvitationAreRepeatedInEveryEpoch) {
  // training.oversample_invitation_repeats: off (1) by default; at 3 the training rows with an invitation
  // within the next second are listed 3 times, which the progress line and the step count show.
  EXPECT_EQ(TrainerOptions::fromConfig(ConfigNode::fromString("{}")).oversample_invitation_repeats, 1);
  EXPECT_THROW(TrainerOptions::fromConfig(ConfigNode::fromString("oversample_invitation_repeats: 0\n")), ConfigError);
  const TestTempDir dir;
  const DatasetReader reader(simulated().path);
  const std::vector<std::int64_t> train = reader.samples(DatasetSplit::kTrain);
  const torch::Tensor labels = speakingStateLabels(reader);
  std::int64_t before = 0;
  for (std::int64_t row : train) before += labels[row][kInvitationComingLabel].item<float>() > 0.5f ? 1 : 0;
  ASSERT_GT(before, 0);
  PolicyNetworkConfig model = PolicyNetworkConfig::fromConfig(ConfigNode::fromString(kTinyModel));
  model.auxiliary_weight = 0.0;
  TrainerOptions options;
  options.epochs = 1;
  options.batch_size = 16;
  options.validation_rows = 0;
  options.oversample_invitation_repeats = 3;
  options.progress_interval_s = 1000.0;
  std::ostringstream log;
  const TrainingResult result = Trainer(reader, model, options, dir.str() + "/policy", "").run(false, &log);
  const std::size_t listed = train.size() + 2 * static_cast<std::size_t>(before);
  EXPECT_NE(log.str().find("oversampling " + std::to_string(before) + " of " + std::to_string(train.size()) +
                           " training rows (an invitation within 1 s) x3: " + std::to_string(listed)),
            std::string::npos)
      << log.str();
  EXPECT_EQ(result.steps, static_cast<std::int64_t>(listed / 16 + (listed % 16 >= 2 ? 1 : 0)));
}

TEST(AuxiliaryHead, OversamplingTheInvitationsOfARecordingWithoutThemIsRefused) {
  const TestTempDir dir;
  const DatasetReader reader(recordedDataset(dir));
  PolicyNetworkConfig model = PolicyNetworkConfig::fromConfig(ConfigNode::fromString(kTinyModel));
  model.auxiliary_weight = 0.0;
  TrainerOptions options;
  options.epochs = 1;
  options.oversample_invitation_repeats = 2;
  try {
    Trainer(reader, model, options, dir.str() + "/policy", "").run(false, nullptr);
    ADD_FAILURE() << "a recording without invitations was oversampled by them";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("recorded"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("records no invitations"), std::string::npos) << e.what();
  }
}
