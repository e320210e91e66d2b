#include "diffusion_facilitator/learning/training/trainer.h"
#include "diffusion_facilitator/core/config/software_version.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <ostream>
#include <random>

#include <torch/torch.h>

#include "diffusion_facilitator/core/config/config_node.h"
#include "diffusion_facilitator/core/config/field_table.h"
#include "diffusion_facilitator/core/dataset/dataset_sessions.h"
#include "diffusion_facilitator/core/dataset/facilitator_lag.h"
#include "diffusion_facilitator/core/dataset/hdf5_dataset.h"
#include "diffusion_facilitator/core/dataset/motion_oversampling.h"
#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/learning/training/batch_tensors.h"
#include "diffusion_facilitator/learning/training/best_epoch.h"
#include "diffusion_facilitator/learning/training/checkpoint.h"
#include "diffusion_facilitator/learning/training/own_motion_dropout.h"
#include "diffusion_facilitator/learning/training/speaking_state_labels.h"
#include "diffusion_facilitator/learning/training/validation_loss.h"
#include "diffusion_facilitator/learning/training/weight_average.h"

namespace diffusion_facilitator {
namespace {

using Clock = std::chrono::steady_clock;

std::string formatDuration(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "--";
  const long s = std::lround(seconds);
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
  return buf;
}

void shuffleRows(std::vector<std::int64_t>& rows, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  for (std::size_t i = rows.size(); i > 1; --i) std::swap(rows[i - 1], rows[rng() % i]);
}

}  // namespace

namespace {

// The `training:` section, declared once.
const FieldTable<TrainerOptions>& trainerFields() {
  using O = TrainerOptions;
  static const auto table =
      FieldTable<O>()
          .integer<int>("epochs", &O::epochs, 1, 100000)
          .integer<int>("batch_size", &O::batch_size, 2, 65536)
          .number("learning_rate", &O::learning_rate, 1e-9, 1.0)
          .flag("cosine_decay", &O::cosine_decay)
          .integer<std::uint64_t>("seed", &O::seed, 0, INT64_MAX)
          .text("device", &O::device)
          .integer<int>("threads", &O::threads, 0, 256)
          .integer<std::int64_t>("max_steps_per_epoch", &O::max_steps_per_epoch, 0, INT64_MAX)
          .integer<int>("epochs_this_run", &O::epochs_this_run, 0, 100000)
          .number("max_grad_norm", &O::max_grad_norm, 0.0, 1e9)
          .number("ema_decay", &O::ema_decay, 0.0, 0.999999)
          .number("oversample_moving_fraction", &O::oversample_moving_fraction, 0.0, 1.0)
          .integer<int>("oversample_moving_repeats", &O::oversample_moving_repeats, 1, 1000)
          .text("oversample_moving_by", &O::oversample_moving_by, {"travel", "unexplained_travel", "head_travel"})
          .integer<int>("oversample_invitation_repeats", &O::oversample_invitation_repeats, 1, 1000)
          .number("own_motion_dropout", &O::own_motion_dropout, 0.0, 1.0)
          .number("facilitator_lag_share", &O::facilitator_lag_share, 0.0, 1.0)
          .integer<int>("facilitator_max_lag_frames", &O::facilitator_max_lag_frames, 1, 300)
          .text("mean_loss_rows", &O::mean_loss_rows, {"all", "lagged"})
          .integer<std::int64_t>("validation_rows", &O::validation_rows, 0, INT64_MAX)
          .text("best_epoch", &O::best_epoch, {"none", "network", "mean_head"})
          .number("progress_interval_s", &O::progress_interval_s, 0.0, 3600.0);
  return table;
}

}  // namespace

TrainerOptions TrainerOptions::fromConfig(const ConfigNode& c) {
  TrainerOptions o = trainerFields().read(c);
  if (o.device != "cpu" && o.device.rfind("cuda", 0) != 0)
    throw ConfigError("training.device: allowed values are cpu, cuda, cuda:N; got '" + o.device + "'");
  return o;
}

// The rest pose of the facilitator of the training split's frames (the robot's starting pose in closed loop).
RestPose trainingRestPose(const DatasetReader& dataset) {
  const DatasetFrames& frames = dataset.frames();
  std::vector<Body25Pose> poses;
  for (std::int64_t f = 0; f < frames.count; ++f) {
    if (frames.split[static_cast<std::size_t>(f)] != 0) continue;
    const PeopleFrame people = frames.people(f);
    if (const Person* facilitator = people.facilitator()) poses.push_back(facilitator->keypoints);
  }
  try {
    return estimateRestPose(poses, EquirectGeometry(frames.image_width, frames.image_height),
                            dataset.spec().min_confidence);
  } catch (const InputError& e) {
    throw InputError(dataset.path() + ": no rest pose for the checkpoint: the training frames show no facilitator (" +
                     e.what() + ")");
  }
}

// The keypoint inputs' mean and std over the training rows, for a network that standardises them.
void setInputStatistics(PolicyNetwork& network, const DatasetReader& dataset, const std::vector<std::int64_t>& rows,
                        const BatchNormalizer& normalizer) {
  torch::NoGradGuard no_grad;
  torch::Tensor sum, sum_squares;
  constexpr std::size_t kRowsPerRead = 1024;
  for (std::size_t begin = 0; begin < rows.size(); begin += kRowsPerRead) {
    const std::vector<std::int64_t> part(
        rows.begin() + static_cast<std::ptrdiff_t>(begin),
        rows.begin() + static_cast<std::ptrdiff_t>(std::min(rows.size(), begin + kRowsPerRead)));
    const torch::Tensor x =
        network->keypointMotion(normalizer.toTensors(dataset.read(part), torch::kCPU).observation).to(torch::kDouble);
    sum = sum.defined() ? sum + x.sum(0) : x.sum(0);
    sum_squares = sum_squares.defined() ? sum_squares + x.pow(2).sum(0) : x.pow(2).sum(0);
  }
  const double n = static_cast<double>(rows.size());
  const torch::Tensor mean = sum / n;
  const torch::Tensor variance = (sum_squares / n - mean.pow(2)).clamp_min(0.0);
  network->setInputStatistics(mean.to(torch::kFloat), variance.sqrt().to(torch::kFloat));
}

double cosineLearningRate(double base, int epoch, int epochs) {
  return base * (1.0 + std::cos(M_PI * static_cast<double>(epoch) / static_cast<double>(epochs))) / 2.0;
}

Trainer::Trainer(const DatasetReader& dataset, const PolicyNetworkConfig& model, const TrainerOptions& options,
                 std::string checkpoint_folder, std::string resolved_config, const DatasetReader* held_out)
    : dataset_(dataset),
      held_out_(held_out),
      model_(model),
      options_(options),
      folder_(std::move(checkpoint_folder)),
      resolved_config_(std::move(resolved_config)) {}

TrainingResult Trainer::run(bool resume, std::ostream* progress) {
  const DatasetMetadata& meta = dataset_.metadata();
  const torch::Device device = resolveDevice(options_.device);
  if (options_.threads > 0) torch::set_num_threads(options_.threads);
  PolicyNetworkConfig model = model_;
  model.configureFor(meta.spec);
  if (options_.facilitator_lag_share > 0.0 && meta.spec.conditioning != Conditioning::kKeypoints)
    throw ConfigError("training.facilitator_lag_share needs the keypoints conditioning (" + dataset_.path() + " has " +
                      conditioningName(meta.spec.conditioning) + ")");
  if (options_.mean_loss_rows == "lagged" && (options_.facilitator_lag_share <= 0.0 || !model.mean_residual))
    throw ConfigError(
        "training.mean_loss_rows lagged needs training.facilitator_lag_share > 0 and "
        "model.mean_residual true (the lag share is " +
        std::to_string(options_.facilitator_lag_share) + ")");
  if (options_.own_motion_dropout > 0.0 &&
      (meta.spec.conditioning != Conditioning::kKeypoints || meta.spec.history < 2))
    throw ConfigError("training.own_motion_dropout needs the keypoints conditioning and a history of 2 or more (" +
                      dataset_.path() + " has " + conditioningName(meta.spec.conditioning) + ", history " +
                      std::to_string(meta.spec.history) + ")");
  if (options_.own_motion_dropout > 0.0 && meta.spec.discussion_context != DiscussionContext::kNone)
    throw ConfigError("training.own_motion_dropout holds the keypoint frames only; " + dataset_.path() +
                      " observes the discussion context " + discussionContextName(meta.spec.discussion_context) +
                      " beside them (not tried together)");

  const BestEpoch best_part = bestEpochNamed(options_.best_epoch);
  if (best_part != BestEpoch::kNone) {
    requireSelectable(best_part, model);
    if (options_.validation_rows <= 0)
      throw ConfigError("training.best_epoch " + options_.best_epoch +
                        " selects by the loss probe; set training.validation_rows > 0");
    if (options_.ema_decay > 0.0)
      throw ConfigError("training.best_epoch " + options_.best_epoch +
                        " and training.ema_decay cannot both be on (the checkpoint keeps one set of weights beside "
                        "those it serves)");
  }

  const std::vector<std::int64_t> train_rows = dataset_.samples(DatasetSplit::kTrain);
  if (train_rows.size() < 2)
    throw InputError(dataset_.path() + ": the training split has " + std::to_string(train_rows.size()) +
                     " sample(s); at least 2 are needed (BatchNorm needs batches of 2 or more; a dataset built "
                     "with eval_fraction 1 is for evaluation only)");

  if (held_out_)
    held_out_->spec().requireSame(meta.spec, "held-out dataset " + held_out_->path(), "dataset " + dataset_.path());

  CheckpointInfo info;
  torch::manual_seed(options_.seed);
  PolicyNetwork network(model);
  network->to(device);
  torch::optim::Adam optimizer(network->parameters(), torch::optim::AdamOptions(options_.learning_rate));
  // The weight average (training.ema_decay), saved as the checkpoint's weights; null when off.
  PolicyNetwork average{nullptr};
  if (options_.ema_decay > 0.0) {
    average = PolicyNetwork(model);
    average->to(device);
  }
  // The weights of the best epoch (training.best_epoch), saved as the checkpoint's weights; empty with none.
  std::optional<BestEpochWeights> best;
  if (best_part != BestEpoch::kNone) best.emplace(best_part, model, device);
  if (hasCheckpoint(folder_)) {
    if (!resume)
      throw ConfigError(folder_ +
                        " already holds a checkpoint; pass --resume to continue it or choose another folder "
                        "(nothing was overwritten)");
    // Every check below runs before anything is written: a refused resume leaves the folder as it was.
    info = readCheckpointInfo(folder_);
    const std::string trained_on = "the checkpoint was trained on " + info.dataset;
    info.spec.requireSame(meta.spec, "checkpoint " + folder_ + " (" + info.dataset + ")", "dataset " + dataset_.path());
    if (info.normalization.mean != dataset_.normalization().mean ||
        info.normalization.std != dataset_.normalization().std)
      throw ConfigError(folder_ + ": " + trained_on + ", whose normalisation statistics differ from those of " +
                        dataset_.path() +
                        " (another dataset?); resume on the dataset it was trained on (nothing was changed)");
    // The statistics can agree for another dataset (another session of the same kind, a rebuilt one): compare
    // the identity recorded from the dataset's metadata. Checkpoints made before it was recorded lack it
    // (dataset_frames 0): the check is skipped for them.
    if (info.dataset_frames > 0) {
      std::string differs;
      auto add = [&](const std::string& what, const std::string& was, const std::string& is) {
        if (was != is) differs += "; " + what + " " + was + " vs " + is;
      };
      add("session", "'" + info.dataset_session + "'", "'" + meta.session_name + "'");
      add("seed", std::to_string(info.dataset_seed), std::to_string(meta.seed));
      add("frames", std::to_string(info.dataset_frames), std::to_string(meta.frames));
      if (!differs.empty())
        throw ConfigError(folder_ + ": " + trained_on + ", but --resume was given " + dataset_.path() +
                          ", another dataset (" + differs.substr(2) +
                          "); resume on the dataset it was trained on "
                          "(nothing was changed)");
    }
    if (info.model.toYaml() != model.toYaml())
      throw ConfigError(folder_ +
                        ": the checkpoint's model section differs from the configured one; resume with the "
                        "same model settings:\n" +
                        info.model.toYaml());
    // The weights file holds the average where one was kept; training continues from the optimised weights
    // (the same file when none was kept, so it is not read twice).
    loadCheckpointWeights(folder_, info, network, &optimizer);
    if (average) copyWeights(average, network);
    // The served weights of a selection made with the same setting go on; another setting selects afresh.
    if (best && info.best_epoch_part == options_.best_epoch)
      for (const EpochValidation& v : info.validation)
        if (v.epoch == info.best_epoch) best->restore(network, v);
    if (!info.training_weights_file.empty()) loadTrainingWeights(folder_, info, network);
    network->to(device);
    if (info.epochs_done >= options_.epochs) {
      if (progress)
        *progress << "checkpoint already has " << info.epochs_done << " of " << options_.epochs << " epochs\n";
      return {info.epochs_done, info.steps, info.training_seconds, info.epoch_losses, info.validation};
    }
  } else {
    if (resume && progress) *progress << "no checkpoint in " << folder_ << " yet; starting from scratch\n";
    if (network->standardizesInputs())
      setInputStatistics(network, dataset_, train_rows, BatchNormalizer(dataset_.normalization(), meta.spec));
    if (average) copyWeights(average, network);
  }
  if (!best || best->epoch() == 0) {
    info.best_epoch = 0;
    info.best_epoch_part.clear();
  }
  info.software_version = softwareVersion();
  info.spec = meta.spec;
  info.model = model;
  info.normalization = dataset_.normalization();
  info.rest_pose = trainingRestPose(dataset_);
  info.epochs_total = options_.epochs;
  info.seed = options_.seed;
  info.dataset = std::filesystem::absolute(dataset_.path()).lexically_normal().string();
  info.dataset_session = meta.session_name;
  info.dataset_seed = meta.seed;
  info.dataset_frames = meta.frames;
  info.resolved_config = resolved_config_;

  const BatchNormalizer normalizer(dataset_.normalization(), meta.spec, model.action_transform);
  const auto chunkScoreNamed = [](const std::string& name) {
    return name == "travel" ? ChunkScore::kTravel
                            : (name == "head_travel" ? ChunkScore::kHeadTravel : ChunkScore::kUnexplainedTravel);
  };
  const MotionOversampling drawn = oversampleMovingRows(
      dataset_.frames(), train_rows, meta.spec.horizon, options_.oversample_moving_fraction,
      options_.oversample_moving_repeats, chunkScoreNamed(options_.oversample_moving_by), meta.spec.joints);
  if (progress && drawn.oversampled > 0)
    *progress << "oversampling " << drawn.oversampled << " of " << train_rows.size() << " training rows ("
              << options_.oversample_moving_by << " >= " << drawn.threshold_px << " px) x"
              << options_.oversample_moving_repeats << ": " << drawn.rows.size() << " rows an epoch\n";
  std::vector<std::int64_t> epoch_source = drawn.rows;
  if (options_.oversample_invitation_repeats > 1) {
    const std::vector<bool> coming =
        datasetInvitationComing(dataset_.frames(), meta.session_folders, dataset_.path(), kInvitationLeadSeconds);
    std::vector<std::int64_t> before_invitation;
    for (std::int64_t row : train_rows)
      if (coming[static_cast<std::size_t>(row)]) before_invitation.push_back(row);
    for (int r = 1; r < options_.oversample_invitation_repeats; ++r)
      epoch_source.insert(epoch_source.end(), before_invitation.begin(), before_invitation.end());
    if (progress)
      *progress << "oversampling " << before_invitation.size() << " of " << train_rows.size()
                << " training rows (an invitation within " << kInvitationLeadSeconds << " s) x"
                << options_.oversample_invitation_repeats << ": " << epoch_source.size() << " rows an epoch\n";
  }
  // The loss probes: held-out rows and as many training rows, lagged as training lags them.
  std::optional<LossProbe> held_out_probe, training_probe;
  if (options_.validation_rows > 0) {
    const DatasetReader& source = held_out_ ? *held_out_ : dataset_;
    const std::vector<std::int64_t> rows = source.samples(held_out_ ? DatasetSplit::kAll : DatasetSplit::kEval);
    if (rows.empty()) {
      if (best)
        throw ConfigError("training.best_epoch " + options_.best_epoch + " selects by the loss probe, but " +
                          dataset_.path() +
                          " has no eval split (build it with dataset.eval_fraction > 0, or give a held-out dataset)");
      if (progress)
        *progress << "no loss probe: " << dataset_.path()
                  << " has no eval split (build it with dataset.eval_fraction > 0, or give a held-out dataset)\n";
    } else {
      const ProbeLag lag{options_.facilitator_lag_share, options_.facilitator_max_lag_frames,
                         options_.mean_loss_rows == "lagged"};
      const bool labels = model.auxiliary_weight > 0.0 || model.invitation_decision;
      const std::uint64_t probe_seed = options_.seed * 15485863ull + 1;
      const double lead = model.invitationLabelLead();
      held_out_probe.emplace(source, rows, static_cast<std::size_t>(options_.validation_rows), lag, labels, probe_seed,
                             lead);
      training_probe.emplace(dataset_, train_rows, held_out_probe->rows(), lag, labels, probe_seed, lead);
    }
  }
  const std::vector<std::int64_t> segment_start = segmentStarts(dataset_.frames());
  // The labels of every frame the auxiliary head and the invitation decision learn, and each label's
  // negatives over positives among the training rows (as drawn, oversampling included), so the auxiliary
  // head does not learn a rare label as always 0 (the decision's loss is unweighted).
  torch::Tensor labels, positive_weight;
  if (model.auxiliary_weight > 0.0 || model.invitation_decision) {
    labels = speakingStateLabels(dataset_, model.invitationLabelLead());
    const torch::Tensor drawn_labels = labels.index_select(0, torch::tensor(epoch_source, torch::kLong));
    const torch::Tensor positives = drawn_labels.sum(0);
    positive_weight = ((drawn_labels.size(0) - positives) / positives.clamp_min(1.0)).to(device);
    if (progress) {
      const torch::Tensor share = 100.0 * positives / static_cast<double>(drawn_labels.size(0));
      char line[160];
      std::snprintf(
          line, sizeof(line),
          "speaking-state labels: silence in %.1f%% of the training rows, an invitation within %g s in %.1f%%\n",
          share[kSilenceLabel].item<double>(), model.invitationLabelLead(),
          share[kInvitationComingLabel].item<double>());
      *progress << line;
    }
  }
  const std::size_t batch = static_cast<std::size_t>(options_.batch_size);
  std::int64_t steps_per_epoch = static_cast<std::int64_t>(epoch_source.size() / batch);
  if (epoch_source.size() % batch >= 2) ++steps_per_epoch;  // a last partial batch of 2+ rows is kept
  if (steps_per_epoch == 0) steps_per_epoch = 1;            // fewer rows than a batch: one small batch
  if (options_.max_steps_per_epoch > 0) steps_per_epoch = std::min(steps_per_epoch, options_.max_steps_per_epoch);
  const int last_epoch = options_.epochs_this_run > 0
                             ? std::min(options_.epochs, info.epochs_done + options_.epochs_this_run)
                             : options_.epochs;
  const std::int64_t remaining_steps = steps_per_epoch * (last_epoch - info.epochs_done);
  const auto run_start = Clock::now();
  const double seconds_before = info.training_seconds;
  std::int64_t steps_this_run = 0;

  for (int epoch = info.epochs_done; epoch < last_epoch; ++epoch) {
    // Seeding per epoch makes a resumed run draw the same batches and noise as an uninterrupted one.
    torch::manual_seed(options_.seed * 1000003ull + static_cast<std::uint64_t>(epoch));
    // A fresh permutation of the sorted rows (not of the previous epoch's order), so it depends on the epoch only.
    std::vector<std::int64_t> epoch_rows = epoch_source;
    shuffleRows(epoch_rows, options_.seed * 7919ull + static_cast<std::uint64_t>(epoch));
    std::mt19937_64 lag_rng(options_.seed * 104729ull + static_cast<std::uint64_t>(epoch));
    const double lr = options_.cosine_decay ? cosineLearningRate(options_.learning_rate, epoch, options_.epochs)
                                            : options_.learning_rate;
    for (auto& group : optimizer.param_groups()) static_cast<torch::optim::AdamOptions&>(group.options()).lr(lr);
    network->train();
    double loss_sum = 0.0;
    auto last_print = Clock::now();
    for (std::int64_t step = 0; step < steps_per_epoch; ++step) {
      const std::size_t begin = static_cast<std::size_t>(step) * batch;
      const std::size_t end = std::min(epoch_rows.size(), begin + batch);
      const std::vector<std::int64_t> rows(epoch_rows.begin() + static_cast<std::ptrdiff_t>(begin),
                                           epoch_rows.begin() + static_cast<std::ptrdiff_t>(end));
      DatasetBatch read = dataset_.read(rows);
      torch::Tensor mean_rows;  // undefined: the mean head learns on every row
      if (options_.facilitator_lag_share > 0.0) {
        const std::vector<int> lags = drawFacilitatorLags(rows.size(), options_.facilitator_lag_share,
                                                          options_.facilitator_max_lag_frames, lag_rng);
        const std::vector<int> applied = lagFacilitator(read, dataset_.frames(), segment_start, meta.spec, lags);
        if (options_.mean_loss_rows == "lagged") mean_rows = torch::tensor(laggedRowFlags(applied)).to(device);
      }
      const BatchTensors t = normalizer.toTensors(read, device);
      optimizer.zero_grad();
      const torch::Tensor row_labels =
          labels.defined() ? labels.index_select(0, torch::tensor(rows, torch::kLong)).to(device) : torch::Tensor();
      const torch::Tensor observation =
          options_.own_motion_dropout > 0.0
              ? dropOwnMotion(t.observation, meta.spec.history, options_.own_motion_dropout)
              : t.observation;
      torch::Tensor loss = network->loss(observation, t.actions, t.mask, row_labels, positive_weight, mean_rows);
      const double value = loss.item<double>();
      if (!std::isfinite(value))
        throw InputError("training loss became " + std::to_string(value) + " at epoch " + std::to_string(epoch + 1) +
                         "; lower training.learning_rate (the last checkpoint is intact)");
      loss.backward();
      if (options_.max_grad_norm > 0.0)
        torch::nn::utils::clip_grad_norm_(network->parameters(), options_.max_grad_norm);
      optimizer.step();
      if (average) updateAverage(average, network, averageDecay(info.steps, options_.ema_decay));
      loss_sum += value;
      ++steps_this_run;
      ++info.steps;
      const auto now = Clock::now();
      const double elapsed = std::chrono::duration<double>(now - run_start).count();
      if (progress && (std::chrono::duration<double>(now - last_print).count() >= options_.progress_interval_s ||
                       step + 1 == steps_per_epoch)) {
        last_print = now;
        const double rate = steps_this_run / std::max(elapsed, 1e-9);
        char line[256];
        std::snprintf(line, sizeof(line), "\repoch %d/%d  step %lld/%lld  loss %.4f  %.2f steps/s  lr %.2e  ETA %s   ",
                      epoch + 1, options_.epochs, static_cast<long long>(step + 1),
                      static_cast<long long>(steps_per_epoch), loss_sum / static_cast<double>(step + 1), rate, lr,
                      formatDuration((remaining_steps - steps_this_run) / rate).c_str());
        *progress << line << std::flush;
      }
    }
    const double epoch_loss = loss_sum / static_cast<double>(steps_per_epoch);
    // A loss that more than doubles from its best epoch is a divergence, not noise (a diffusion loss that
    // has diverged sits near 1, the loss of predicting no noise, and does not come back: measured on a
    // teacher policy, 0.25 at epoch 5, 1.00 from epoch 6 to 12). Its weights would replace the last
    // good checkpoint, so the run stops before saving them.
    if (!info.epoch_losses.empty()) {
      const double best = *std::min_element(info.epoch_losses.begin(), info.epoch_losses.end());
      if (epoch_loss > 2.0 * best)
        throw InputError("the loss of epoch " + std::to_string(epoch + 1) + " (" + std::to_string(epoch_loss) +
                         ") is more than twice its best (" + std::to_string(best) +
                         "): the training diverged and stopped. The checkpoint of epoch " +
                         std::to_string(info.epochs_done) + " in " + folder_ +
                         " is kept; continue it with --resume and a lower training.learning_rate, or train "
                         "again with training.max_grad_norm (e.g. 1)");
    }
    info.epochs_done = epoch + 1;
    info.epoch_losses.push_back(epoch_loss);
    if (held_out_probe) {
      const auto probe_start = Clock::now();
      PolicyNetwork& scored = average ? average : network;  // the weights the checkpoint saves
      const LossParts h = held_out_probe->measure(scored, normalizer, options_.batch_size, device);
      const LossParts t = training_probe->measure(scored, normalizer, options_.batch_size, device);
      info.validation.push_back({epoch + 1, h.total(), h.mean_head, t.total(), t.mean_head});
      if (best) {
        best->update(scored, info.validation.back());
        info.best_epoch = best->epoch();
        info.best_epoch_part = options_.best_epoch;
        const DatasetReader& selecting = held_out_ ? *held_out_ : dataset_;
        info.best_epoch_dataset = std::filesystem::absolute(selecting.path()).lexically_normal().string();
        info.best_epoch_session = selecting.metadata().session_name;
        info.best_epoch_seed = selecting.metadata().seed;
        info.best_epoch_frames = selecting.metadata().frames;
      }
      if (progress) {
        char line[256];
        const double probe_seconds = std::chrono::duration<double>(Clock::now() - probe_start).count();
        std::snprintf(line, sizeof(line), "\n  loss probe on %zu rows (%.1f s): held-out %.4f, training %.4f",
                      held_out_probe->rows(), probe_seconds, h.total(), t.total());
        *progress << line;
        if (model.mean_residual) {
          std::snprintf(line, sizeof(line), " (the mean head's: %.4f, %.4f)", h.mean_head, t.mean_head);
          *progress << line;
        }
        if (model.invitation_decision) {
          std::snprintf(line, sizeof(line), " (the invitation decision's: %.4f, %.4f)", h.decision, t.decision);
          *progress << line;
        }
        if (best) {
          std::snprintf(line, sizeof(line), "; served: the %s of epoch %d (%.4f)",
                        best_part == BestEpoch::kMeanHead ? "mean head" : "network", best->epoch(), best->loss());
          *progress << line;
        }
      }
    }
    info.training_seconds = seconds_before + std::chrono::duration<double>(Clock::now() - run_start).count();
    network->to(torch::kCPU);  // checkpoints are device-independent
    if (average) {
      average->to(torch::kCPU);
      writeCheckpoint(folder_, info, average, &optimizer, &network);
      average->to(device);
    } else if (best) {
      best->served()->to(torch::kCPU);
      writeCheckpoint(folder_, info, best->served(), &optimizer, &network);
      best->served()->to(device);
    } else {
      writeCheckpoint(folder_, info, network, &optimizer);
    }
    network->to(device);
    if (progress) *progress << "\n";
  }
  return {info.epochs_done, info.steps, info.training_seconds, info.epoch_losses, info.validation};
}

}  // namespace diffusion_facilitator
