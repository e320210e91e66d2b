// Shared by the pose tests: the hand labels of test/data/pose/opencv_doc_labels.yaml, the installed
// opencv-doc photos and the PoseNet model cache, with clear skips when something is not installed.
#pragma once

#include <cmath>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>
#include <opencv2/imgcodecs.hpp>

#include "diffusion_facilitator/core/pose/keypoint_formats.h"
#include "diffusion_facilitator/core/pose/movenet_detector.h"
#include "diffusion_facilitator/core/pose/posenet_model.h"

namespace diffusion_facilitator::test {

inline const char* kOpenCvDocExamples = "/usr/share/doc/opencv-doc/examples";

struct LabelledPerson {
  std::string name;
  std::vector<std::pair<int, cv::Point2d>> keypoints;  // BODY_25 index, photo pixels
};
struct LabelledPhoto {
  std::string file;  // absolute
  int paste_x = 0, paste_y = 0;
  std::vector<LabelledPerson> people;
};

inline std::vector<LabelledPhoto> loadLabels() {
  const YAML::Node root = YAML::LoadFile(std::string(DF_TEST_DATA_DIR) + "/pose/opencv_doc_labels.yaml");
  std::vector<LabelledPhoto> photos;
  for (const auto& p : root["photos"]) {
    LabelledPhoto photo;
    photo.file = std::string(kOpenCvDocExamples) + "/" + p["file"].as<std::string>();
    photo.paste_x = p["paste_x"].as<int>();
    photo.paste_y = p["paste_y"].as<int>();
    for (const auto& q : p["people"]) {
      LabelledPerson person;
      person.name = q["name"].as<std::string>();
      for (const auto& kp : q["keypoints"]) {
        const int index = jointIndex(KeypointFormat::kBody25, kp.first.as<std::string>());
        if (index < 0) throw std::runtime_error("unknown joint " + kp.first.as<std::string>());
        person.keypoints.push_back({index, {kp.second[0].as<double>(), kp.second[1].as<double>()}});
      }
      photo.people.push_back(person);
    }
    photos.push_back(photo);
  }
  return photos;
}

inline bool fileExists(const std::string& path) { return std::ifstream(path).good(); }

// Both pose models scripts/install-models.sh installs (MoveNet, the default, and PoseNet).
inline bool poseModelsInstalled() {
  for (const ModelFiles& files : {defaultMoveNetFiles(), defaultPoseNetFiles()})
    if (!fileExists(files.topology_path) || !fileExists(files.weights_path)) return false;
  return true;
}

#define DF_SKIP_WITHOUT_POSE_MODELS()                                                                       \
  if (!::diffusion_facilitator::test::poseModelsInstalled())                                                \
  GTEST_SKIP() << "MoveNet/PoseNet weights not installed in " << ::diffusion_facilitator::defaultModelDir() \
               << "; run scripts/install-models.sh"

#define DF_SKIP_WITHOUT_OPENCV_DOC()                                                                              \
  if (!::diffusion_facilitator::test::fileExists(std::string(::diffusion_facilitator::test::kOpenCvDocExamples) + \
                                                 "/data/messi5.jpg"))                                             \
  GTEST_SKIP() << "Debian package opencv-doc is not installed (photos of real people); apt-get install opencv-doc"

}  // namespace diffusion_facilitator::test
