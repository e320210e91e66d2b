#include "diffusion_facilitator/ros/pose_estimator_factory.h"

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/ros/recorded_pose_estimator.h"

namespace diffusion_facilitator {

std::vector<std::string> poseBackendNames() { return {"recorded"}; }

std::unique_ptr<PoseEstimator> makePoseEstimator(const ConfigNode& root) {
  const ConfigNode config = root.has("pose") ? root.child("pose") : root;
  const std::string backend = config.getString("backend", "recorded");
  if (backend == "recorded") return std::make_unique<RecordedPoseEstimator>(RecordedPoseOptions::fromConfig(config.child("recorded")));
  // The core's estimators (PoseNet, OpenPose through OpenCV dnn, ...) plug in here, e.g.
  //   return makeCorePoseEstimator(config);
  std::string known;
  for (const std::string& n : poseBackendNames()) known += (known.empty() ? "" : ", ") + n;
  throw ConfigError((config.path().empty() ? std::string("backend") : config.path() + ".backend") + ": unknown pose backend '" +
                    backend + "'; allowed values are " + known);
}

}  // namespace diffusion_facilitator
