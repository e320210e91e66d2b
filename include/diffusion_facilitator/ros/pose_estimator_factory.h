// THE place the pose node gets its engine from. Backends: "recorded" (RecordedPoseEstimator). The pose
// estimators of core/pose plug in here: one line in makePoseEstimator hands every other backend to their
// factory.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "diffusion_facilitator/core/config/config_node.h"
#include "diffusion_facilitator/core/pose/pose_estimator.h"

namespace diffusion_facilitator {

// The backends makePoseEstimator knows.
std::vector<std::string> poseBackendNames();

// config: the pose configuration (`backend: <name>` plus a section per backend, e.g. `recorded: {source: ...}`);
// a `pose` section is used when present. Throws ConfigError for an unknown backend (listing the known
// ones) or bad options, FormatError when the backend's files cannot be read.
std::unique_ptr<PoseEstimator> makePoseEstimator(const ConfigNode& config);

}  // namespace diffusion_facilitator
