// The discussion context's oracle end to end: a dataset built with it carries each row's context after its
// keypoint history, a session without a speaking timeline is refused before the build, the network passes the
// context by its motion standardisation untouched, and a policy trained on it is stored, loaded and sampled,
// and refuses an observation without the context.
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "diffusion_facilitator/core/config/config_node.h"
#include "diffusion_facilitator/core/dataset/dataset_builder.h"
#include "diffusion_facilitator/core/dataset/discussion_timeline.h"
#include "diffusion_facilitator/core/dataset/hdf5_dataset.h"
#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/observation/discussion_context.h"
#include "diffusion_facilitator/core/observation/keypoint_features.h"
#include "diffusion_facilitator/core/session/session.h"
#include "diffusion_facilitator/learning/model/policy_network.h"
#include "diffusion_facilitator/learning/policy/diffusion_policy.h"
#include "diffusion_facilitator/learning/training/trainer.h"
#include "simulated_session.h"
#include "test_temp_dir.h"

using namespace diffusion_facilitator;

namespace {
const bool kSingleThreaded = [] {
  torch::set_num_threads(1);  // tiny models; see learning_model_test.cpp
  return true;
}();

ConfigNode teacherSession(int seed) {
  ConfigNode cfg;
  cfg.set("duration_s", "40");
  cfg.set("style", "teacher");
  cfg.set("seed", std::to_string(seed));
  return cfg;
}

DatasetBuildOptions oracleOptions() {
  DatasetBuildOptions o;
  o.spec.conditioning = Conditioning::kKeypoints;
  o.spec.horizon = 6;
  o.spec.execute_steps = 3;
  o.spec.discussion_context = DiscussionContext::kOracle;
  return o;
}
}  // namespace

TEST(DiscussionContextOracle, DatasetRowsCarryTheirMomentsContextAfterTheHistory) {
  const TestTempDir dir;
  const Session session = writeSimulatedSession(dir.str() + "/session", teacherSession(7));
  buildDataset(session, dir.str() + "/oracle.h5", oracleOptions());
  const DatasetReader reader(dir.str() + "/oracle.h5");
  const ObservationSpec& spec = reader.spec();
  ASSERT_EQ(spec.discussion_context, DiscussionContext::kOracle);
  const std::vector<DiscussionMoment> moments = discussionMoments(session);
  const std::vector<std::int64_t> rows = reader.samples(DatasetSplit::kAll);
  ASSERT_GT(rows.size(), 200u);
  std::vector<std::int64_t> picked;
  int speaking = 0, silent = 0;
  for (std::int64_t t : rows)
    if (t % 97 == 0) {
      picked.push_back(t);
      (moments[static_cast<std::size_t>(t)].speaker >= 0 ? speaking : silent) += 1;
    }
  ASSERT_GT(speaking, 0);  // the rows tried hold both states
  ASSERT_GT(silent, 0);
  const DatasetBatch b = reader.read(picked);
  const std::size_t history = static_cast<std::size_t>(keypointFeatureDim(spec));
  const std::size_t row = static_cast<std::size_t>(observationFeatureDim(spec));
  ASSERT_EQ(b.features.size(), picked.size() * row);
  for (std::size_t k = 0; k < picked.size(); ++k) {
    const std::int64_t t = picked[k];
    const std::vector<float> expected =
        discussionContextFeatures(moments[static_cast<std::size_t>(t)], session.keypoints(t), spec);
    for (std::size_t i = 0; i < expected.size(); ++i)
      ASSERT_FLOAT_EQ(b.features[k * row + history + i], expected[i]) << "row " << t << " context " << i;
    // The keypoint history before it is what it was without the context.
    const std::vector<float> now = keypointFrameFeatures(session.keypoints(t), spec);
    for (std::size_t i = 0; i < now.size(); ++i) ASSERT_NEAR(b.features[k * row + i], now[i], 1e-5);
  }
}

TEST(DiscussionContextOracle, ASessionWithoutATimelineIsRefusedBeforeTheBuild) {
  const TestTempDir dir;
  const Session session = writeSimulatedSession(dir.str() + "/session", teacherSession(8),
                                                [](SessionInfo& info) { info.extra.remove("speaking_timeline"); });
  try {
    buildDataset(session, dir.str() + "/oracle.h5", oracleOptions());
    ADD_FAILURE() << "a session without a speaking timeline was built with the oracle context";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("speaking_timeline"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("session"), std::string::npos) << e.what();
  }
  EXPECT_THROW(discussionMoments(session), InputError);
}

TEST(DiscussionContextOracle, TheMotionStandardisationPassesTheContextUntouched) {
  ObservationSpec spec;
  spec.max_people = 2;
  spec.history = 2;
  spec.discussion_context = DiscussionContext::kOracle;
  PolicyNetworkConfig config = PolicyNetworkConfig::fromConfig(
      ConfigNode::fromString("kind: diffusion\nembed_dim: 16\ntoken_dim: 8\nblocks: 1\nheads: 2\nattention_dim: 16\n"
                             "feedforward_dim: 16\nkeypoint_inputs: standardized_motion\n"));
  config.configureFor(spec);
  ASSERT_EQ(config.keypoint_features, observationFeatureDim(spec));
  ASSERT_EQ(config.keypoint_context, discussionContextDim(spec));
  PolicyNetwork network(config);
  const torch::Tensor x = torch::randn({3, config.keypoint_features});
  const torch::Tensor motion = network->keypointMotion(x);
  const int64_t per_frame = keypointFrameFeatureDim(spec), context = config.keypoint_context;
  ASSERT_EQ(motion.size(1), x.size(1));
  EXPECT_TRUE(torch::equal(motion.slice(1, 0, per_frame), x.slice(1, 0, per_frame)));  // the newest frame
  EXPECT_TRUE(torch::allclose(motion.slice(1, per_frame, 2 * per_frame),
                              x.slice(1, 0, per_frame) - x.slice(1, per_frame, 2 * per_frame)));  // its motion
  EXPECT_TRUE(torch::equal(motion.slice(1, 2 * per_frame), x.slice(1, 2 * per_frame)));  // the context
  EXPECT_EQ(motion.size(1) - 2 * per_frame, context);
}

TEST(DiscussionContextOracle, APolicyTrainedOnItIsLoadedSampledAndNeedsTheContext) {
  const TestTempDir dir;
  const Session session = writeSimulatedSession(dir.str() + "/session", teacherSession(9));
  buildDataset(session, dir.str() + "/oracle.h5", oracleOptions());
  const DatasetReader reader(dir.str() + "/oracle.h5");
  PolicyNetworkConfig model = PolicyNetworkConfig::fromConfig(
      ConfigNode::fromString("kind: diffusion\nembed_dim: 32\ntoken_dim: 16\nblocks: 1\nheads: 2\nattention_dim: 32\n"
                             "feedforward_dim: 32\nkeypoint_inputs: standardized_motion\n"));
  TrainerOptions options;
  options.epochs = 1;
  options.batch_size = 32;
  options.max_steps_per_epoch = 10;
  options.seed = 4;
  options.progress_interval_s = 1000.0;
  Trainer trainer(reader, model, options, dir.str() + "/policy", "model:\n  kind: test\n");
  trainer.run(false, nullptr);
  const auto policy = DiffusionPolicy::load(dir.str() + "/policy");
  EXPECT_EQ(policy->spec().discussion_context, DiscussionContext::kOracle);
  PolicyObservation obs;
  for (std::int64_t f : {std::int64_t{300}, std::int64_t{297}}) obs.frames.push_back({cv::Mat(), session.keypoints(f)});
  try {
    policy->predict(obs);
    ADD_FAILURE() << "a policy observing the discussion context predicted without it";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("discussion context"), std::string::npos) << e.what();
  }
  obs.discussion = discussionMoments(session)[300];
  const PolicyPrediction p = policy->predict(obs);
  EXPECT_GT(p.dx.size(), 0);
  EXPECT_TRUE(p.dx.allFinite() && p.dy.allFinite());
}
