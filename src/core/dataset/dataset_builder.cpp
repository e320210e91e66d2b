#include "diffusion_facilitator/core/dataset/dataset_builder.h"
#include "diffusion_facilitator/core/config/software_version.h"

#include <algorithm>
#include <filesystem>
#include <string>

#include <yaml-cpp/yaml.h>

#include "diffusion_facilitator/core/config/config_node.h"
#include "diffusion_facilitator/core/dataset/action_normalization.h"
#include "diffusion_facilitator/core/dataset/facilitator_motion.h"
#include "diffusion_facilitator/core/dataset/hdf5_dataset.h"
#include "diffusion_facilitator/core/dataset/observation.h"
#include "diffusion_facilitator/core/dataset/time_block_split.h"
#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/pose/keypoint_formats.h"
#include "diffusion_facilitator/core/session/session.h"

namespace diffusion_facilitator {

DatasetBuildOptions DatasetBuildOptions::fromConfig(const ConfigNode& c) {
  c.rejectUnknownKeys({"conditioning", "joints", "observation_size", "action_source", "min_confidence", "block_frames",
                       "eval_fraction", "seed", "compression", "max_frames", "skip_missing_facilitator"});
  DatasetBuildOptions o;
  o.conditioning = parseConditioning(c.getChoice("conditioning", {"raw", "plotted"}, "plotted"));
  if (c.has("joints")) {
    o.joints.clear();
    for (double v : c.getDoubleList("joints", {})) {
      if (v < 0 || v >= kBody25Count || v != static_cast<double>(static_cast<int>(v)))
        throw ConfigError(c.path() + (c.path().empty() ? "" : ".") + "joints: entries must be BODY_25 indices 0..24");
      o.joints.push_back(static_cast<int>(v));
    }
    if (o.joints.empty()) throw ConfigError("dataset.joints: needs at least one joint");
  }
  o.observation_size = static_cast<int>(c.getInt("observation_size", 128, 16, 1024));
  o.action_source = c.getChoice("action_source", {"keypoints", "ground_truth"}, "keypoints");
  o.min_confidence = c.getDouble("min_confidence", 0.05, 0.0, 1.0);
  o.block_frames = c.getInt("block_frames", 300, 1);
  o.eval_fraction = c.getDouble("eval_fraction", 0.2, 0.0, 0.99);
  o.seed = static_cast<std::uint64_t>(c.getInt("seed", 0, 0));
  o.compression = static_cast<int>(c.getInt("compression", 1, 0, 9));
  o.max_frames = c.getInt("max_frames", 0, 0);
  o.skip_missing_facilitator = c.getBool("skip_missing_facilitator", true);
  return o;
}

std::string DatasetBuildOptions::toYaml() const {
  YAML::Emitter out;
  out << YAML::BeginMap;
  out << YAML::Key << "conditioning" << YAML::Value << conditioningName(conditioning);
  out << YAML::Key << "joints" << YAML::Value << YAML::Flow << joints;
  out << YAML::Key << "observation_size" << YAML::Value << observation_size;
  out << YAML::Key << "action_source" << YAML::Value << action_source;
  out << YAML::Key << "min_confidence" << YAML::Value << min_confidence;
  out << YAML::Key << "block_frames" << YAML::Value << block_frames;
  out << YAML::Key << "eval_fraction" << YAML::Value << eval_fraction;
  out << YAML::Key << "seed" << YAML::Value << seed;
  out << YAML::Key << "compression" << YAML::Value << compression;
  out << YAML::Key << "max_frames" << YAML::Value << max_frames;
  out << YAML::Key << "skip_missing_facilitator" << YAML::Value << skip_missing_facilitator;
  out << YAML::EndMap;
  return out.c_str();
}

DatasetBuildSummary buildDataset(const Session& session, const std::string& output_path,
                                 const DatasetBuildOptions& options, const BuildProgress& progress) {
  if (options.joints.empty()) throw ConfigError("dataset.joints: needs at least one joint");
  if (options.conditioning == Conditioning::kRaw && !session.hasImages())
    throw InputError(session.folder() + ": raw conditioning needs camera frames, but the session has none "
                     "(use conditioning: plotted, or a session with frames/ or a video)");
  const bool from_truth = options.action_source == "ground_truth";
  if (from_truth && !session.hasGroundTruth())
    throw InputError(session.folder() + ": action_source ground_truth, but the session has no ground_truth/ folder");
  if (!from_truth && options.action_source != "keypoints")
    throw ConfigError("dataset.action_source must be keypoints or ground_truth, got '" + options.action_source + "'");

  std::int64_t frames = session.frameCount();
  if (options.max_frames > 0) frames = std::min(frames, options.max_frames);
  const std::int64_t pairs = std::max<std::int64_t>(frames - 1, 0);
  if (pairs == 0)
    throw InputError(session.folder() + ": " + std::to_string(frames) + " frame(s) give no (observation, next frame) pair");

  TimeBlockSplitOptions split_options;
  split_options.block_frames = options.block_frames;
  split_options.eval_fraction = options.eval_fraction;
  split_options.seed = options.seed;
  const std::vector<std::uint8_t> split = timeBlockSplit(pairs, split_options);

  DatasetMetadata meta;
  meta.software_version = softwareVersion();
  meta.conditioning = options.conditioning;
  meta.joints = options.joints;
  meta.observation_size = options.observation_size;
  meta.image_width = session.info().image_width;
  meta.image_height = session.info().image_height;
  meta.fps = session.info().fps;
  meta.session_name = session.info().name;
  meta.session_folder = std::filesystem::absolute(session.folder()).lexically_normal().string();
  meta.seed = options.seed;
  meta.build_config = options.toYaml();
  meta.block_frames = options.block_frames;
  meta.eval_fraction = options.eval_fraction;

  ObservationOptions obs_options;
  obs_options.conditioning = options.conditioning;
  obs_options.size = options.observation_size;
  obs_options.plot.min_confidence = options.min_confidence;

  DatasetWriter writer(output_path, meta, options.compression);
  ActionStatsAccumulator stats(options.joints.size());
  DatasetBuildSummary summary;
  std::int64_t valid_joints = 0;
  for (std::int64_t t = 0; t < pairs; ++t) {
    const PeopleFrame& pose_now = from_truth ? session.groundTruth(t) : session.keypoints(t);
    const PeopleFrame& pose_next = from_truth ? session.groundTruth(t + 1) : session.keypoints(t + 1);
    const FacilitatorMotion motion = facilitatorMotion(pose_now, pose_next, options.joints, options.min_confidence);
    const int valid = motion.validCount();
    if (valid == 0 && options.skip_missing_facilitator) {
      ++summary.skipped_pairs;
    } else {
      // One frame at a time: the image is decoded, reduced to the observation and dropped.
      const cv::Mat frame = options.conditioning == Conditioning::kRaw ? session.image(t) : cv::Mat();
      const cv::Mat observation = makeObservation(obs_options, frame, session.keypoints(t));
      const bool eval = split[static_cast<std::size_t>(t)] != 0;
      writer.append(observation, motion, t, eval, static_cast<std::int32_t>(t / options.block_frames));
      if (!eval) stats.add(motion);
      (eval ? summary.eval_rows : summary.train_rows) += 1;
      valid_joints += valid;
    }
    if (progress) progress(t + 1, pairs);
  }
  summary.frames = frames;
  summary.rows = writer.rows();
  if (summary.rows == 0)
    throw InputError(session.folder() + ": no pair has a visible facilitator (facilitator_id " +
                     std::to_string(session.info().facilitator_id) + "); the dataset would be empty");
  if (summary.train_rows == 0) throw InputError(session.folder() + ": every pair fell into the evaluation split");
  summary.valid_joint_fraction =
      static_cast<double>(valid_joints) / static_cast<double>(summary.rows * static_cast<std::int64_t>(options.joints.size()));
  writer.finish(stats.finish());
  return summary;
}

}  // namespace diffusion_facilitator
