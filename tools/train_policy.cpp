// train_policy: a dataset file -> a checkpoint folder.
//   train_policy --dataset FILE.h5 --checkpoint DIR [--config config/learning.yaml] [--set key=value]...
//                [--resume] [--device cpu|cuda] [--epochs N] [--held-out-dataset FILE.h5]
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>

#include "diffusion_facilitator/core/config/command_line.h"
#include "diffusion_facilitator/core/config/config_node.h"
#include "diffusion_facilitator/core/config/output_path.h"
#include "diffusion_facilitator/core/dataset/hdf5_dataset.h"
#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/learning/model/policy_network.h"
#include "diffusion_facilitator/learning/tool/libtorch_errors.h"
#include "diffusion_facilitator/learning/training/trainer.h"

using namespace diffusion_facilitator;

namespace {

int trainPolicy(int argc, char** argv) {
  CommandLine cli(
      "train_policy",
      "Trains the diffusion policy (or, with --set model.kind=mse, the regression baseline). A checkpoint\n"
      "is written atomically after every epoch; --resume continues an interrupted run.",
      {{"dataset", "dataset file (.h5) made by build_dataset", ""},
       {"checkpoint", "checkpoint folder to write", ""},
       {"held-out-dataset",
        "a dataset of other sessions (same observation spec) whose rows the loss probe scores after every "
        "epoch, instead of the dataset's eval split (training.validation_rows); with training.best_epoch it "
        "also picks the served epoch, so give it a validation session, not one you score on",
        ""},
       {"config", "learning configuration, e.g. config/learning.yaml (default: the built-in settings)", ""},
       {"set", "override a setting, section.key=value (repeatable), e.g. --set model.kind=mse", ""},
       {"resume", "continue the run already in the checkpoint folder", "", true},
       {"device", "cpu, cuda or cuda:N; the same as --set training.device=VALUE", "", false, "training.device"},
       {"epochs", "number of epochs; the same as --set training.epochs=VALUE", "", false, "training.epochs"}});
  if (!cli.parse(argc, argv)) return 0;
  const std::string dataset_path = cli.require("dataset");
  const std::string folder = cli.require("checkpoint");
  ConfigNode config = cli.config();
  config.rejectUnknownKeys({"dataset", "model", "training", "evaluation"});
  const DatasetReader dataset(dataset_path);
  const std::string held_out_path = cli.get("held-out-dataset");
  std::optional<DatasetReader> held_out;
  if (!held_out_path.empty()) held_out.emplace(held_out_path);
  const auto& meta = dataset.metadata();
  const PolicyNetworkConfig model = PolicyNetworkConfig::fromConfig(config.child("model"));
  const TrainerOptions options = TrainerOptions::fromConfig(config.child("training"));
  // Settings and dataset checked, the folder is made before any training: one that cannot be made would
  // otherwise be found after the first epoch. A run that fails before its first save removes the folder
  // it made (a refused run leaves nothing behind).
  const bool folder_existed = std::filesystem::exists(folder);
  std::error_code made;
  std::filesystem::create_directories(folder, made);
  if (made || !std::filesystem::is_directory(folder))
    throw FormatError(folder + ": cannot create the checkpoint folder" + (made ? " (" + made.message() + ")" : "") +
                      writeFailureHint(made.value(), "", folder) + "; nothing was trained");
  struct RemoveIfLeftEmpty {
    std::string path;
    bool keep = false;
    ~RemoveIfLeftEmpty() {
      std::error_code ec;
      if (!keep && std::filesystem::is_empty(path, ec) && !ec) std::filesystem::remove(path, ec);
    }
  } made_folder{folder, folder_existed};
  std::cerr << "dataset " << dataset_path << ": " << meta.train_count << " training samples, "
            << conditioningName(meta.spec.conditioning) << ", " << meta.spec.joints.size() << " joints, horizon "
            << meta.spec.horizon << ", history " << meta.spec.history << "; " << policyKindName(model.kind)
            << " model, " << options.epochs << " epochs on " << options.device << "\n";
  Trainer trainer(dataset, model, options, folder, config.dump(), held_out ? &*held_out : nullptr);
  TrainingResult r;
  try {
    r = trainer.run(cli.flag("resume"), &std::cerr);
  } catch (...) {
    std::cerr << "\n";  // the progress line ends in '\r': the error message gets a line of its own
    throw;
  }
  std::printf("checkpoint %s: %d epochs, %lld steps, final epoch loss %.5f, training time %.1f s\n", folder.c_str(),
              r.epochs_done, static_cast<long long>(r.steps), r.epoch_losses.empty() ? 0.0 : r.epoch_losses.back(),
              r.training_seconds);
  if (!r.validation.empty()) {
    const EpochValidation& v = r.validation.back();
    std::printf("loss probe of epoch %d: held-out %.5f, training %.5f", v.epoch, v.held_out, v.training);
    if (model.mean_residual) std::printf(" (the mean head's: %.5f, %.5f)", v.held_out_mean_head, v.training_mean_head);
    std::printf("\n");
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) { return runTool("train_policy", withLibtorchErrors<trainPolicy>, argc, argv); }
