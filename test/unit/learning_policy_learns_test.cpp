// The test that the observation is used: on a session whose next half second follows from what is visible
// (learnable_session.h), a short training of the keypoints-conditioned diffusion policy beats predicting no
// motion on held-out 0.5 s average displacement error by a stated margin, and the same training with the
// observation zeroed (model.blind) does not.
#include <filesystem>
#include <sstream>

#include <unistd.h>

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "diffusion_facilitator/core/config/config_node.h"
#include "diffusion_facilitator/core/dataset/dataset_builder.h"
#include "diffusion_facilitator/core/dataset/hdf5_dataset.h"
#include "diffusion_facilitator/core/evaluation/block_bootstrap.h"
#include "diffusion_facilitator/core/evaluation/policy_evaluation.h"
#include "diffusion_facilitator/core/session/session.h"
#include "diffusion_facilitator/learning/policy/diffusion_policy.h"
#include "diffusion_facilitator/learning/training/trainer.h"
#include "learnable_session.h"

using namespace diffusion_facilitator;
namespace fs = std::filesystem;

namespace {

const char* kSmallModel =
    "kind: diffusion\nembed_dim: 64\ntoken_dim: 32\nblocks: 2\nheads: 4\nattention_dim: 64\nfeedforward_dim: 64\n"
    "schedule: squared_cosine\nclip_sample: 3\nprediction: sample\n";

struct Outcome {
  double policy_ade, no_motion_ade;
  std::string report;
};

Outcome trainAndEvaluate(const std::string& dir, const std::string& session_dir, const std::string& dataset,
                         bool blind) {
  const DatasetReader reader(dataset);
  PolicyNetworkConfig model = PolicyNetworkConfig::fromConfig(ConfigNode::fromString(kSmallModel));
  model.blind = blind;
  TrainerOptions options;
  options.epochs = 60;
  options.batch_size = 32;
  options.learning_rate = 2e-3;
  options.seed = 4;
  options.progress_interval_s = 1000.0;
  const std::string folder = dir + (blind ? "/blind" : "/informed");
  Trainer(reader, model, options, folder, "").run(false, nullptr);
  auto policy = DiffusionPolicy::load(folder);
  NoMotionPolicy no_motion(reader.spec());
  EvaluationOptions eo;
  eo.samples = 1;
  eo.max_samples = 200;
  eo.horizons_s = {0.5};
  const EvaluationResult r = evaluatePolicies({policy.get(), &no_motion}, reader, Session::open(session_dir), eo);
  const int ade = r.metricIndex("ade@0.5s");
  const Interval p = blockBootstrapMean(r.policies[0].metrics[ade], r.blocks, 500);
  const Interval n = blockBootstrapMean(r.policies[1].metrics[ade], r.blocks, 500);
  std::ostringstream s;
  s << (blind ? "blind" : "informed") << " diffusion ade@0.5s " << formatInterval(p, 3) << " px, no-motion "
    << formatInterval(n, 3) << " px on " << r.frames.size() << " held-out samples";
  return {p.mean, n.mean, s.str()};
}

}  // namespace

TEST(PolicyLearns, KeypointsDiffusionUsesWhatItSees) {
  torch::set_num_threads(1);
  const std::string dir = (fs::temp_directory_path() / ("df_policy_learns_" + std::to_string(::getpid()))).string();
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string session = learnable_session::writeSession(dir + "/session", 2400, 7);
  DatasetBuildOptions o;
  o.spec.conditioning = Conditioning::kKeypoints;
  o.spec.joints = {kNose, kREye, kLEye, kREar, kLEar, kRWrist};  // the head, and a joint that stays put
  o.spec.history = 2;
  o.spec.history_stride = 3;
  o.spec.horizon = 15;
  o.spec.execute_steps = 5;
  o.block_frames = 150;
  o.eval_fraction = 0.25;
  o.seed = 1;
  const std::string dataset = dir + "/keypoints.h5";
  buildDataset(Session::open(session), dataset, o);

  const Outcome informed = trainAndEvaluate(dir, session, dataset, false);
  const Outcome blind = trainAndEvaluate(dir, session, dataset, true);
  std::cout << informed.report << "\n" << blind.report << "\n";
  // Margin: the informed policy's single sample is at least 12% better than no motion (measured: 21%, 3.46
  // against 4.39 px; a single sample cannot foresee when the next hand goes up); the blind one, sampling
  // the marginal distribution of head turns, is not better than no motion at all (measured: 41% worse).
  EXPECT_LT(informed.policy_ade, 0.88 * informed.no_motion_ade) << informed.report;
  EXPECT_GT(blind.policy_ade, blind.no_motion_ade) << blind.report;
  if (!std::getenv("DF_KEEP_TEST_DIR")) fs::remove_all(dir);
}
