#include "diffusion_facilitator/core/sim/scene_renderer.h"

#include <algorithm>
#include <cmath>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/pose/keypoint_formats.h"

namespace diffusion_facilitator {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Cheap deterministic value noise for textures (wood grain, plaster).
double hash2(int x, int y) {
  std::uint32_t h = static_cast<std::uint32_t>(x) * 374761393u + static_cast<std::uint32_t>(y) * 668265263u;
  h = (h ^ (h >> 13)) * 1274126177u;
  return ((h ^ (h >> 16)) & 0xffff) / 65535.0;
}

double valueNoise(double x, double y) {
  const int xi = static_cast<int>(std::floor(x)), yi = static_cast<int>(std::floor(y));
  const double fx = x - xi, fy = y - yi;
  const double sx = fx * fx * (3 - 2 * fx), sy = fy * fy * (3 - 2 * fy);
  const double a = hash2(xi, yi), b = hash2(xi + 1, yi), c = hash2(xi, yi + 1), d = hash2(xi + 1, yi + 1);
  return (a + (b - a) * sx) * (1 - sy) + (c + (d - c) * sx) * sy;
}

cv::Scalar scaled(const cv::Scalar& c, double k) {
  return cv::Scalar(std::clamp(c[0] * k, 0.0, 255.0), std::clamp(c[1] * k, 0.0, 255.0),
                    std::clamp(c[2] * k, 0.0, 255.0));
}

}  // namespace

SceneRenderer::SceneRenderer(const SimulatorConfig& config, const std::vector<BodyShape>& shapes,
                             const std::vector<SeatFrame>& seats, std::uint64_t seed)
    : config_(config), geometry_(config.image_width, config.image_height), shapes_(shapes), seats_(seats), rng_(seed) {
  if (shapes_.size() != seats_.size()) throw InputError("SceneRenderer: one body shape per seat is needed");
  if (config_.facilitator == FacilitatorSeat::kRobot) {
    const auto& specs = config_.scene.seats;
    if (specs.size() != seats_.size())
      throw InputError("SceneRenderer: the configuration has " + std::to_string(specs.size()) + " seats, the scene " +
                       std::to_string(seats_.size()));
    for (std::size_t i = 0; i < specs.size(); ++i)
      if (specs[i].role == Role::kFacilitator) empty_seat_ = static_cast<int>(i);
  }
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double light_az = u(rng_) * 2 * kPi - kPi;
  light_dir_ = Eigen::Vector3d(std::cos(light_az), -std::sin(light_az), 0.6).normalized();
  flicker_phase_ = u(rng_) * 10.0;
  buildBackground();
  // Sensor noise: a Gaussian field split into its positive and negative parts, so adding it is two
  // saturating 8-bit operations. A random window of a larger field is used per frame.
  const int pad = 64;
  cv::Mat noise(config_.image_height + pad, config_.image_width + pad, CV_16SC3);
  cv::RNG cv_rng(static_cast<std::uint64_t>(rng_()));
  cv_rng.fill(noise, cv::RNG::NORMAL, cv::Scalar::all(0), cv::Scalar::all(3.5));
  cv::Mat pos, neg;
  cv::max(noise, cv::Scalar::all(0), pos);
  cv::max(-noise, cv::Scalar::all(0), neg);
  pos.convertTo(noise_pos_, CV_8UC3);
  neg.convertTo(noise_neg_, CV_8UC3);
}

void SceneRenderer::buildBackground() {
  const int w = config_.image_width, h = config_.image_height;
  background_.create(h, w, CV_8UC3);
  const SceneParams& sc = config_.scene;
  const double floor_z = -sc.camera_height, ceil_z = 2.75 - sc.camera_height,
               table_z = sc.table_height - sc.camera_height;
  const double room_x = 3.4, room_y = 2.9;
  const double edge_el = std::atan2(table_z, sc.table_radius);
  table_row_ = std::min(h - 1, static_cast<int>(std::ceil((0.5 - edge_el / kPi) * h - 0.5)) + 1);
  // Wall colours (BGR), one per wall, and where the window, the door and a whiteboard are.
  const cv::Vec3d walls[4] = {{170, 196, 212}, {186, 200, 205}, {160, 186, 200}, {190, 205, 215}};
  const Eigen::Vector3d lamp1(0.8, 0.6, ceil_z - 0.05), lamp2(-1.0, -0.8, ceil_z - 0.05);
  const Eigen::Vector3d window_dir = light_dir_;
  cv::parallel_for_(cv::Range(0, h), [&](const cv::Range& rows) {
    for (int y = rows.start; y < rows.end; ++y) {
      cv::Vec3b* row = background_.ptr<cv::Vec3b>(y);
      for (int x = 0; x < w; ++x) {
        const Eigen::Vector3d d = geometry_.pixelToDirection(x, y);
        cv::Vec3d c;
        Eigen::Vector3d p;
        double shade = 1.0;
        const double horiz = std::hypot(d.x(), d.y());
        const double t_table = d.z() < -1e-9 ? table_z / d.z() : 1e9;
        if (t_table * horiz <= sc.table_radius) {
          // Table top: warm wood with grain rings and a darker rim.
          p = d * t_table;
          const double r = std::hypot(p.x(), p.y());
          const double grain = 0.5 + 0.5 * std::sin(p.x() * 60.0 + 4.0 * valueNoise(p.x() * 6, p.y() * 40));
          c = cv::Vec3d(40, 78, 120) * (0.85 + 0.15 * grain);
          if (r > sc.table_radius - 0.03) c *= 0.7;
        } else {
          double t = 1e9;
          int kind = 0;  // 1 floor, 2 ceiling, 3.. walls
          if (d.z() < -1e-9 && floor_z / d.z() < t) {
            t = floor_z / d.z();
            kind = 1;
          }
          if (d.z() > 1e-9 && ceil_z / d.z() < t) {
            t = ceil_z / d.z();
            kind = 2;
          }
          int wall = -1;
          if (std::fabs(d.x()) > 1e-9) {
            const double tw = room_x / std::fabs(d.x());
            if (tw < t) {
              t = tw;
              kind = 3;
              wall = d.x() > 0 ? 0 : 2;
            }
          }
          if (std::fabs(d.y()) > 1e-9) {
            const double tw = room_y / std::fabs(d.y());
            if (tw < t) {
              t = tw;
              kind = 3;
              wall = d.y() > 0 ? 1 : 3;
            }
          }
          p = d * t;
          if (kind == 1) {
            // Floor: wooden planks.
            const int plank = static_cast<int>(std::floor(p.y() / 0.16));
            const double v = 0.8 + 0.2 * hash2(plank, static_cast<int>(std::floor(p.x() / 1.2 + plank * 0.37)));
            c = cv::Vec3d(70, 105, 140) * v * (0.9 + 0.1 * valueNoise(p.x() * 30, p.y() * 3));
          } else if (kind == 2) {
            c = cv::Vec3d(225, 228, 230);
            for (const Eigen::Vector3d& lamp : {lamp1, lamp2})
              if (std::fabs(p.x() - lamp.x()) < 0.3 && std::fabs(p.y() - lamp.y()) < 0.6) c = cv::Vec3d(250, 252, 255);
          } else {
            c = walls[wall] * (0.94 + 0.06 * valueNoise(p.x() * 8 + p.y() * 8, p.z() * 8));
            const double along = (wall == 0 || wall == 2) ? p.y() : p.x();
            if (p.z() < floor_z + 0.1) c = cv::Vec3d(60, 70, 80);  // skirting board
            // The window on the wall the light comes from, a door and a whiteboard on others.
            const Eigen::Vector3d wd(d.x(), d.y(), 0);
            if (wd.normalized().dot(Eigen::Vector3d(window_dir.x(), window_dir.y(), 0).normalized()) > 0.97 &&
                p.z() > floor_z + 0.9 && p.z() < floor_z + 2.2) {
              c = cv::Vec3d(245, 238, 225);
              if (std::fmod(std::fabs(along) + 10.0, 0.6) < 0.04 || std::fabs(p.z() - (floor_z + 1.55)) < 0.025)
                c = cv::Vec3d(200, 200, 200);
            } else if (wall == 1 && along > 0.6 && along < 1.5 && p.z() < floor_z + 2.05) {
              c = cv::Vec3d(45, 75, 110);  // door
            } else if (wall == 3 && along > -1.2 && along < 0.6 && p.z() > floor_z + 0.95 && p.z() < floor_z + 1.9) {
              c = std::fabs(along + 0.3) > 0.86 || std::fabs(p.z() - (floor_z + 1.425)) > 0.44
                      ? cv::Vec3d(120, 120, 120)
                      : cv::Vec3d(238, 240, 240);
            }
          }
          // Light: lamps overhead and the window.
          const double dl = std::min((p - lamp1).squaredNorm(), (p - lamp2).squaredNorm());
          shade = 0.62 + 0.38 * std::exp(-dl / 6.0) + 0.15 * std::max(0.0, d.dot(window_dir));
        }
        if (t_table * horiz <= sc.table_radius) {
          const double dl = std::min((p - lamp1).squaredNorm(), (p - lamp2).squaredNorm());
          shade = 0.7 + 0.35 * std::exp(-dl / 4.0);
        }
        c *= shade;
        row[x] =
            cv::Vec3b(cv::saturate_cast<uchar>(c[0]), cv::saturate_cast<uchar>(c[1]), cv::saturate_cast<uchar>(c[2]));
      }
    }
  });
}

void SceneRenderer::drawPerson(cv::Mat& img, cv::Mat& above_table, std::size_t index, const Skeleton3D& sk,
                               double gain) {
  const BodyShape& shape = shapes_[index];
  const SeatFrame& seat = seats_[index];
  const double px_per_rad = config_.image_width / (2 * kPi);
  const Eigen::Vector2d ref = geometry_.projectPoint(sk.joints[kNeck]);
  // Points unwrapped around the neck, so a person across the seam is drawn in one piece (then shifted).
  auto proj = [&](const Eigen::Vector3d& p) {
    const Eigen::Vector2d q = geometry_.projectPoint(p);
    return cv::Point2d(ref.x() + geometry_.wrappedDx(ref.x(), q.x()), q.y());
  };
  auto radiusPx = [&](const Eigen::Vector3d& p, double r) { return std::max(1.0, r / p.norm() * px_per_rad); };
  // Shading: the side facing the light is brighter.
  const double lit = 0.5 + 0.5 * seat.right.dot(Eigen::Vector3d(light_dir_.x(), light_dir_.y(), 0).normalized());
  const double facing = 0.85 + 0.15 * std::max(0.0, seat.forward.dot(light_dir_));
  const double k = gain * facing;
  const cv::Scalar shirt = scaled(shape.shirt, k), shirt_dark = scaled(shape.shirt, k * 0.7),
                   shirt_light = scaled(shape.shirt, k * 1.18);
  const cv::Scalar skin = scaled(shape.skin, k), skin_dark = scaled(shape.skin, k * 0.78),
                   skin_light = scaled(shape.skin, k * 1.1);
  const cv::Scalar hair = scaled(shape.hair, k);
  const int shift = 4;  // sub-pixel precision of the drawing calls
  const double sc = 1 << shift;
  auto P = [&](const cv::Point2d& p, double off) { return cv::Point(cvRound((p.x + off) * sc), cvRound(p.y * sc)); };

  const auto& J = sk.joints;
  const cv::Point2d neck = proj(J[kNeck]), rs = proj(J[kRShoulder]), ls = proj(J[kLShoulder]), rh = proj(J[kRHip]),
                    lh = proj(J[kLHip]);
  const cv::Point2d head = proj(sk.head_center);
  const double head_r = radiusPx(sk.head_center, shape.head_radius);
  double min_x = std::min({rs.x, ls.x, rh.x, lh.x, head.x}) - 4 * head_r,
         max_x = std::max({rs.x, ls.x, rh.x, lh.x, head.x}) + 4 * head_r;
  std::vector<double> offsets = {0.0};
  if (min_x < 0) offsets.push_back(config_.image_width);
  if (max_x >= config_.image_width) offsets.push_back(-config_.image_width);

  for (double off : offsets) {
    // Torso (clipped by the table): a shaded quad widened at the shoulders, with a lit and a dark side.
    const double shoulder_pad = radiusPx(J[kRShoulder], 0.05);
    const cv::Point2d across = (rs - ls) * (1.0 / std::max(1.0, cv::norm(rs - ls)));
    const cv::Point torso[4] = {P(rs + across * shoulder_pad, off), P(ls - across * shoulder_pad, off),
                                P(lh - across * 3.0, off), P(rh + across * 3.0, off)};
    cv::fillConvexPoly(above_table, torso, 4, shirt, cv::LINE_AA, shift);
    const cv::Point2d mid_top = (rs + ls) * 0.5, mid_bot = (rh + lh) * 0.5;
    const bool right_lit = lit > 0.5;
    const cv::Point2d s_edge = right_lit ? rs + across * shoulder_pad : ls - across * shoulder_pad;
    const cv::Point2d h_edge = right_lit ? rh + across * 3.0 : lh - across * 3.0;
    const cv::Point2d o_edge = right_lit ? ls - across * shoulder_pad : rs + across * shoulder_pad;
    const cv::Point2d oh_edge = right_lit ? lh - across * 3.0 : rh + across * 3.0;
    const cv::Point lit_half[4] = {P(mid_top * 0.6 + s_edge * 0.4, off), P(s_edge * 0.9 + mid_top * 0.1, off),
                                   P(h_edge * 0.9 + mid_bot * 0.1, off), P(mid_bot * 0.6 + h_edge * 0.4, off)};
    cv::fillConvexPoly(above_table, lit_half, 4, shirt_light, cv::LINE_AA, shift);
    const cv::Point dark_half[4] = {P(o_edge * 0.75 + mid_top * 0.25, off), P(o_edge, off), P(oh_edge, off),
                                    P(oh_edge * 0.75 + mid_bot * 0.25, off)};
    cv::fillConvexPoly(above_table, dark_half, 4, shirt_dark, cv::LINE_AA, shift);
    // Neck.
    cv::line(img, P(neck, off), P(head, off), skin_dark, std::max(2, cvRound(head_r * 0.7)), cv::LINE_AA, shift);

    // Arms: upper arm in the shirt's colour, forearm in sleeve or skin, a lighter stripe for roundness.
    for (int side = 0; side < 2; ++side) {
      const int sj = side == 0 ? kRShoulder : kLShoulder, ej = side == 0 ? kRElbow : kLElbow,
                wj = side == 0 ? kRWrist : kLWrist;
      const cv::Point2d s = proj(J[sj]), e = proj(J[ej]), wr = proj(J[wj]);
      const int up_t = std::max(2, cvRound(2 * radiusPx(J[ej], 0.048)));
      const int fo_t = std::max(2, cvRound(2 * radiusPx(J[wj], 0.038)));
      const cv::Scalar fore = shape.long_sleeves ? shirt : skin;
      const cv::Scalar fore_light = shape.long_sleeves ? shirt_light : skin_light;
      cv::line(img, P(s, off), P(e, off), shirt, up_t, cv::LINE_AA, shift);
      cv::circle(img, P(e, off), cvRound(up_t * 0.5 * sc), shirt, cv::FILLED, cv::LINE_AA, shift);
      cv::line(img, P(e, off), P(wr, off), fore, fo_t, cv::LINE_AA, shift);
      const cv::Point2d o(right_lit ? 1.0 : -1.0, -1.0);
      cv::line(img, P(s + o * (up_t * 0.2), off), P(e + o * (up_t * 0.2), off), shirt_light, std::max(1, up_t / 3),
               cv::LINE_AA, shift);
      cv::line(img, P(e + o * (fo_t * 0.2), off), P(wr + o * (fo_t * 0.2), off), fore_light, std::max(1, fo_t / 3),
               cv::LINE_AA, shift);
      // Hand: a skin-coloured blob a little beyond the wrist.
      const cv::Point2d dir = (wr - e) * (1.0 / std::max(1.0, cv::norm(wr - e)));
      const double hand_r = radiusPx(J[wj], 0.045);
      cv::circle(img, P(wr + dir * hand_r * 0.8, off), cvRound(hand_r * sc), skin, cv::FILLED, cv::LINE_AA, shift);
      cv::circle(img, P(wr + dir * hand_r * 0.8 + o * (hand_r * 0.3), off), cvRound(hand_r * 0.5 * sc), skin_light,
                 cv::FILLED, cv::LINE_AA, shift);
    }

    // Head: hair behind, the face shifted toward where the person looks, eyes, mouth, shading.
    const cv::Point2d face_dir = proj(sk.head_center + sk.head_forward * shape.head_radius) - head;
    const cv::Point2d hair_c = head - face_dir * 0.35 + cv::Point2d(0, -head_r * 0.12);
    const cv::Size2d hair_axes(head_r * 1.08, head_r * (shape.long_hair ? 1.35 : 1.12));
    cv::ellipse(img,
                cv::RotatedRect(
                    cv::Point2f(static_cast<float>(hair_c.x + off),
                                static_cast<float>(hair_c.y + (shape.long_hair ? head_r * 0.25 : 0.0))),
                    cv::Size2f(static_cast<float>(hair_axes.width * 2), static_cast<float>(hair_axes.height * 2)), 0),
                hair, cv::FILLED, cv::LINE_AA);
    const cv::Point2d face_c = head + face_dir * 0.25 + cv::Point2d(0, head_r * 0.08);
    const double facing_cam = std::max(0.0, sk.head_forward.dot((-sk.head_center).normalized()));
    const cv::Size2d face_axes(head_r * (0.78 + 0.12 * facing_cam), head_r * 1.02);
    cv::ellipse(img,
                cv::RotatedRect(
                    cv::Point2f(static_cast<float>(face_c.x + off), static_cast<float>(face_c.y)),
                    cv::Size2f(static_cast<float>(face_axes.width * 2), static_cast<float>(face_axes.height * 2)), 0),
                skin, cv::FILLED, cv::LINE_AA);
    const cv::Point2d lit_c = face_c + cv::Point2d((right_lit ? 0.25 : -0.25) * head_r, -0.2 * head_r);
    cv::ellipse(
        img,
        cv::RotatedRect(
            cv::Point2f(static_cast<float>(lit_c.x + off), static_cast<float>(lit_c.y)),
            cv::Size2f(static_cast<float>(face_axes.width * 1.1), static_cast<float>(face_axes.height * 1.1)), 0),
        skin_light, cv::FILLED, cv::LINE_AA);
    // Fringe over the forehead.
    cv::ellipse(
        img,
        cv::RotatedRect(cv::Point2f(static_cast<float>(face_c.x + off), static_cast<float>(face_c.y - head_r * 0.8)),
                        cv::Size2f(static_cast<float>(face_axes.width * 1.9), static_cast<float>(head_r * 0.7)), 0),
        hair, cv::FILLED, cv::LINE_AA);
    if (sk.visible[kREye] || sk.visible[kLEye]) {
      const double eye_r = std::max(1.0, head_r * 0.12);
      for (int ej : {kREye, kLEye})
        if (sk.visible[ej])
          cv::circle(img, P(proj(J[ej]), off), cvRound(eye_r * sc), cv::Scalar(40, 35, 35) * gain, cv::FILLED,
                     cv::LINE_AA, shift);
      const cv::Point2d nose = proj(J[kNose]);
      cv::circle(img, P(nose, off), cvRound(head_r * 0.12 * sc), skin_dark, cv::FILLED, cv::LINE_AA, shift);
      const cv::Point2d mouth = nose + (nose - (proj(J[kREye]) + proj(J[kLEye])) * 0.5) * 0.9;
      cv::line(img, P(mouth - cv::Point2d(head_r * 0.22, 0), off), P(mouth + cv::Point2d(head_r * 0.22, 0), off),
               scaled(cv::Scalar(80, 80, 150), gain), std::max(1, cvRound(head_r * 0.1)), cv::LINE_AA, shift);
    }
  }
}

cv::Mat SceneRenderer::render(const SimFrame& frame) {
  cv::Mat out;
  render(frame, out);
  return out;
}

void SceneRenderer::render(const SimFrame& frame, cv::Mat& out) {
  if (frame.skeletons.size() != seats_.size())
    throw InputError("SceneRenderer::render: the frame has " + std::to_string(frame.skeletons.size()) +
                     " skeletons, the scene " + std::to_string(seats_.size()) + " seats");
  const double t = frame.stamp;
  // Lighting: slow drift (clouds), a faint mains flicker and a small colour-temperature swing.
  std::normal_distribution<double> n(0.0, 1.0);
  const double gain = 1.0 + 0.06 * std::sin(2 * kPi * t / 41.0 + flicker_phase_) +
                      0.025 * std::sin(2 * kPi * t / 6.7 + 2 * flicker_phase_) + 0.006 * n(rng_);
  const double warm = 0.03 * std::sin(2 * kPi * t / 53.0 + flicker_phase_);
  const cv::Scalar tint(gain * (1.0 - warm), gain, gain * (1.0 + warm));
  out.create(background_.size(), CV_8UC3);
  const int h = background_.rows;
  cv::parallel_for_(cv::Range(0, h), [&](const cv::Range& rows) {
    cv::multiply(background_.rowRange(rows.start, rows.end), tint, out.rowRange(rows.start, rows.end));
  });
  // Nearest last: people are drawn far to near (all seats are similar, but layouts may differ).
  std::vector<std::size_t> order(seats_.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return frame.skeletons[a].joints[kNeck].norm() > frame.skeletons[b].joints[kNeck].norm();
  });
  cv::Mat above_table = out.rowRange(0, table_row_);
  // The robot's seat stays empty (drawing people takes nothing from rng_, so the lighting and the noise are
  // those of the human session's frames).
  for (std::size_t i : order)
    if (static_cast<int>(i) != empty_seat_) drawPerson(out, above_table, i, frame.skeletons[i], gain);
  // Sensor noise.
  std::uniform_int_distribution<int> ox(0, noise_pos_.cols - out.cols), oy(0, noise_pos_.rows - out.rows);
  const int x0 = ox(rng_), y0 = oy(rng_);
  cv::parallel_for_(cv::Range(0, h), [&](const cv::Range& rows) {
    cv::Mat dst = out.rowRange(rows.start, rows.end);
    const cv::Rect win(x0, y0 + rows.start, out.cols, rows.end - rows.start);
    cv::add(dst, noise_pos_(win), dst);
    cv::subtract(dst, noise_neg_(win), dst);
  });
}

}  // namespace diffusion_facilitator
