#include "diffusion_facilitator/core/sim/body_model.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

#include "diffusion_facilitator/core/pose/keypoint_formats.h"

namespace diffusion_facilitator {
namespace {

double uniform(std::mt19937_64& rng, double lo, double hi) {
  return std::uniform_real_distribution<double>(lo, hi)(rng);
}

// A point below the table top whose line of sight from the lens crosses the table top is hidden.
bool hiddenByTable(const Eigen::Vector3d& p, const SceneParams& scene) {
  const double table_z = scene.table_height - scene.camera_height;  // negative: the table is below the lens
  if (p.z() >= table_z) return false;
  const double s = table_z / p.z();
  const double r = s * std::hypot(p.x(), p.y());
  return r <= scene.table_radius;
}

// Elbow of a two-bone arm: on the circle of reachable elbows, on the side of `pole`.
Eigen::Vector3d solveElbow(const Eigen::Vector3d& shoulder, Eigen::Vector3d& wrist, double l1, double l2,
                           const Eigen::Vector3d& pole) {
  Eigen::Vector3d d = wrist - shoulder;
  double len = d.norm();
  const double max_len = (l1 + l2) * 0.995, min_len = std::fabs(l1 - l2) + 0.02;
  if (len < 1e-6) {
    d = Eigen::Vector3d(0, 0, -1);
    len = min_len;
  }
  const Eigen::Vector3d u = d / len;
  if (len > max_len || len < min_len) {
    len = std::clamp(len, min_len, max_len);
    wrist = shoulder + u * len;  // out of reach: the hand stops where the arm does
  }
  const double a = (l1 * l1 - l2 * l2 + len * len) / (2 * len);
  const double h = std::sqrt(std::max(0.0, l1 * l1 - a * a));
  Eigen::Vector3d v = pole - pole.dot(u) * u;
  if (v.norm() < 1e-6) v = u.unitOrthogonal();
  v.normalize();
  return shoulder + a * u + h * v;
}

}  // namespace

BodyShape sampleBodyShape(std::mt19937_64& rng) {
  BodyShape s;
  const double k = uniform(rng, 0.92, 1.08);
  s.hip_height = 0.48 + uniform(rng, -0.02, 0.03);
  s.torso_length *= k;
  s.shoulder_half *= uniform(rng, 0.9, 1.1) * k;
  s.hip_half *= uniform(rng, 0.9, 1.15);
  s.upper_arm *= k;
  s.forearm *= k;
  s.head_radius *= uniform(rng, 0.95, 1.05);
  s.thigh *= k;
  s.shin *= k;
  // Skin tones from light to dark (BGR), clothing from a palette of plausible colours.
  static const cv::Scalar skins[] = {{189, 214, 245}, {160, 190, 230}, {130, 165, 215}, {100, 140, 190},
                                     {75, 105, 160},  {55, 80, 120},   {145, 180, 224}, {115, 150, 200}};
  static const cv::Scalar shirts[] = {{60, 40, 30},   {180, 120, 40}, {40, 40, 160},   {200, 200, 200},
                                      {50, 120, 60},  {30, 30, 30},   {120, 80, 140},  {40, 150, 200},
                                      {150, 150, 60}, {90, 60, 120},  {210, 170, 120}, {70, 70, 90}};
  static const cv::Scalar trousers[] = {{60, 40, 30}, {40, 40, 40}, {110, 90, 70}, {130, 110, 90}, {30, 30, 60}};
  static const cv::Scalar hairs[] = {{20, 20, 25},    {30, 45, 70}, {60, 90, 130},
                                     {140, 160, 180}, {40, 40, 45}, {25, 50, 100}};
  std::uniform_int_distribution<int> pick_skin(0, 7), pick_shirt(0, 11), pick_trousers(0, 4), pick_hair(0, 5);
  s.skin = skins[pick_skin(rng)];
  s.shirt = shirts[pick_shirt(rng)];
  s.trousers = trousers[pick_trousers(rng)];
  s.hair = hairs[pick_hair(rng)];
  s.long_hair = uniform(rng, 0, 1) < 0.4;
  s.long_sleeves = uniform(rng, 0, 1) < 0.6;
  return s;
}

SeatFrame makeSeatFrame(const SeatSpec& seat, const SceneParams& scene, const BodyShape& shape) {
  SeatFrame f;
  // EquirectGeometry: the direction at azimuth az is (cos az, -sin az, 0).
  const Eigen::Vector3d out(std::cos(seat.azimuth), -std::sin(seat.azimuth), 0.0);
  f.origin = out * scene.seat_distance + Eigen::Vector3d(0, 0, shape.hip_height - scene.camera_height);
  f.forward = -out;
  f.up = Eigen::Vector3d::UnitZ();
  f.right = f.forward.cross(f.up);
  return f;
}

Eigen::Vector3d shoulderLocal(int side, const BodyShape& shape) {
  const double sign = side == 0 ? 1.0 : -1.0;
  return {0.02, sign * shape.shoulder_half, shape.torso_length - 0.03};
}

Eigen::Vector3d restingWrist(int side, const BodyShape& shape, const SceneParams& scene) {
  const double sign = side == 0 ? 1.0 : -1.0;
  const double table_edge = scene.seat_distance - scene.table_radius;
  return {table_edge + 0.06, sign * (shape.shoulder_half - 0.05), scene.table_height - shape.hip_height + 0.04};
}

Skeleton3D buildSkeleton(const SeatFrame& seat, const BodyShape& shape, const BodyState& state,
                         const SceneParams& scene) {
  Skeleton3D sk;
  auto& J = sk.joints;
  const Eigen::Vector3d& f = seat.forward;
  const Eigen::Vector3d& r = seat.right;
  const Eigen::Vector3d& u = seat.up;
  const Eigen::Vector3d hip = seat.origin;
  J[kMidHip] = hip;
  J[kRHip] = hip + r * shape.hip_half;
  J[kLHip] = hip - r * shape.hip_half;
  // Legs: thighs forward under the table, shins down to the floor.
  const double floor_z = -scene.camera_height;
  for (int side = 0; side < 2; ++side) {
    const double sign = side == 0 ? 1.0 : -1.0;
    const Eigen::Vector3d h = hip + r * sign * shape.hip_half;
    const Eigen::Vector3d knee = h + f * shape.thigh + u * 0.03 + r * sign * 0.03;
    Eigen::Vector3d ankle = knee + f * 0.08 - u * shape.shin;
    ankle.z() = std::max(ankle.z(), floor_z + 0.08);
    const Eigen::Vector3d heel = ankle - f * 0.05 - u * 0.06;
    const Eigen::Vector3d big = ankle + f * 0.17 - u * 0.07 - r * sign * 0.02;
    const Eigen::Vector3d small = ankle + f * 0.15 - u * 0.07 + r * sign * 0.03;
    J[side == 0 ? kRKnee : kLKnee] = knee;
    J[side == 0 ? kRAnkle : kLAnkle] = ankle;
    J[side == 0 ? kRHeel : kLHeel] = heel;
    J[side == 0 ? kRBigToe : kLBigToe] = big;
    J[side == 0 ? kRSmallToe : kLSmallToe] = small;
  }
  // Torso: pitched forward by lean, shoulders shifted by sway and raised by breathing.
  const Eigen::Vector3d spine = (u * std::cos(state.lean_forward) + f * std::sin(state.lean_forward)).normalized();
  const Eigen::Vector3d neck = hip + spine * (shape.torso_length + state.breathing) + r * state.sway;
  J[kNeck] = neck;
  for (int side = 0; side < 2; ++side) {
    const double sign = side == 0 ? 1.0 : -1.0;
    const Eigen::Vector3d shoulder = neck + r * sign * shape.shoulder_half - spine * 0.03;
    Eigen::Vector3d wrist = seat.toWorld(state.wrist_local[side]);
    // Elbows hang down and a little out and back.
    const Eigen::Vector3d pole = -u * 1.0 + r * sign * 0.45 - f * 0.35;
    const Eigen::Vector3d elbow = solveElbow(shoulder, wrist, shape.upper_arm, shape.forearm, pole);
    J[side == 0 ? kRShoulder : kLShoulder] = shoulder;
    J[side == 0 ? kRElbow : kLElbow] = elbow;
    J[side == 0 ? kRWrist : kLWrist] = wrist;
    sk.elbow_pole[side] = pole;
  }
  // Head: turned by head_forward, pitched by head_pitch.
  Eigen::Vector3d hf = state.head_forward - state.head_forward.dot(u) * u;
  if (hf.norm() < 1e-6) hf = f;
  hf.normalize();
  const Eigen::Vector3d hr = hf.cross(u);
  const Eigen::Vector3d fwd = (hf * std::cos(state.head_pitch) - u * std::sin(state.head_pitch)).normalized();
  const Eigen::Vector3d hu = hr.cross(fwd).normalized();
  const Eigen::Vector3d head = neck + spine * 0.05 + hu * (shape.head_radius * 0.95) + fwd * 0.015;
  sk.head_center = head;
  sk.head_forward = fwd;
  sk.head_up = hu;
  const double hrad = shape.head_radius;
  J[kNose] = head + fwd * hrad * 0.98 - hu * hrad * 0.15;
  J[kREye] = head + fwd * hrad * 0.82 + hu * hrad * 0.22 + hr * hrad * 0.33;
  J[kLEye] = head + fwd * hrad * 0.82 + hu * hrad * 0.22 - hr * hrad * 0.33;
  J[kREar] = head + hr * hrad * 0.78 - fwd * hrad * 0.05;
  J[kLEar] = head - hr * hrad * 0.78 - fwd * hrad * 0.05;

  for (int j = 0; j < 25; ++j) sk.visible[j] = !hiddenByTable(J[j], scene);
  // The face and the ears are hidden when turned away from the lens.
  const Eigen::Vector3d to_cam = (-head).normalized();
  const double face = fwd.dot(to_cam);
  for (int j : {kNose, kREye, kLEye}) sk.visible[j] = sk.visible[j] && face > -0.15;
  sk.visible[kREar] = sk.visible[kREar] && hr.dot(to_cam) > -0.45;
  sk.visible[kLEar] = sk.visible[kLEar] && (-hr).dot(to_cam) > -0.45;
  return sk;
}

Body25Pose projectSkeleton(const Skeleton3D& skeleton, const EquirectGeometry& geometry) {
  Body25Pose pose{};
  for (int j = 0; j < 25; ++j) {
    if (!skeleton.visible[j]) continue;
    const Eigen::Vector2d px = geometry.projectPoint(skeleton.joints[j]);
    pose[j] = {px.x(), px.y(), 1.0};
  }
  return pose;
}

}  // namespace diffusion_facilitator
