#include "diffusion_facilitator/core/dataset/dataset_builder.h"

#include <algorithm>
#include <cmath>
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

// The checks that need no frame read: a session that cannot give this dataset is refused before any work.
void checkSession(const Session& session, const DatasetBuildOptions& options, const ObservationSpec& first) {
  if (session.info().image_width != first.frame_width || session.info().image_height != first.frame_height ||
      session.info().fps != first.fps)
    throw InputError(session.folder() + ": frames of " + std::to_string(session.info().image_width) + "x" +
                     std::to_string(session.info().image_height) + " at " + std::to_string(session.info().fps) +
                     " fps, but the first session's are " + std::to_string(first.frame_width) + "x" +
                     std::to_string(first.frame_height) + " at " + std::to_string(first.fps) +
                     " fps; one dataset holds sessions of one camera");
  if (first.conditioning == Conditioning::kRaw && !session.hasImages())
    throw InputError(session.folder() +
                     ": raw conditioning needs camera frames, but the session has none "
                     "(use conditioning: plotted or keypoints, or a session with frames/ or a video)");
  const YAML::Node& extra = session.info().extra;
  if (extra && extra["facilitator"] && extra["facilitator"].as<std::string>("") == "robot")
    throw InputError(session.folder() +
                     ": a robot sits in the facilitator's seat (facilitator: robot): there is no "
                     "facilitator behaviour to learn from; build datasets from sessions with a human facilitator");
  if (options.action_source == ActionSource::kGroundTruth && !session.hasGroundTruth())
    throw InputError(session.folder() +
                     ": action_source ground_truth, but the session has no ground_truth/ folder "
                     "(use keypoints or smoothed)");
  // The reader computes the context from the timeline; a session without one is refused here, before the
  // build, not when a training opens the dataset.
  if (first.discussion_context == DiscussionContext::kOracle && (!extra || !extra["speaking_timeline"]))
    throw InputError(session.folder() +
                     ": dataset.discussion_context oracle reads the discussion from the session's "
                     "speaking_timeline, which it does not record (only simulated sessions do)");
}

std::int64_t framesOf(const Session& session, const DatasetBuildOptions& options) {
  std::int64_t frames = session.frameCount();
  if (options.max_frames > 0) frames = std::min(frames, options.max_frames);
  if (frames < 2) throw InputError(session.folder() + ": " + std::to_string(frames) + " frame(s) give no sample");
  return frames;
}

// Appends `frames` frames of one session (index `index`) to the table, whose slot count is already set to
// the most people any session shows.
void appendSession(const Session& session, int index, std::int64_t frames, const DatasetBuildOptions& options,
                   const ObservationSpec& spec, DatasetFrames& fr) {
  const std::size_t P = static_cast<std::size_t>(fr.slots);
  const std::size_t first = static_cast<std::size_t>(fr.count);
  const std::size_t n = static_cast<std::size_t>(frames);
  fr.keypoints.resize((first + n) * P * 75, 0.f);
  fr.person_id.resize((first + n) * P, -1);
  fr.person_role.resize((first + n) * P, 0);
  for (std::size_t t = 0; t < n; ++t) {
    const PeopleFrame& pf = session.keypoints(static_cast<std::int64_t>(t));
    for (std::size_t p = 0; p < pf.people.size(); ++p) {
      const std::size_t slot = (first + t) * P + p;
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

  // The target track of this session alone: the failure check and the smoother never bridge two sessions.
  const bool from_truth = options.action_source == ActionSource::kGroundTruth;
  FacilitatorTrackOptions track_options = options.track;
  track_options.min_confidence = spec.min_confidence;
  if (options.action_source != ActionSource::kSmoothed) track_options.smoothing_sigma_frames = 0.0;
  const FacilitatorTrack track = facilitatorTrack(
      frames,
      [&](std::int64_t t) -> const PeopleFrame& { return from_truth ? session.groundTruth(t) : session.keypoints(t); },
      spec.joints, spec.frame_width, track_options);
  fr.track.joints = track.joints;
  fr.track.frames += track.frames;
  fr.track.failures += track.failures;
  fr.track.x.insert(fr.track.x.end(), track.x.begin(), track.x.end());
  fr.track.y.insert(fr.track.y.end(), track.y.begin(), track.y.end());
  fr.track.valid.insert(fr.track.valid.end(), track.valid.begin(), track.valid.end());

  if (options.eval_fraction >= 1.0) {
    fr.split.insert(fr.split.end(), n, 1);
  } else {
    TimeBlockSplitOptions split_options;
    split_options.block_frames = options.block_frames;
    split_options.eval_fraction = options.eval_fraction;
    split_options.seed = options.seed + static_cast<std::uint64_t>(index);
    const std::vector<std::uint8_t> split = timeBlockSplit(frames, split_options);
    fr.split.insert(fr.split.end(), split.begin(), split.end());
  }
  const std::int32_t block_base = fr.block.empty() ? 0 : fr.block.back() + 1;
  for (std::int64_t t = 0; t < frames; ++t)
    fr.block.push_back(block_base + static_cast<std::int32_t>(t / options.block_frames));
  fr.session.insert(fr.session.end(), n, index);
  fr.count += frames;
}

std::string describe(const std::vector<const Session*>& sessions) {
  if (sessions.size() == 1) return sessions[0]->folder();
  return std::to_string(sessions.size()) + " sessions (" + sessions[0]->folder() + ", ...)";
}

}  // namespace

DatasetBuildSummary buildDataset(const Session& session, const std::string& output_path,
                                 const DatasetBuildOptions& options, const BuildProgress& progress) {
  return buildDataset(std::vector<const Session*>{&session}, output_path, options, progress);
}

DatasetBuildSummary buildDataset(const std::vector<const Session*>& sessions, const std::string& output_path,
                                 const DatasetBuildOptions& options, const BuildProgress& progress) {
  if (sessions.empty()) throw InputError("a dataset needs at least one session");
  ObservationSpec spec = options.spec;
  spec.frame_width = sessions[0]->info().image_width;
  spec.frame_height = sessions[0]->info().image_height;
  spec.fps = sessions[0]->info().fps;
  spec.validate();
  std::vector<std::int64_t> session_frames;
  for (const Session* session : sessions) {
    checkSession(*session, options, spec);
    session_frames.push_back(framesOf(*session, options));
  }

  DatasetFrames fr;
  fr.image_width = spec.frame_width;
  fr.image_height = spec.frame_height;
  for (std::size_t i = 0; i < sessions.size(); ++i)
    for (std::int64_t t = 0; t < session_frames[i]; ++t)
      fr.slots = std::max(fr.slots, static_cast<int>(sessions[i]->keypoints(t).people.size()));
  fr.slots = std::max(fr.slots, 1);
  for (std::size_t i = 0; i < sessions.size(); ++i)
    appendSession(*sessions[i], static_cast<int>(i), session_frames[i], options, spec, fr);
  const std::int64_t frames = fr.count;
  const std::string where = describe(sessions);

  // The samples of each split, known before any image is written: a dataset that cannot be trained on or
  // evaluated is refused now, not after minutes of work (or later, in evaluate_policy).
  const std::vector<std::int64_t> train = sampleFrames(fr, spec, 0);
  const std::vector<std::int64_t> eval = sampleFrames(fr, spec, 1);
  if (train.empty() && eval.empty())
    throw InputError(where + ": no frame has a visible facilitator with a next frame (facilitator_id " +
                     std::to_string(sessions[0]->info().facilitator_id) + "); the dataset would be empty");
  if (train.empty() && options.eval_fraction < 1.0)
    throw InputError(where +
                     ": every sample fell into the evaluation split (use a longer session or "
                     "smaller block_frames)");
  if (eval.empty() && options.eval_fraction > 0.0)
    throw InputError(where + ": no sample fell into the evaluation split (" + std::to_string(frames) +
                     " frames in blocks of block_frames " + std::to_string(options.block_frames) +
                     "; a held-out block needs two or more blocks with a visible facilitator): evaluate_policy would "
                     "have nothing to score. Use a longer session, smaller block_frames, or eval_fraction 0 for a "
                     "training-only dataset");

  DatasetMetadata meta;
  meta.software_version = softwareVersion();
  meta.spec = spec;
  meta.action_source = actionSourceName(options.action_source);
  for (const Session* session : sessions) {
    meta.session_name += (meta.session_name.empty() ? "" : " + ") + session->info().name;
    meta.session_folders.push_back(std::filesystem::absolute(session->folder()).lexically_normal().string());
  }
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
    std::int64_t done = 0;
    for (std::size_t i = 0; i < sessions.size(); ++i) {
      const Session& session = *sessions[i];
      for (std::int64_t t = 0; t < session_frames[i]; ++t) {
        // One frame at a time: the image is decoded, reduced to the observation and dropped.
        const cv::Mat frame = spec.conditioning == Conditioning::kRaw ? session.image(t) : cv::Mat();
        writer.appendImage(makeObservation(obs_options, frame, session.keypoints(t)));
        if (progress) progress(++done, frames);
      }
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
    fr.chunk(t, spec.horizon, values, mask);
    stats.add(values, mask);
  }
  writer.finish(fr, stats.finish(), summary.train_samples, summary.eval_samples);
  return summary;
}

}  // namespace diffusion_facilitator
