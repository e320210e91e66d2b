#include "diffusion_facilitator/core/dataset/dataset_builder.h"

#include <algorithm>
#include <filesystem>
#include <string>

#include <yaml-cpp/yaml.h>

#include "diffusion_facilitator/core/config/config_node.h"
#include "diffusion_facilitator/core/config/field_table.h"
#include "diffusion_facilitator/core/config/software_version.h"
#include "diffusion_facilitator/core/dataset/action_normalization.h"
#include "diffusion_facilitator/core/dataset/hdf5_dataset.h"
#include "diffusion_facilitator/core/dataset/time_block_split.h"
#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/observation/image_observation.h"
#include "diffusion_facilitator/core/session/session.h"

namespace diffusion_facilitator {

namespace {

const EnumNames<ActionSource>& actionSourceNames() {
  static const EnumNames<ActionSource> names = {{"keypoints", ActionSource::kKeypoints},
                                                {"ground_truth", ActionSource::kGroundTruth},
                                                {"smoothed", ActionSource::kSmoothed}};
  return names;
}

// The `dataset:` section, declared once: the observation spec's keys, then the builder's own.
const FieldTable<DatasetBuildOptions>& datasetFields() {
  using O = DatasetBuildOptions;
  static const auto table =
      FieldTable<O>()
          .inlined(&O::spec, ObservationSpec::configFields())
          .choice("action_source", &O::action_source, actionSourceNames())
          .number(
              "smoothing_sigma_frames", [](O& o) -> double& { return o.track.smoothing_sigma_frames; }, 0.1, 100.0)
          .number(
              "max_step_px", [](O& o) -> double& { return o.track.max_step_px; }, 0.0, 1e6)
          .integer<int>(
              "max_gap_frames", [](O& o) -> int& { return o.track.max_gap_frames; }, 1, 1000)
          .integer<std::int64_t>("block_frames", &O::block_frames, 1, INT64_MAX)
          .number("eval_fraction", &O::eval_fraction, 0.0, 1.0)
          .integer<std::uint64_t>("seed", &O::seed, 0, INT64_MAX)
          .integer<int>("compression", &O::compression, 0, 9)
          .integer<std::int64_t>("max_frames", &O::max_frames, 0, INT64_MAX);
  return table;
}

}  // namespace

std::string actionSourceName(ActionSource source) { return enumName(actionSourceNames(), source); }

DatasetBuildOptions DatasetBuildOptions::fromConfig(const ConfigNode& c) {
  DatasetBuildOptions o = datasetFields().read(c);
  o.spec.validate();
  o.track.min_confidence = o.spec.min_confidence;
  return o;
}

std::string DatasetBuildOptions::toYaml() const {
  // The resolved section (frame size and fps are the session's, recorded with the dataset's spec).
  YAML::Node n = datasetFields().dump(*this);
  YAML::Emitter out;
  out << n;
  return out.c_str();
}

namespace {

DatasetFrames peopleTable(const Session& session, std::int64_t frames) {
  DatasetFrames fr;
  fr.count = frames;
  fr.image_width = session.info().image_width;
  fr.image_height = session.info().image_height;
  for (std::int64_t t = 0; t < frames; ++t)
    fr.slots = std::max(fr.slots, static_cast<int>(session.keypoints(t).people.size()));
  fr.slots = std::max(fr.slots, 1);
  const std::size_t P = static_cast<std::size_t>(fr.slots);
  fr.keypoints.assign(static_cast<std::size_t>(frames) * P * 75, 0.f);
  fr.person_id.assign(static_cast<std::size_t>(frames) * P, -1);
  fr.person_role.assign(static_cast<std::size_t>(frames) * P, 0);
  for (std::int64_t t = 0; t < frames; ++t) {
    const PeopleFrame& pf = session.keypoints(t);
    for (std::size_t p = 0; p < pf.people.size(); ++p) {
      const std::size_t slot = static_cast<std::size_t>(t) * P + p;
      fr.person_id[slot] = pf.people[p].id;
      fr.person_role[slot] = static_cast<std::uint8_t>(pf.people[p].role);
      for (std::size_t k = 0; k < 25; ++k) {
        const Keypoint& kp = pf.people[p].keypoints[k];
        if (!kp.valid() || !std::isfinite(kp.x) || !std::isfinite(kp.y) || !std::isfinite(kp.confidence)) continue;
        float* v = &fr.keypoints[(slot * 25 + k) * 3];
        v[0] = static_cast<float>(kp.x);
        v[1] = static_cast<float>(kp.y);
        v[2] = static_cast<float>(kp.confidence);
      }
    }
  }
  return fr;
}

}  // namespace

DatasetBuildSummary buildDataset(const Session& session, const std::string& output_path,
                                 const DatasetBuildOptions& options, const BuildProgress& progress) {
  ObservationSpec spec = options.spec;
  spec.frame_width = session.info().image_width;
  spec.frame_height = session.info().image_height;
  spec.fps = session.info().fps;
  spec.validate();
  if (spec.conditioning == Conditioning::kRaw && !session.hasImages())
    throw InputError(session.folder() +
                     ": raw conditioning needs camera frames, but the session has none "
                     "(use conditioning: plotted or keypoints, or a session with frames/ or a video)");
  const YAML::Node& extra = session.info().extra;
  if (extra && extra["facilitator"] && extra["facilitator"].as<std::string>("") == "robot")
    throw InputError(session.folder() +
                     ": a robot sits in the facilitator's seat (facilitator: robot): there is no "
                     "facilitator behaviour to learn from; build datasets from sessions with a human facilitator");
  const bool from_truth = options.action_source == ActionSource::kGroundTruth;
  if (from_truth && !session.hasGroundTruth())
    throw InputError(session.folder() +
                     ": action_source ground_truth, but the session has no ground_truth/ folder "
                     "(use keypoints or smoothed)");
  std::int64_t frames = session.frameCount();
  if (options.max_frames > 0) frames = std::min(frames, options.max_frames);
  if (frames < 2) throw InputError(session.folder() + ": " + std::to_string(frames) + " frame(s) give no sample");

  DatasetFrames fr = peopleTable(session, frames);
  FacilitatorTrackOptions track_options = options.track;
  track_options.min_confidence = spec.min_confidence;
  if (options.action_source != ActionSource::kSmoothed) track_options.smoothing_sigma_frames = 0.0;
  fr.track = facilitatorTrack(
      frames,
      [&](std::int64_t t) -> const PeopleFrame& { return from_truth ? session.groundTruth(t) : session.keypoints(t); },
      spec.joints, spec.frame_width, track_options);
  if (options.eval_fraction >= 1.0) {
    fr.split.assign(static_cast<std::size_t>(frames), 1);
  } else {
    TimeBlockSplitOptions split_options;
    split_options.block_frames = options.block_frames;
    split_options.eval_fraction = options.eval_fraction;
    split_options.seed = options.seed;
    fr.split = timeBlockSplit(frames, split_options);
  }
  fr.block.resize(static_cast<std::size_t>(frames));
  for (std::int64_t t = 0; t < frames; ++t)
    fr.block[static_cast<std::size_t>(t)] = static_cast<std::int32_t>(t / options.block_frames);

  // The samples of each split, known before any image is written: a dataset that cannot be trained on or
  // evaluated is refused now, not after minutes of work (or later, in evaluate_policy).
  const std::vector<std::int64_t> train = sampleFrames(fr, spec, 0);
  const std::vector<std::int64_t> eval = sampleFrames(fr, spec, 1);
  if (train.empty() && eval.empty())
    throw InputError(session.folder() + ": no frame has a visible facilitator with a next frame (facilitator_id " +
                     std::to_string(session.info().facilitator_id) + "); the dataset would be empty");
  if (train.empty() && options.eval_fraction < 1.0)
    throw InputError(session.folder() +
                     ": every sample fell into the evaluation split (use a longer session or "
                     "smaller block_frames)");
  if (eval.empty() && options.eval_fraction > 0.0)
    throw InputError(session.folder() + ": no sample fell into the evaluation split (" + std::to_string(frames) +
                     " frames in blocks of block_frames " + std::to_string(options.block_frames) +
                     "; a held-out block needs two or more blocks with a visible facilitator): evaluate_policy would "
                     "have nothing to score. Use a longer session, smaller block_frames, or eval_fraction 0 for a "
                     "training-only dataset");

  DatasetMetadata meta;
  meta.software_version = softwareVersion();
  meta.spec = spec;
  meta.action_source = actionSourceName(options.action_source);
  meta.session_name = session.info().name;
  meta.session_folder = std::filesystem::absolute(session.folder()).lexically_normal().string();
  meta.seed = options.seed;
  meta.build_config = options.toYaml();
  meta.block_frames = options.block_frames;
  meta.eval_fraction = options.eval_fraction;

  DatasetWriter writer(output_path, meta, options.compression);
  if (isImageConditioning(spec.conditioning)) {
    ObservationOptions obs_options;
    obs_options.conditioning = spec.conditioning;
    obs_options.size = spec.image_size;
    obs_options.plot = spec.plotOptions();
    for (std::int64_t t = 0; t < frames; ++t) {
      // One frame at a time: the image is decoded, reduced to the observation and dropped.
      const cv::Mat frame = spec.conditioning == Conditioning::kRaw ? session.image(t) : cv::Mat();
      writer.appendImage(makeObservation(obs_options, frame, session.keypoints(t)));
      if (progress) progress(t + 1, frames);
    }
  } else if (progress) {
    progress(frames, frames);
  }

  DatasetBuildSummary summary;
  summary.frames = frames;
  summary.failures = fr.track.failures;
  summary.train_samples = static_cast<std::int64_t>(train.size());
  summary.eval_samples = static_cast<std::int64_t>(eval.size());
  std::int64_t valid = 0;
  for (std::uint8_t v : fr.track.valid) valid += v;
  summary.valid_target_fraction = static_cast<double>(valid) / static_cast<double>(fr.track.valid.size());

  ActionStatsAccumulator stats(static_cast<std::size_t>(spec.actionDim()));
  std::vector<float> values;
  std::vector<std::uint8_t> mask;
  for (std::int64_t t : train) {
    chunkTarget(fr.track, t, spec.horizon, spec.frame_width, values, mask);
    stats.add(values, mask);
  }
  writer.finish(fr, stats.finish(), summary.train_samples, summary.eval_samples);
  return summary;
}

}  // namespace diffusion_facilitator
