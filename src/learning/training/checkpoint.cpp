#include "diffusion_facilitator/learning/training/checkpoint.h"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <regex>
#include <sstream>
#include <utility>
#include <vector>

#include <torch/torch.h>
#include <yaml-cpp/yaml.h>

#include "diffusion_facilitator/core/config/config_node.h"
#include "diffusion_facilitator/core/config/output_path.h"
#include "diffusion_facilitator/core/config/yaml_field.h"
#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/pose/sha256.h"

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

// The files a save may create: model_eNNNN.pt, optimizer_eNNNN.pt, training_eNNNN.pt, their .tmp, and the
// manifest's .tmp.
bool isOurFile(const std::string& name) {
  static const std::regex pattern(R"((model|optimizer|training)_e[0-9]+\.pt(\.tmp)?|checkpoint\.yaml\.tmp)");
  return std::regex_match(name, pattern);
}

// The cause named only when errno, libtorch's text or the folder's file system says it (a read-only folder
// is not a full disk). libtorch often loses errno, hence the look at the file system.
// saved_errno < 0: the message already says why (writeFileAtomically's).
std::string describeFailure(const std::string& message, int saved_errno, const std::string& folder) {
  if (saved_errno < 0) return message;
  if (saved_errno != 0 && message.find(std::strerror(saved_errno)) != std::string::npos) return message;  // said
  return message + writeFailureHint(saved_errno, message, folder);
}

// Throws FormatError naming `path` when its sha256 is not the manifest's. An empty `expected` (a manifest
// written before checksums were recorded) skips the check: such checkpoints keep loading, with the size check only.
void verifySha256(const fs::path& path, const std::string& expected, const std::string& what) {
  if (expected.empty()) return;
  const std::string got = sha256FileHex(path.string());
  if (got != expected)
    throw FormatError(path.string() + ": " + what + " file is corrupt: its sha256 is " + got + ", the manifest says " +
                      expected + " (damaged on disk or in a copy; restore it or retrain)");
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
  if (const YAML::Node v = t["validation"]) {
    if (!v.IsSequence()) throw FormatError(where + ": training.validation must be a list");
    for (const YAML::Node& e : v)
      c.validation.push_back({field<int>(e, "epoch", where), field<double>(e, "held_out", where),
                              field<double>(e, "held_out_mean_head", where), field<double>(e, "training", where),
                              field<double>(e, "training_mean_head", where)});
  }
  if (const YAML::Node b = t["best_epoch"]) {
    c.best_epoch_part = field<std::string>(b, "of", where);
    c.best_epoch = field<int>(b, "epoch", where);
    // The selecting dataset's identity; absent, the check that scores are held out is skipped.
    if (b["dataset"]) {
      c.best_epoch_dataset = field<std::string>(b, "dataset", where);
      c.best_epoch_session = field<std::string>(b, "session", where);
      c.best_epoch_seed = field<std::uint64_t>(b, "seed", where);
      c.best_epoch_frames = field<std::int64_t>(b, "frames", where);
    }
    if (c.best_epoch < 1 || c.best_epoch > c.epochs_done)
      throw FormatError(where + ": training.best_epoch.epoch " + std::to_string(c.best_epoch) + " is not one of the " +
                        std::to_string(c.epochs_done) + " epochs done");
  }
  c.seed = field<std::uint64_t>(t, "seed", where);
  c.dataset = field<std::string>(t, "dataset", where);
  // Absent in checkpoints made before the dataset's identity was recorded (the resume check is then skipped).
  if (t["dataset_session"]) c.dataset_session = field<std::string>(t, "dataset_session", where);
  if (t["dataset_seed"]) c.dataset_seed = field<std::uint64_t>(t, "dataset_seed", where);
  if (t["dataset_frames"]) c.dataset_frames = field<std::int64_t>(t, "dataset_frames", where);
  c.resolved_config = field<std::string>(root, "config", where);
  const YAML::Node f = root["files"];
  if (!f || !f.IsMap()) throw FormatError(where + ": 'files' is missing");
  c.weights_file = field<std::string>(f, "weights", where);
  c.weights_bytes = field<std::uint64_t>(f, "weights_bytes", where);
  c.optimizer_file = f["optimizer"] ? field<std::string>(f, "optimizer", where) : "";
  c.optimizer_bytes = f["optimizer_bytes"] ? field<std::uint64_t>(f, "optimizer_bytes", where) : 0;
  // Absent in manifests written before checksums were recorded: those still load, with the size check only
  // (refusing them would strand every existing checkpoint of this format; the size check still catches
  // truncation, and loadCheckpointWeights then checks what it can).
  c.weights_sha256 = f["weights_sha256"] ? field<std::string>(f, "weights_sha256", where) : "";
  c.optimizer_sha256 = f["optimizer_sha256"] ? field<std::string>(f, "optimizer_sha256", where) : "";
  if (f["training_weights"]) {
    c.training_weights_file = field<std::string>(f, "training_weights", where);
    c.training_weights_bytes = field<std::uint64_t>(f, "training_weights_bytes", where);
    c.training_weights_sha256 = field<std::string>(f, "training_weights_sha256", where);
  }
  const fs::path weights = fs::path(folder) / c.weights_file;
  if (!fs::is_regular_file(weights))
    throw FormatError(weights.string() + ": weights file named by the manifest is missing");
  if (fs::file_size(weights) != c.weights_bytes)
    throw FormatError(weights.string() + ": has " + std::to_string(fs::file_size(weights)) +
                      " bytes, the manifest says " + std::to_string(c.weights_bytes) + " (truncated or replaced)");
  return c;
}

void writeCheckpoint(const std::string& folder, CheckpointInfo& info, PolicyNetwork& network,
                     torch::optim::Optimizer* optimizer, PolicyNetwork* training_network) {
  const fs::path root(folder);
  std::vector<std::string> old_files;
  std::vector<fs::path> made;  // temporaries and renamed files of this call, removed if it fails
  auto fail = [&](const std::string& message, int saved_errno) {
    for (const fs::path& p : made) {
      std::error_code ec;
      if (fs::is_regular_file(fs::symlink_status(p, ec))) fs::remove(p, ec);
    }
    return FormatError(folder + ": cannot save the checkpoint of epoch " + std::to_string(info.epochs_done) + ": " +
                       describeFailure(message, saved_errno, folder) + "; the previous checkpoint is unchanged");
  };
  {
    std::error_code ec;
    fs::create_directories(root, ec);
    if (ec) throw fail(ec.message(), ec.value());
  }
  if (hasCheckpoint(folder)) {
    try {
      const CheckpointInfo old = readCheckpointInfo(folder);
      old_files = {old.weights_file, old.optimizer_file, old.training_weights_file};
    } catch (const FormatError&) {
      // An unreadable old manifest is simply replaced.
    }
  }
  auto isOld = [&](const std::string& name) {
    return std::find(old_files.begin(), old_files.end(), name) != old_files.end();
  };
  // Serialises in memory, then writes `name` atomically (through `name`.tmp, replacing a leftover of an
  // earlier failed save of this epoch). Not torch::save to a file: libtorch 1.13's zip writer throws from
  // its destructor when a write fails (a full disk), which terminates the process; in memory it cannot
  // fail that way, and writeFileAtomically checks every write.
  auto saveAtomically = [&](const std::string& name, const std::function<void(std::ostream&)>& save,
                            std::string& sha256) {
    std::string bytes;
    try {
      std::ostringstream buffer;
      save(buffer);
      bytes = buffer.str();
    } catch (const c10::Error& e) {
      throw fail(e.what_without_backtrace(), 0);
    }
    try {
      writeFileAtomically((root / name).string(), bytes);  // checked writes; its temporary removed on failure
    } catch (const FormatError& e) {
      throw fail(e.what(), -1);
    }
    sha256 = sha256Hex(bytes);
    // The old manifest's own files are never removed on failure (only when re-saving the same epoch would
    // this name be one of them).
    if (!isOld(name)) made.push_back(root / name);
    return static_cast<std::uint64_t>(bytes.size());
  };
  info.weights_file = epochFile("model", info.epochs_done);
  info.weights_bytes = saveAtomically(
      info.weights_file, [&](std::ostream& out) { torch::save(network, out); }, info.weights_sha256);
  if (optimizer) {
    info.optimizer_file = epochFile("optimizer", info.epochs_done);
    info.optimizer_bytes = saveAtomically(
        info.optimizer_file, [&](std::ostream& out) { torch::save(*optimizer, out); }, info.optimizer_sha256);
  } else {
    info.optimizer_file.clear();
    info.optimizer_bytes = 0;
    info.optimizer_sha256.clear();
  }
  if (training_network) {
    info.training_weights_file = epochFile("training", info.epochs_done);
    info.training_weights_bytes = saveAtomically(
        info.training_weights_file, [&](std::ostream& out) { torch::save(*training_network, out); },
        info.training_weights_sha256);
  } else {
    info.training_weights_file.clear();
    info.training_weights_bytes = 0;
    info.training_weights_sha256.clear();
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
  if (!info.validation.empty()) {
    out << YAML::Key << "validation" << YAML::Value << YAML::BeginSeq;
    for (const EpochValidation& e : info.validation)
      out << YAML::Flow << YAML::BeginMap << YAML::Key << "epoch" << YAML::Value << e.epoch << YAML::Key << "held_out"
          << YAML::Value << e.held_out << YAML::Key << "held_out_mean_head" << YAML::Value << e.held_out_mean_head
          << YAML::Key << "training" << YAML::Value << e.training << YAML::Key << "training_mean_head" << YAML::Value
          << e.training_mean_head << YAML::EndMap;
    out << YAML::EndSeq;
  }
  if (info.best_epoch > 0)
    out << YAML::Key << "best_epoch" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "of" << YAML::Value
        << info.best_epoch_part << YAML::Key << "epoch" << YAML::Value << info.best_epoch << YAML::Key << "dataset"
        << YAML::Value << info.best_epoch_dataset << YAML::Key << "session" << YAML::Value << info.best_epoch_session
        << YAML::Key << "seed" << YAML::Value << info.best_epoch_seed << YAML::Key << "frames" << YAML::Value
        << info.best_epoch_frames << YAML::EndMap;
  out << YAML::Key << "seed" << YAML::Value << info.seed;
  out << YAML::Key << "dataset" << YAML::Value << info.dataset;
  if (!info.dataset_session.empty() || info.dataset_frames > 0) {
    out << YAML::Key << "dataset_session" << YAML::Value << info.dataset_session;
    out << YAML::Key << "dataset_seed" << YAML::Value << info.dataset_seed;
    out << YAML::Key << "dataset_frames" << YAML::Value << info.dataset_frames;
  }
  out << YAML::EndMap;
  out << YAML::Key << "config" << YAML::Value << YAML::Literal << info.resolved_config;
  out << YAML::Key << "files" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "weights" << YAML::Value << info.weights_file;
  out << YAML::Key << "weights_bytes" << YAML::Value << info.weights_bytes;
  out << YAML::Key << "weights_sha256" << YAML::Value << info.weights_sha256;
  if (!info.optimizer_file.empty()) {
    out << YAML::Key << "optimizer" << YAML::Value << info.optimizer_file;
    out << YAML::Key << "optimizer_bytes" << YAML::Value << info.optimizer_bytes;
    out << YAML::Key << "optimizer_sha256" << YAML::Value << info.optimizer_sha256;
  }
  if (!info.training_weights_file.empty()) {
    out << YAML::Key << "training_weights" << YAML::Value << info.training_weights_file;
    out << YAML::Key << "training_weights_bytes" << YAML::Value << info.training_weights_bytes;
    out << YAML::Key << "training_weights_sha256" << YAML::Value << info.training_weights_sha256;
  }
  out << YAML::EndMap;
  out << YAML::EndMap;
  try {
    writeFileAtomically((root / kManifest).string(), std::string(out.c_str()) + "\n");
  } catch (const FormatError& e) {
    throw fail(e.what(), -1);
  }
  // Only now is the previous set unreferenced. Also sweep leftovers of earlier failed or killed saves: files
  // of ours that the new manifest does not name (nothing reads them).
  std::error_code ec;
  for (fs::directory_iterator it(root, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name == info.weights_file || name == info.optimizer_file || name == info.training_weights_file ||
        !(isOurFile(name) || isOld(name)))
      continue;
    std::error_code rm;
    if (fs::is_regular_file(it->symlink_status(rm))) fs::remove(it->path(), rm);
  }
}

namespace {

// Loads `file` of the checkpoint in `folder` into `network`, after checking its size and sha256; the stored
// shapes must be those the network's settings make.
void loadWeightsFile(const std::string& folder, const std::string& file, std::uint64_t bytes, const std::string& sha256,
                     PolicyNetwork& network) {
  const fs::path weights = fs::path(folder) / file;
  if (!fs::is_regular_file(weights) || fs::file_size(weights) != bytes)
    throw FormatError(weights.string() + ": weights file missing or truncated (the manifest says " +
                      std::to_string(bytes) + " bytes)");
  verifySha256(weights, sha256, "weights");
  // torch::load replaces each tensor with the stored one whatever its shape, so weights made with other
  // sizes (an edited model section in checkpoint.yaml) would load and fail later inside libtorch with an
  // internal assertion. The shapes the manifest's settings make are compared after loading.
  std::vector<std::pair<std::string, std::vector<int64_t>>> expected;
  for (const auto& item : network->named_parameters()) expected.emplace_back(item.key(), item.value().sizes().vec());
  for (const auto& item : network->named_buffers()) expected.emplace_back(item.key(), item.value().sizes().vec());
  try {
    torch::load(network, weights.string());
  } catch (const c10::Error& e) {
    throw FormatError(weights.string() +
                      ": cannot load the weights (corrupt file, or sizes that do not match the "
                      "manifest's model section): " +
                      std::string(e.what_without_backtrace()));
  }
  auto shapeText = [](const std::vector<int64_t>& shape) {
    std::string t = "[";
    for (std::size_t i = 0; i < shape.size(); ++i) t += (i ? ", " : "") + std::to_string(shape[i]);
    return t + "]";
  };
  const auto parameters = network->named_parameters();
  const auto buffers = network->named_buffers();
  for (const auto& [name, shape] : expected) {
    const torch::Tensor* loaded = parameters.find(name);
    if (!loaded) loaded = buffers.find(name);
    if (loaded && loaded->sizes().vec() == shape) continue;
    throw FormatError(weights.string() + ": the weights do not fit the model settings of " +
                      (fs::path(folder) / kManifest).string() + ": " + name + " is stored as " +
                      (loaded ? shapeText(loaded->sizes().vec()) : std::string("missing")) + ", the settings make " +
                      shapeText(shape) + " (was the model section edited? restore it or retrain)");
  }
}

}  // namespace

void loadCheckpointWeights(const std::string& folder, const CheckpointInfo& info, PolicyNetwork& network,
                           torch::optim::Optimizer* optimizer) {
  loadWeightsFile(folder, info.weights_file, info.weights_bytes, info.weights_sha256, network);
  if (!optimizer) return;
  if (info.optimizer_file.empty())
    throw FormatError(folder + ": the checkpoint holds no optimiser state to resume from");
  const fs::path opt = fs::path(folder) / info.optimizer_file;
  if (!fs::is_regular_file(opt) || fs::file_size(opt) != info.optimizer_bytes)
    throw FormatError(opt.string() + ": optimiser state missing or truncated");
  verifySha256(opt, info.optimizer_sha256, "optimiser state");
  try {
    torch::load(*optimizer, opt.string());
  } catch (const c10::Error& e) {
    throw FormatError(opt.string() + ": cannot load the optimiser state: " + std::string(e.what_without_backtrace()));
  }
}

void loadTrainingWeights(const std::string& folder, const CheckpointInfo& info, PolicyNetwork& network) {
  if (info.training_weights_file.empty())
    loadWeightsFile(folder, info.weights_file, info.weights_bytes, info.weights_sha256, network);
  else
    loadWeightsFile(folder, info.training_weights_file, info.training_weights_bytes, info.training_weights_sha256,
                    network);
}

}  // namespace diffusion_facilitator
