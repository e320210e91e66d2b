// A seated person as a 3D upper-body skeleton with BODY_25 joints, and its projection into the frame.
//
// Each person lives in a seat frame: origin at the hip centre on the chair, `forward` pointing at the table
// centre (the camera), `right` the sitter's right, `up` vertical. Positions are metres in the camera frame
// of EquirectGeometry (x forward, y left, z up, origin at the lens).
#pragma once

#include <array>
#include <random>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "diffusion_facilitator/core/pose/equirect_geometry.h"
#include "diffusion_facilitator/core/pose/keypoint.h"
#include "diffusion_facilitator/core/sim/sim_config.h"

namespace diffusion_facilitator {

// Body measurements and looks of one person, drawn once per session.
struct BodyShape {
  double hip_height = 0.50;    // above the floor when seated
  double torso_length = 0.50;  // mid-hip to neck
  double shoulder_half = 0.19;
  double hip_half = 0.12;
  double upper_arm = 0.29;
  double forearm = 0.27;
  double head_radius = 0.105;
  double thigh = 0.45;
  double shin = 0.46;
  cv::Scalar skin;  // BGR
  cv::Scalar shirt;
  cv::Scalar trousers;
  cv::Scalar hair;
  bool long_hair = false;
  bool long_sleeves = true;
};

BodyShape sampleBodyShape(std::mt19937_64& rng);

struct SeatFrame {
  Eigen::Vector3d origin;   // hip centre, camera frame
  Eigen::Vector3d forward;  // horizontal, toward the camera axis
  Eigen::Vector3d right;
  Eigen::Vector3d up;
  Eigen::Vector3d toWorld(const Eigen::Vector3d& local) const {  // local = (forward, right, up)
    return origin + forward * local.x() + right * local.y() + up * local.z();
  }
};

SeatFrame makeSeatFrame(const SeatSpec& seat, const SceneParams& scene, const BodyShape& shape);

// What changes frame to frame.
struct BodyState {
  double lean_forward = 0.05;             // radians, torso pitch toward the table
  double sway = 0.0;                      // metres, sideways shift of the shoulders
  double breathing = 0.0;                 // metres, rise of the shoulders
  Eigen::Vector3d head_forward{1, 0, 0};  // horizontal gaze direction, camera frame (unit)
  double head_pitch = 0.0;                // radians, positive looks down (a nod)
  Eigen::Vector3d wrist_local[2];         // right [0] and left [1] wrist, seat frame (forward, right, up)
};

struct Skeleton3D {
  std::array<Eigen::Vector3d, 25> joints;
  std::array<bool, 25> visible{};  // not hidden by the table or by the head itself
  Eigen::Vector3d head_center;
  Eigen::Vector3d head_forward;  // unit, including pitch
  Eigen::Vector3d head_up;
  Eigen::Vector3d elbow_pole[2];
};

Skeleton3D buildSkeleton(const SeatFrame& seat, const BodyShape& shape, const BodyState& state,
                         const SceneParams& scene);

// The clean BODY_25 pose (confidence 1 for visible joints, missing otherwise), x wrapped into [0, W).
Body25Pose projectSkeleton(const Skeleton3D& skeleton, const EquirectGeometry& geometry);

// Resting wrist position of each hand on the table edge, seat frame.
Eigen::Vector3d restingWrist(int side, const BodyShape& shape, const SceneParams& scene);
// Shoulder position in the seat frame (without lean), for gestures that reach from it.
Eigen::Vector3d shoulderLocal(int side, const BodyShape& shape);

}  // namespace diffusion_facilitator
