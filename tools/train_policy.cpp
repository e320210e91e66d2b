// train_policy: a dataset file -> a checkpoint folder.
//   train_policy --dataset FILE.h5 --checkpoint DIR [--config config/learning.yaml] [--set key=value]...
//                [--resume] [--device cpu|cuda] [--epochs N]
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include <c10/util/Exception.h>

#include "diffusion_facilitator/core/config/config_node.h"
#include "diffusion_facilitator/core/dataset/hdf5_dataset.h"
#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/learning/model/policy_network.h"
#include "diffusion_facilitator/core/learning/training/trainer.h"

using namespace diffusion_facilitator;

namespace {
void usage() {
  std::cerr << "usage: train_policy --dataset FILE.h5 --checkpoint DIR [--config FILE] [--set section.key=value]...\n"
               "                    [--resume] [--device cpu|cuda|cuda:N] [--epochs N]\n"
               "  Trains the diffusion policy (or, with --set model.kind=mse, the regression baseline). A checkpoint\n"
               "  is written atomically after every epoch; --resume continues an interrupted run.\n";
}
}  // namespace

int main(int argc, char** argv) {
  std::string dataset_path, folder, config_path;
  std::vector<std::string> overrides;
  bool resume = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::cerr << "train_policy: " << a << " needs a value\n";
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--dataset") dataset_path = next();
    else if (a == "--checkpoint") folder = next();
    else if (a == "--config") config_path = next();
    else if (a == "--set") overrides.push_back(next());
    else if (a == "--device") overrides.push_back("training.device=" + next());
    else if (a == "--epochs") overrides.push_back("training.epochs=" + next());
    else if (a == "--resume") resume = true;
    else if (a == "--help" || a == "-h") { usage(); return 0; }
    else { std::cerr << "train_policy: unknown argument '" << a << "'\n"; usage(); return 2; }
  }
  if (dataset_path.empty() || folder.empty()) { usage(); return 2; }
  try {
    ConfigNode config = config_path.empty() ? ConfigNode() : ConfigNode::loadFile(config_path);
    config.applyOverrides(overrides);
    config.rejectUnknownKeys({"dataset", "model", "training", "evaluation"});
    const DatasetReader dataset(dataset_path);
    const auto& meta = dataset.metadata();
    const PolicyNetworkConfig model =
        PolicyNetworkConfig::fromConfig(config.child("model"), 2 * static_cast<int64_t>(meta.joints.size()));
    const TrainerOptions options = TrainerOptions::fromConfig(config.child("training"));
    std::cerr << "dataset " << dataset_path << ": " << meta.train_count << " training rows, "
              << conditioningName(meta.conditioning) << ", " << meta.joints.size() << " joints; "
              << policyKindName(model.kind) << " model, " << options.epochs << " epochs on " << options.device << "\n";
    Trainer trainer(dataset, model, options, folder, config.dump());
    const TrainingResult r = trainer.run(resume, &std::cerr);
    std::printf("checkpoint %s: %d epochs, %lld steps, final epoch loss %.5f, training time %.1f s\n", folder.c_str(),
                r.epochs_done, static_cast<long long>(r.steps), r.epoch_losses.empty() ? 0.0 : r.epoch_losses.back(),
                r.training_seconds);
    return 0;
  } catch (const Error& e) {
    std::cerr << "\ntrain_policy: " << e.what() << "\n";
    return 1;
  } catch (const c10::Error& e) {
    std::cerr << "\ntrain_policy: libtorch error: " << e.what_without_backtrace() << "\n";
    return 1;
  }
}
