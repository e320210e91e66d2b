// Builds the configured PoseEstimator from config/pose.yaml (see docs/pose.md for every key): a backend
// (posenet | openpose | recorded), for the network backends the 360-degree sub-view wrapper, and the tracker.
#pragma once

#include <memory>

#include "diffusion_facilitator/core/config/config_node.h"
#include "diffusion_facilitator/core/pose/panorama_pose_estimator.h"
#include "diffusion_facilitator/core/pose/pose_estimator.h"
#include "diffusion_facilitator/core/pose/pose_tracker.h"

namespace diffusion_facilitator {

// Any estimator followed by the tracker (ids and roles).
class TrackedPoseEstimator : public PoseEstimator {
 public:
  TrackedPoseEstimator(std::unique_ptr<PoseEstimator> inner, const PoseTrackerOptions& options);
  PeopleFrame estimate(const cv::Mat& frame, double stamp) override;
  PoseTracker& tracker() { return tracker_; }

 private:
  std::unique_ptr<PoseEstimator> inner_;
  PoseTracker tracker_;
};

// `config` is the pose configuration's root (the contents of config/pose.yaml). Unknown keys, bad values
// and missing model files are errors naming the key or file. Relative paths resolve against `base_dir`.
std::unique_ptr<PoseEstimator> makePoseEstimator(const ConfigNode& config, const std::string& base_dir = "");

// The pieces, for tools and tests that need one of them.
PanoramaPoseOptions panoramaOptionsFromConfig(const ConfigNode& config);

}  // namespace diffusion_facilitator
