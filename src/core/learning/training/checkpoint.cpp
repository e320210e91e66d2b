#include "diffusion_facilitator/core/learning/training/checkpoint.h"

#include <cstdio>
#include <filesystem>
#include <fstream>

#include <torch/torch.h>
#include <yaml-cpp/yaml.h>

#include "diffusion_facilitator/core/config/config_node.h"
#include "diffusion_facilitator/core/config/yaml_field.h"
#include "diffusion_facilitator/core/errors.h"

namespace diffusion_facilitator {
namespace {

namespace fs = std::filesystem;
constexpr const char* kManifest = "checkpoint.yaml";
constexpr const char* kFormat = "diffusion_facilitator_checkpoint";

std::string epochFile(const std::string& stem, int epoch) {
  char name[64];
  std::snprintf(name, sizeof(name), "%s_e%04d.pt", stem.c_str(), epoch);
  return name;
}

template <typename T>
T field(const YAML::Node& node, const std::string& key, const std::string& where) {
  return requiredField<T>(node, key, where);
}

}  // namespace

bool hasCheckpoint(const std::string& folder) { return fs::is_regular_file(fs::path(folder) / kManifest); }

CheckpointInfo readCheckpointInfo(const std::string& folder) {
  const std::string where = (fs::path(folder) / kManifest).string();
  if (!fs::is_directory(folder)) throw FormatError(folder + ": checkpoint folder does not exist");
  if (!hasCheckpoint(folder)) throw FormatError(where + ": no checkpoint manifest (not a checkpoint folder?)");
  YAML::Node root;
  try {
    root = YAML::LoadFile(where);
  } catch (const YAML::Exception& e) {
    throw FormatError(where + ": not valid YAML (" + e.what() + "); the file is corrupt or truncated");
  }
  if (!root.IsMap() || !root["format"] || root["format"].as<std::string>("") != kFormat)
    throw FormatError(where + ": not a diffusion_facilitator checkpoint manifest");
  CheckpointInfo c;
  c.format_version = field<std::int64_t>(root, "format_version", where);
  if (c.format_version != kCheckpointFormatVersion)
    throw FormatError(where + ": checkpoint format version " + std::to_string(c.format_version) +
                      ", but this software reads version " + std::to_string(kCheckpointFormatVersion) +
                      " (action chunks and observation specs); retrain it with train_policy on a dataset rebuilt by "
                      "build_dataset");
  c.software_version = field<std::string>(root, "software_version", where);
  c.spec = ObservationSpec::fromYaml(root["observation_spec"], where);
  if (!root["model"] || !root["model"].IsMap()) throw FormatError(where + ": 'model' is missing");
  try {
    YAML::Emitter e;
    e << root["model"];
    c.model = PolicyNetworkConfig::fromConfig(ConfigNode::fromString(e.c_str(), where));
    c.model.configureFor(c.spec);
  } catch (const ConfigError& e) {
    throw FormatError(where + ": model section: " + e.what());
  }
  c.normalization = ActionNormalization::fromYaml(root["normalization"], where);
  if (c.normalization.dims() != static_cast<std::size_t>(c.spec.actionDim()))
    throw FormatError(where + ": the observation spec and the normalisation statistics do not agree");
  if (root["rest_pose"]) c.rest_pose = RestPose::fromYaml(root["rest_pose"], where);
  const YAML::Node t = root["training"];
  if (!t || !t.IsMap()) throw FormatError(where + ": 'training' is missing");
  c.epochs_done = field<int>(t, "epochs_done", where);
  c.epochs_total = field<int>(t, "epochs_total", where);
  c.steps = field<std::int64_t>(t, "steps", where);
  c.training_seconds = field<double>(t, "seconds", where);
  c.epoch_losses = field<std::vector<double>>(t, "epoch_losses", where);
  c.seed = field<std::uint64_t>(t, "seed", where);
  c.dataset = field<std::string>(t, "dataset", where);
  c.resolved_config = field<std::string>(root, "config", where);
  const YAML::Node f = root["files"];
  if (!f || !f.IsMap()) throw FormatError(where + ": 'files' is missing");
  c.weights_file = field<std::string>(f, "weights", where);
  c.weights_bytes = field<std::uint64_t>(f, "weights_bytes", where);
  c.optimizer_file = f["optimizer"] ? field<std::string>(f, "optimizer", where) : "";
  c.optimizer_bytes = f["optimizer_bytes"] ? field<std::uint64_t>(f, "optimizer_bytes", where) : 0;
  const fs::path weights = fs::path(folder) / c.weights_file;
  if (!fs::is_regular_file(weights)) throw FormatError(weights.string() + ": weights file named by the manifest is missing");
  if (fs::file_size(weights) != c.weights_bytes)
    throw FormatError(weights.string() + ": has " + std::to_string(fs::file_size(weights)) + " bytes, the manifest says " +
                      std::to_string(c.weights_bytes) + " (truncated or replaced)");
  return c;
}

void writeCheckpoint(const std::string& folder, CheckpointInfo& info, PolicyNetwork& network,
                     torch::optim::Optimizer* optimizer) {
  fs::create_directories(folder);
  const fs::path root(folder);
  std::vector<std::string> old_files;
  if (hasCheckpoint(folder)) {
    try {
      const CheckpointInfo old = readCheckpointInfo(folder);
      old_files = {old.weights_file, old.optimizer_file};
    } catch (const FormatError&) {
      // An unreadable old manifest is simply replaced.
    }
  }
  auto saveAtomically = [&](const std::string& name, const std::function<void(const std::string&)>& save) {
    const fs::path tmp = root / (name + ".tmp");
    save(tmp.string());
    const std::uint64_t bytes = fs::file_size(tmp);
    fs::rename(tmp, root / name);
    return bytes;
  };
  info.weights_file = epochFile("model", info.epochs_done);
  info.weights_bytes = saveAtomically(info.weights_file, [&](const std::string& p) { torch::save(network, p); });
  if (optimizer) {
    info.optimizer_file = epochFile("optimizer", info.epochs_done);
    info.optimizer_bytes = saveAtomically(info.optimizer_file, [&](const std::string& p) { torch::save(*optimizer, p); });
  } else {
    info.optimizer_file.clear();
    info.optimizer_bytes = 0;
  }

  YAML::Emitter out;
  out << YAML::BeginMap;
  out << YAML::Key << "format" << YAML::Value << kFormat;
  out << YAML::Key << "format_version" << YAML::Value << info.format_version;
  out << YAML::Key << "software_version" << YAML::Value << info.software_version;
  out << YAML::Key << "observation_spec" << YAML::Value << info.spec.toYaml();
  out << YAML::Key << "model" << YAML::Value << YAML::Load(info.model.toYaml());
  out << YAML::Key << "normalization" << YAML::Value << info.normalization.toYaml();
  if (!info.rest_pose.empty()) out << YAML::Key << "rest_pose" << YAML::Value << info.rest_pose.toYaml();
  out << YAML::Key << "training" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "epochs_done" << YAML::Value << info.epochs_done;
  out << YAML::Key << "epochs_total" << YAML::Value << info.epochs_total;
  out << YAML::Key << "steps" << YAML::Value << info.steps;
  out << YAML::Key << "seconds" << YAML::Value << info.training_seconds;
  out << YAML::Key << "epoch_losses" << YAML::Value << YAML::Flow << info.epoch_losses;
  out << YAML::Key << "seed" << YAML::Value << info.seed;
  out << YAML::Key << "dataset" << YAML::Value << info.dataset;
  out << YAML::EndMap;
  out << YAML::Key << "config" << YAML::Value << YAML::Literal << info.resolved_config;
  out << YAML::Key << "files" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "weights" << YAML::Value << info.weights_file;
  out << YAML::Key << "weights_bytes" << YAML::Value << info.weights_bytes;
  if (!info.optimizer_file.empty()) {
    out << YAML::Key << "optimizer" << YAML::Value << info.optimizer_file;
    out << YAML::Key << "optimizer_bytes" << YAML::Value << info.optimizer_bytes;
  }
  out << YAML::EndMap;
  out << YAML::EndMap;
  const fs::path tmp = root / (std::string(kManifest) + ".tmp");
  {
    std::ofstream f(tmp, std::ios::trunc);
    f << out.c_str() << "\n";
    if (!f.flush()) throw FormatError(tmp.string() + ": write failed (disk full?)");
  }
  fs::rename(tmp, root / kManifest);
  // Only now is the previous set unreferenced.
  for (const std::string& name : old_files)
    if (!name.empty() && name != info.weights_file && name != info.optimizer_file) {
      std::error_code ec;
      fs::remove(root / name, ec);
    }
}

void loadCheckpointWeights(const std::string& folder, const CheckpointInfo& info, PolicyNetwork& network,
                           torch::optim::Optimizer* optimizer) {
  const fs::path weights = fs::path(folder) / info.weights_file;
  try {
    torch::load(network, weights.string());
  } catch (const c10::Error& e) {
    throw FormatError(weights.string() + ": cannot load the weights (corrupt file, or sizes that do not match the "
                      "manifest's model section): " + std::string(e.what_without_backtrace()));
  }
  if (!optimizer) return;
  if (info.optimizer_file.empty()) throw FormatError(folder + ": the checkpoint holds no optimiser state to resume from");
  const fs::path opt = fs::path(folder) / info.optimizer_file;
  if (!fs::is_regular_file(opt) || fs::file_size(opt) != info.optimizer_bytes)
    throw FormatError(opt.string() + ": optimiser state missing or truncated");
  try {
    torch::load(*optimizer, opt.string());
  } catch (const c10::Error& e) {
    throw FormatError(opt.string() + ": cannot load the optimiser state: " + std::string(e.what_without_backtrace()));
  }
}

}  // namespace diffusion_facilitator
