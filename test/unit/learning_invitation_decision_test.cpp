// The invitation decision (model.invitation_decision): its head learns when the human invites, the chunk is
// drawn for the mode decided, the setting is stored with the checkpoint and refused where it cannot act, and a
// policy trained with it is loaded and sampled (on libtorch; the Eigen path has no decision).
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "diffusion_facilitator/core/config/config_node.h"
#include "diffusion_facilitator/core/dataset/hdf5_dataset.h"
#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/learning/model/eigen_denoiser.h"
#include "diffusion_facilitator/learning/model/policy_network.h"
#include "diffusion_facilitator/learning/model/speaking_state_label.h"
#include "diffusion_facilitator/learning/policy/diffusion_policy.h"
#include "diffusion_facilitator/learning/training/checkpoint.h"
#include "diffusion_facilitator/learning/training/speaking_state_labels.h"
#include "diffusion_facilitator/learning/training/trainer.h"
#include "inviting_dataset.h"
#include "test_temp_dir.h"

using namespace diffusion_facilitator;

namespace {
const bool kSingleThreaded = [] {
  torch::set_num_threads(1);  // tiny models; see learning_model_test.cpp
  return true;
}();

const char* kTinyModel =
    "kind: diffusion\nembed_dim: 32\ntoken_dim: 16\nblocks: 1\nheads: 2\nattention_dim: 32\nfeedforward_dim: 32\n"
    "invitation_decision: true\n";

// Labels [B, kSpeakingStateLabels] of features x [B, 8]: where x's first entry is above 0.8 (a fifth of the
// rows) the human invites half the time, by a coin the observation does not show, as a real invitation's
// moment is only partly visible; silence is not used by the decision.
torch::Tensor labelsOf(const torch::Tensor& x) {
  torch::Tensor labels = torch::zeros({x.size(0), kSpeakingStateLabels});
  const torch::Tensor coin = torch::rand({x.size(0)}) < 0.5;
  labels.select(1, kInvitationComingLabel).copy_(((x.select(1, 0) > 0.8) & coin).to(torch::kFloat32));
  return labels;
}

// Two simulated teacher sessions of 60 s with the invitation rate raised, in one keypoints dataset.
const InvitingDataset& simulated() {
  static const InvitingDataset d({5, 6}, 60.0);
  return d;
}

// The chunk is +2.5 in every entry where the human invites and about 0 elsewhere. The head, trained by the
// loss alone, gives the invitation's rate on new rows (half where it can happen, none elsewhere); a forced
// decision then gives its mode's chunk on the same observation, which the observation alone cannot tell.
void expectTheHeadLearnsAndTheChunkFollows(const std::string& decision_input) {
  torch::manual_seed(5);
  // The squared-cosine schedule ends at pure noise, which the test's draws start from; the clip keeps a tiny
  // network's samples in range.
  PolicyNetworkConfig config = PolicyNetworkConfig::fromConfig(ConfigNode::fromString(
      std::string(kTinyModel) + "schedule: squared_cosine\nclip_sample: 4\ninvitation_decision_input: " +
      decision_input + "\n"));
  config.action_dim = 4;
  config.keypoint_features = 8;
  PolicyNetwork network(config);
  torch::optim::Adam optimizer(network->parameters(), torch::optim::AdamOptions(3e-3));
  network->train();
  for (int step = 0; step < 600; ++step) {
    const torch::Tensor x = torch::randn({64, 8});
    const torch::Tensor labels = labelsOf(x);
    const torch::Tensor actions =
        2.5 * labels.select(1, kInvitationComingLabel).unsqueeze(1).expand({64, 4}) + 0.1 * torch::randn({64, 4});
    optimizer.zero_grad();
    network->loss(x, actions, torch::ones({64, 4}), labels).backward();
    optimizer.step();
  }
  network->eval();
  torch::NoGradGuard no_grad;
  const torch::Tensor x = torch::randn({400, 8});
  const torch::Tensor inviting = x.select(1, 0) > 1.2, quiet = x.select(1, 0) < 0.4;
  const torch::Tensor p = network->invitationProbability(x);
  EXPECT_NEAR(p.index({inviting}).mean().item<float>(), 0.5f, 0.15f);
  EXPECT_LT(p.index({quiet}).mean().item<float>(), 0.1f);
  // u = 0 lies below every probability (invite), u = 1 above (do not).
  const torch::Tensor initial = torch::randn({400, 4});
  const StepNoise noise = [](int) { return torch::randn({400, 4}); };
  const torch::Tensor invited = network->predict(x, initial, noise, torch::zeros({400}));
  const torch::Tensor held = network->predict(x, initial, noise, torch::ones({400}));
  EXPECT_NEAR(invited.index({inviting}).mean().item<float>(), 2.5f, 1.0f);
  EXPECT_LT(held.index({inviting}).abs().mean().item<float>(), 0.8f);
  // The decision needs its labels in training and its uniform draw at sampling.
  EXPECT_THROW(network->loss(x, torch::zeros({400, 4}), torch::ones({400, 4})), c10::Error);
  EXPECT_THROW(network->predict(x, initial, noise), c10::Error);
}
}  // namespace

TEST(InvitationDecision, TheHeadLearnsWhenToInviteAndTheChunkFollowsTheAddedDecision) {
  expectTheHeadLearnsAndTheChunkFollows("added");
}

TEST(InvitationDecision, TheHeadLearnsWhenToInviteAndTheChunkFollowsTheDecisionToken) {
  expectTheHeadLearnsAndTheChunkFollows("token");
}

TEST(InvitationDecision, TheSettingIsStoredAndRefusedWhereItCannotAct) {
  const PolicyNetworkConfig config = PolicyNetworkConfig::fromConfig(ConfigNode::fromString(kTinyModel));
  EXPECT_TRUE(config.invitation_decision);
  EXPECT_TRUE(PolicyNetworkConfig::fromConfig(ConfigNode::fromString(config.toYaml())).invitation_decision);
  // A checkpoint written before the setting existed reads as false, and one written before the decision's
  // input was chosen as the embedding added to the observation token.
  const PolicyNetworkConfig older = PolicyNetworkConfig::fromConfig(ConfigNode::fromString("kind: diffusion\n"));
  EXPECT_FALSE(older.invitation_decision);
  EXPECT_EQ(older.invitation_decision_input, "added");
  const PolicyNetworkConfig token = PolicyNetworkConfig::fromConfig(
      ConfigNode::fromString(std::string(kTinyModel) + "invitation_decision_input: token\n"));
  EXPECT_TRUE(token.decisionHasToken());
  EXPECT_EQ(PolicyNetworkConfig::fromConfig(ConfigNode::fromString(token.toYaml())).invitation_decision_input, "token");
  EXPECT_THROW(PolicyNetworkConfig::fromConfig(
                   ConfigNode::fromString(std::string(kTinyModel) + "invitation_decision_input: summed\n")),
               ConfigError);
  EXPECT_THROW(PolicyNetworkConfig::fromConfig(ConfigNode::fromString("kind: mse\ninvitation_decision: true\n")),
               ConfigError);
  std::string reason;
  EXPECT_FALSE(EigenDenoiser::supports(config, &reason));
  EXPECT_NE(reason.find("invitation_decision"), std::string::npos) << reason;
}

TEST(InvitationDecision, TheLabelsLeadIsTheDecisionsOwn) {
  // Older checkpoints and the auxiliary head alone keep the 1 s label; the decision's lead is its own.
  const PolicyNetworkConfig older = PolicyNetworkConfig::fromConfig(ConfigNode::fromString(kTinyModel));
  EXPECT_DOUBLE_EQ(older.invitationLabelLead(), kInvitationLeadSeconds);
  const PolicyNetworkConfig onset = PolicyNetworkConfig::fromConfig(
      ConfigNode::fromString(std::string(kTinyModel) + "invitation_decision_lead_s: 0.27\n"));
  EXPECT_DOUBLE_EQ(onset.invitationLabelLead(), 0.27);
  EXPECT_DOUBLE_EQ(PolicyNetworkConfig::fromConfig(ConfigNode::fromString(onset.toYaml())).invitationLabelLead(), 0.27);
  PolicyNetworkConfig without = onset;
  without.invitation_decision = false;
  EXPECT_DOUBLE_EQ(without.invitationLabelLead(), kInvitationLeadSeconds);
  EXPECT_THROW(PolicyNetworkConfig::fromConfig(
                   ConfigNode::fromString(std::string(kTinyModel) + "invitation_decision_lead_s: 0\n")),
               ConfigError);
  // On the simulated sessions the shorter lead marks the onset's rows only: about 0.27 of the 1 s label's.
  const DatasetReader reader(simulated().path);
  const float second = speakingStateLabels(reader).select(1, kInvitationComingLabel).sum().item<float>();
  const float soon = speakingStateLabels(reader, 0.27).select(1, kInvitationComingLabel).sum().item<float>();
  ASSERT_GT(second, 0.0f);
  EXPECT_GT(soon / second, 0.15f);
  EXPECT_LT(soon / second, 0.4f);
}

TEST(InvitationDecision, APolicyTrainedWithTheDecisionIsLoadedAndSampledOnLibtorch) {
  const TestTempDir dir;
  const DatasetReader reader(simulated().path);
  // The decision on its own token, as config/learning.yaml chooses: its two vectors are saved and loaded.
  PolicyNetworkConfig model = PolicyNetworkConfig::fromConfig(
      ConfigNode::fromString(std::string(kTinyModel) + "invitation_decision_input: token\n"));
  TrainerOptions options;
  options.epochs = 1;
  options.batch_size = 32;
  options.max_steps_per_epoch = 20;
  options.seed = 4;
  options.progress_interval_s = 1000.0;
  std::ostringstream log;
  Trainer(reader, model, options, dir.str() + "/policy", "model:\n  kind: test\n").run(false, &log);
  EXPECT_NE(log.str().find("the invitation decision's"), std::string::npos) << log.str();
  EXPECT_TRUE(readCheckpointInfo(dir.str() + "/policy").model.invitation_decision);
  PolicyLoadOptions load;
  load.seed = 9;
  const auto policy = DiffusionPolicy::load(dir.str() + "/policy", load);
  EXPECT_EQ(policy->inferenceName(), "libtorch");  // auto falls back: the Eigen path has no decision
  PolicyObservation obs;
  const Session& s = simulated().sessions[0];
  for (std::int64_t f : {std::int64_t{40}, std::int64_t{37}}) obs.frames.push_back({cv::Mat(), s.keypoints(f)});
  const std::vector<PolicyPrediction> samples = policy->predictSamples(obs, 3);
  ASSERT_EQ(samples.size(), 3u);
  for (const PolicyPrediction& p : samples) EXPECT_TRUE(p.dx.allFinite() && p.dy.allFinite());
  // The same seed draws the same decisions and chunks.
  const std::vector<PolicyPrediction> again =
      DiffusionPolicy::load(dir.str() + "/policy", load)->predictSamples(obs, 3);
  for (int k = 0; k < 3; ++k) EXPECT_TRUE(samples[k].dx.isApprox(again[k].dx)) << "sample " << k;
  // Forced, every sample takes the mode it is told, from the same noise: the two modes' chunks differ, and
  // the forced modes differ from each other.
  PolicyLoadOptions invite = load, wait = load;
  invite.invitation_decision = "invite";
  wait.invitation_decision = "wait";
  const std::vector<PolicyPrediction> invited =
      DiffusionPolicy::load(dir.str() + "/policy", invite)->predictSamples(obs, 3);
  const std::vector<PolicyPrediction> waited =
      DiffusionPolicy::load(dir.str() + "/policy", wait)->predictSamples(obs, 3);
  for (int k = 0; k < 3; ++k) EXPECT_FALSE(invited[k].dx.isApprox(waited[k].dx)) << "sample " << k;
  // Drawn, each sample is one of the two: with the same noise it equals the forced chunk of its mode.
  for (int k = 0; k < 3; ++k)
    EXPECT_TRUE(samples[k].dx.isApprox(invited[k].dx) || samples[k].dx.isApprox(waited[k].dx)) << "sample " << k;
  // Shared, the first sample's draw decides for all: every sample is its mode's forced chunk. Eight samples
  // drawn each their own mix the two modes here (the tiny policy's head is far from 0 and 1), so this tells
  // shared from drawn.
  constexpr int kMany = 8;
  const auto sampled = [&](const std::string& mode) {
    PolicyLoadOptions options_here = load;
    options_here.invitation_decision = mode;
    return DiffusionPolicy::load(dir.str() + "/policy", options_here)->predictSamples(obs, kMany);
  };
  const std::vector<PolicyPrediction> invited_many = sampled("invite"), waited_many = sampled("wait");
  const std::vector<PolicyPrediction> drawn_many = sampled("drawn"), shared_many = sampled("shared");
  int drawn_invites = 0;
  for (int k = 0; k < kMany; ++k) drawn_invites += drawn_many[k].dx.isApprox(invited_many[k].dx) ? 1 : 0;
  ASSERT_GT(drawn_invites, 0);
  ASSERT_LT(drawn_invites, kMany);
  const bool first_invites = shared_many[0].dx.isApprox(invited_many[0].dx);
  for (int k = 0; k < kMany; ++k)
    EXPECT_TRUE(shared_many[k].dx.isApprox(first_invites ? invited_many[k].dx : waited_many[k].dx)) << "sample " << k;
  PolicyLoadOptions unknown = load;
  unknown.invitation_decision = "always";
  EXPECT_THROW(DiffusionPolicy::load(dir.str() + "/policy", unknown), ConfigError);
  load.inference = "eigen";
  EXPECT_THROW(DiffusionPolicy::load(dir.str() + "/policy", load), ConfigError);
  // A checkpoint without the decision cannot be forced.
  model.invitation_decision = false;
  options.max_steps_per_epoch = 1;
  Trainer(reader, model, options, dir.str() + "/plain", "model:\n  kind: test\n").run(false, &log);
  EXPECT_THROW(DiffusionPolicy::load(dir.str() + "/plain", invite), ConfigError);
  load.inference = "auto";
  EXPECT_NO_THROW(DiffusionPolicy::load(dir.str() + "/plain", load));
}
