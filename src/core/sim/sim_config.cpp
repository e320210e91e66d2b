#include "diffusion_facilitator/core/sim/sim_config.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

#include "diffusion_facilitator/core/errors.h"

namespace diffusion_facilitator {
namespace {

constexpr double kPi = 3.14159265358979323846;

double wrapAngle(double a) {
  a = std::fmod(a + kPi, 2 * kPi);
  if (a < 0) a += 2 * kPi;
  return a - kPi;
}

std::vector<std::string> readStringList(const ConfigNode& node, const std::string& key,
                                        const std::vector<std::string>& fallback) {
  const YAML::Node n = node.yaml()[key];
  if (!n.IsDefined() || n.IsNull()) return fallback;
  const std::string where = (node.path().empty() ? "" : node.path() + ".") + key;
  if (!n.IsSequence()) throw ConfigError(where + ": expected a list of strings");
  std::vector<std::string> out;
  for (const auto& item : n) {
    if (!item.IsScalar()) throw ConfigError(where + ": expected a list of strings");
    out.push_back(item.Scalar());
  }
  return out;
}

StyleParams readStyle(const ConfigNode& n, StyleParams s) {
  n.rejectUnknownKeys({"speak_share", "speak_gesture_rate", "listen_gesture_rate", "gesture_min_m", "gesture_max_m",
                       "stroke_min_s", "stroke_max_s", "strokes_min", "strokes_max", "invite_reach_m",
                       "idle_drift_m", "sway_m", "nod_amplitude_rad", "rhythm_rate", "rhythm_amplitude_m",
                       "rhythm_hz", "outlier_max_px"});
  s.speak_share = n.getDouble("speak_share", s.speak_share, 0.0, 0.9);
  s.speak_gesture_rate = n.getDouble("speak_gesture_rate", s.speak_gesture_rate, 0.0, 600.0);
  s.listen_gesture_rate = n.getDouble("listen_gesture_rate", s.listen_gesture_rate, 0.0, 600.0);
  s.gesture_min_m = n.getDouble("gesture_min_m", s.gesture_min_m, 0.0, 1.0);
  s.gesture_max_m = n.getDouble("gesture_max_m", s.gesture_max_m, s.gesture_min_m, 1.0);
  s.stroke_min_s = n.getDouble("stroke_min_s", s.stroke_min_s, 0.05, 10.0);
  s.stroke_max_s = n.getDouble("stroke_max_s", s.stroke_max_s, s.stroke_min_s, 10.0);
  s.strokes_min = static_cast<int>(n.getInt("strokes_min", s.strokes_min, 1, 50));
  s.strokes_max = static_cast<int>(n.getInt("strokes_max", s.strokes_max, s.strokes_min, 50));
  s.invite_reach_m = n.getDouble("invite_reach_m", s.invite_reach_m, 0.0, 0.8);
  s.idle_drift_m = n.getDouble("idle_drift_m", s.idle_drift_m, 0.0, 0.2);
  s.sway_m = n.getDouble("sway_m", s.sway_m, 0.0, 0.2);
  s.nod_amplitude_rad = n.getDouble("nod_amplitude_rad", s.nod_amplitude_rad, 0.0, 0.6);
  s.rhythm_rate = n.getDouble("rhythm_rate", s.rhythm_rate, 0.0, 60.0);
  s.rhythm_amplitude_m = n.getDouble("rhythm_amplitude_m", s.rhythm_amplitude_m, 0.0, 0.5);
  s.rhythm_hz = n.getDouble("rhythm_hz", s.rhythm_hz, 0.2, 5.0);
  s.outlier_max_px = n.getDouble("outlier_max_px", s.outlier_max_px, 0.0, 2000.0);
  return s;
}

}  // namespace

const std::vector<std::string>& styleNames() {
  static const std::vector<std::string> names = {"teacher", "musician", "music_teacher"};
  return names;
}

std::string styleName(FacilitatorStyle style) {
  switch (style) {
    case FacilitatorStyle::kTeacher: return "teacher";
    case FacilitatorStyle::kMusician: return "musician";
    case FacilitatorStyle::kMusicTeacher: return "music_teacher";
  }
  return "teacher";
}

FacilitatorStyle parseFacilitatorStyle(const std::string& name) {
  if (name == "teacher") return FacilitatorStyle::kTeacher;
  if (name == "musician") return FacilitatorStyle::kMusician;
  if (name == "music_teacher" || name == "music-teacher") return FacilitatorStyle::kMusicTeacher;
  throw ConfigError("unknown facilitator style '" + name + "'; allowed: teacher, musician, music_teacher");
}

const std::vector<std::string>& facilitatorSeatNames() {
  static const std::vector<std::string> names = {"human", "robot"};
  return names;
}

std::string facilitatorSeatName(FacilitatorSeat seat) {
  return seat == FacilitatorSeat::kRobot ? "robot" : "human";
}

FacilitatorSeat parseFacilitatorSeat(const std::string& name) {
  if (name == "human") return FacilitatorSeat::kHuman;
  if (name == "robot") return FacilitatorSeat::kRobot;
  throw ConfigError("unknown facilitator '" + name + "'; allowed: human, robot");
}

std::int64_t SimulatorConfig::frameCount() const {
  return static_cast<std::int64_t>(std::llround(duration_s * fps));
}

std::vector<SeatSpec> defaultSeats() {
  std::vector<SeatSpec> seats;
  const double deg[] = {0, 60, 120, 180, -120, -60};
  for (int i = 0; i < 6; ++i)
    seats.push_back({i, i == 0 ? Role::kFacilitator : Role::kParticipant, wrapAngle(deg[i] * kPi / 180.0)});
  return seats;
}

// Calibrated so that the facilitator's right-wrist displacement on the estimator-like keypoints matches
// Table II of the paper (see docs/simulator.md for the figures and the test that checks them).
StyleParams defaultStyleParams(FacilitatorStyle style) {
  StyleParams s;
  s.speak_share = 0.35;
  switch (style) {
    case FacilitatorStyle::kTeacher:  // mostly still; occasional pointing and explaining gestures
      s.speak_gesture_rate = 25.0;
      s.listen_gesture_rate = 15.0;
      s.gesture_min_m = 0.10;
      s.gesture_max_m = 0.40;
      s.stroke_min_s = 0.25;
      s.stroke_max_s = 0.45;
      s.strokes_min = 1;
      s.strokes_max = 3;
      s.invite_reach_m = 0.38;
      s.idle_drift_m = 0.004;
      s.sway_m = 0.0;
      s.nod_amplitude_rad = 0.10;
      s.rhythm_rate = 0.0;
      s.outlier_max_px = 176.0;
      break;
    case FacilitatorStyle::kMusician:  // frequent quick medium gestures, beats time now and then, sways
      s.speak_gesture_rate = 25.0;
      s.listen_gesture_rate = 20.0;
      s.gesture_min_m = 0.12;
      s.gesture_max_m = 0.55;
      s.stroke_min_s = 0.18;
      s.stroke_max_s = 0.32;
      s.strokes_min = 2;
      s.strokes_max = 4;
      s.invite_reach_m = 0.32;
      s.idle_drift_m = 0.006;
      s.sway_m = 0.02;
      s.nod_amplitude_rad = 0.14;
      s.rhythm_rate = 3.0;
      s.rhythm_amplitude_m = 0.06;
      s.rhythm_hz = 2.0;
      s.outlier_max_px = 90.0;
      break;
    case FacilitatorStyle::kMusicTeacher:  // large, frequent, expressive gestures and conducting
      s.speak_gesture_rate = 35.0;
      s.listen_gesture_rate = 34.0;
      s.gesture_min_m = 0.30;
      s.gesture_max_m = 0.70;
      s.stroke_min_s = 0.18;
      s.stroke_max_s = 0.32;
      s.strokes_min = 3;
      s.strokes_max = 6;
      s.invite_reach_m = 0.42;
      s.idle_drift_m = 0.006;
      s.sway_m = 0.015;
      s.nod_amplitude_rad = 0.16;
      s.rhythm_rate = 6.0;
      s.rhythm_amplitude_m = 0.10;
      s.rhythm_hz = 1.6;
      s.outlier_max_px = 125.0;
      break;
  }
  return s;
}

void validateSeats(const std::vector<SeatSpec>& seats, double min_separation) {
  if (seats.size() < 2)
    throw ConfigError("scene: a discussion needs at least 2 seats, got " + std::to_string(seats.size()));
  int facilitators = 0;
  std::set<int> ids;
  for (const SeatSpec& s : seats) {
    if (s.role == Role::kFacilitator) ++facilitators;
    if (s.role == Role::kUnknown) throw ConfigError("scene.seat_roles: role must be facilitator or participant");
    if (s.id < 0 || !ids.insert(s.id).second)
      throw ConfigError("scene: seat ids must be unique and non-negative (id " + std::to_string(s.id) + ")");
    if (!std::isfinite(s.azimuth)) throw ConfigError("scene.seat_azimuths_deg: azimuth is not finite");
  }
  if (facilitators != 1)
    throw ConfigError("scene.seat_roles: exactly one seat must be the facilitator, got " +
                      std::to_string(facilitators));
  for (std::size_t i = 0; i < seats.size(); ++i)
    for (std::size_t j = i + 1; j < seats.size(); ++j) {
      const double d = std::fabs(wrapAngle(seats[i].azimuth - seats[j].azimuth));
      if (d < min_separation) {
        std::ostringstream msg;
        msg << "scene.seat_azimuths_deg: seats " << seats[i].id << " and " << seats[j].id << " are "
            << d * 180.0 / kPi << " degrees apart; people need at least " << min_separation * 180.0 / kPi
            << " degrees (an impossible seat layout)";
        throw ConfigError(msg.str());
      }
    }
}

SimulatorConfig loadSimulatorConfig(const ConfigNode& node) {
  node.rejectUnknownKeys({"style", "duration_s", "fps", "image_width", "image_height", "seed", "render",
                          "facilitator", "jpeg_quality", "scene", "discussion", "estimator", "styles"});
  SimulatorConfig c;
  c.style = parseFacilitatorStyle(node.getChoice("style", styleNames(), "teacher"));
  c.duration_s = node.getDouble("duration_s", c.duration_s, 0.1, 24 * 3600.0);
  c.fps = node.getDouble("fps", c.fps, 1.0, 240.0);
  c.image_width = static_cast<int>(node.getInt("image_width", c.image_width, 64, 16384));
  c.image_height = static_cast<int>(node.getInt("image_height", c.image_height, 32, 8192));
  if (c.image_width != 2 * c.image_height)
    throw ConfigError("image_width must be twice image_height for an equirectangular frame, got " +
                      std::to_string(c.image_width) + "x" + std::to_string(c.image_height));
  c.seed = static_cast<std::uint64_t>(node.getInt("seed", 1, 0));
  c.render = node.getBool("render", c.render);
  c.facilitator = parseFacilitatorSeat(node.getChoice("facilitator", facilitatorSeatNames(), "human"));
  c.jpeg_quality = static_cast<int>(node.getInt("jpeg_quality", c.jpeg_quality, 10, 100));

  const ConfigNode sc = node.child("scene");
  sc.rejectUnknownKeys({"camera_height", "table_height", "table_radius", "seat_distance", "seat_azimuths_deg",
                        "seat_roles"});
  SceneParams& s = c.scene;
  s.camera_height = sc.getDouble("camera_height", s.camera_height, 0.3, 2.5);
  s.table_height = sc.getDouble("table_height", s.table_height, 0.2, s.camera_height - 0.05);
  s.table_radius = sc.getDouble("table_radius", s.table_radius, 0.1, 3.0);
  s.seat_distance = sc.getDouble("seat_distance", s.seat_distance, s.table_radius + 0.2, 5.0);
  const std::vector<SeatSpec> defaults = defaultSeats();
  std::vector<double> az_default;
  std::vector<std::string> role_default;
  for (const SeatSpec& d : defaults) {
    az_default.push_back(d.azimuth * 180.0 / kPi);
    role_default.push_back(roleName(d.role));
  }
  const std::vector<double> az = sc.getDoubleList("seat_azimuths_deg", az_default);
  const std::vector<std::string> roles = readStringList(sc, "seat_roles", role_default);
  if (az.size() != roles.size())
    throw ConfigError("scene: seat_azimuths_deg has " + std::to_string(az.size()) + " entries but seat_roles has " +
                      std::to_string(roles.size()) + "; give one role per seat");
  for (std::size_t i = 0; i < az.size(); ++i) {
    SeatSpec seat;
    seat.id = static_cast<int>(i);
    seat.azimuth = wrapAngle(az[i] * kPi / 180.0);
    if (roles[i] != "facilitator" && roles[i] != "participant")
      throw ConfigError("scene.seat_roles[" + std::to_string(i) + "]: allowed values are facilitator, participant; "
                        "got '" + roles[i] + "'");
    seat.role = parseRole(roles[i]);
    s.seats.push_back(seat);
  }
  validateSeats(s.seats);

  const ConfigNode dc = node.child("discussion");
  dc.rejectUnknownKeys({"turn_median_s", "turn_sigma", "pause_mean_s", "long_pause_s", "invite_pause_prob",
                        "long_turn_s"});
  DiscussionParams& d = c.discussion;
  d.turn_median_s = dc.getDouble("turn_median_s", d.turn_median_s, 0.5, 600.0);
  d.turn_sigma = dc.getDouble("turn_sigma", d.turn_sigma, 0.0, 2.0);
  d.pause_mean_s = dc.getDouble("pause_mean_s", d.pause_mean_s, 0.05, 60.0);
  d.long_pause_s = dc.getDouble("long_pause_s", d.long_pause_s, 0.5, 120.0);
  d.invite_pause_prob = dc.getDouble("invite_pause_prob", d.invite_pause_prob, 0.0, 1.0);
  d.long_turn_s = dc.getDouble("long_turn_s", d.long_turn_s, 0.5, 600.0);

  const ConfigNode ec = node.child("estimator");
  ec.rejectUnknownKeys({"jitter_px", "jitter_motion_gain", "drift_px", "dropout_rate", "small_outlier_rate",
                        "outlier_motion_gain", "small_outlier_min_px", "small_outlier_max_px", "large_interval_min_s",
                        "large_interval_max_s", "min_confidence", "max_confidence"});
  EstimatorNoiseParams& e = c.estimator;
  e.jitter_px = ec.getDouble("jitter_px", e.jitter_px, 0.0, 100.0);
  e.jitter_motion_gain = ec.getDouble("jitter_motion_gain", e.jitter_motion_gain, 0.0, 10.0);
  e.drift_px = ec.getDouble("drift_px", e.drift_px, 0.0, 100.0);
  e.dropout_rate = ec.getDouble("dropout_rate", e.dropout_rate, 0.0, 0.5);
  e.small_outlier_rate = ec.getDouble("small_outlier_rate", e.small_outlier_rate, 0.0, 0.5);
  e.outlier_motion_gain = ec.getDouble("outlier_motion_gain", e.outlier_motion_gain, 0.0, 1.0);
  e.small_outlier_min_px = ec.getDouble("small_outlier_min_px", e.small_outlier_min_px, 0.0, 2000.0);
  e.small_outlier_max_px = ec.getDouble("small_outlier_max_px", e.small_outlier_max_px, e.small_outlier_min_px, 2000.0);
  e.large_interval_min_s = ec.getDouble("large_interval_min_s", e.large_interval_min_s, 1.0, 1e6);
  e.large_interval_max_s = ec.getDouble("large_interval_max_s", e.large_interval_max_s, e.large_interval_min_s, 1e6);
  e.min_confidence = ec.getDouble("min_confidence", e.min_confidence, 0.01, 1.0);
  e.max_confidence = ec.getDouble("max_confidence", e.max_confidence, e.min_confidence, 1.0);

  const ConfigNode styles = node.child("styles");
  styles.rejectUnknownKeys(styleNames());
  c.style_params = readStyle(styles.child(styleName(c.style)), defaultStyleParams(c.style));
  // Check the other styles' blocks too, so a typo there is not found only when that style is used.
  for (const std::string& name : styleNames())
    readStyle(styles.child(name), defaultStyleParams(parseFacilitatorStyle(name)));

  // The resolved settings, recorded in session.yaml so the session can be made again.
  YAML::Node r(YAML::NodeType::Map);
  r["style"] = styleName(c.style);
  r["duration_s"] = c.duration_s;
  r["fps"] = c.fps;
  r["image_width"] = c.image_width;
  r["image_height"] = c.image_height;
  r["seed"] = c.seed;
  r["render"] = c.render;
  r["facilitator"] = facilitatorSeatName(c.facilitator);
  r["jpeg_quality"] = c.jpeg_quality;
  YAML::Node rs;
  rs["camera_height"] = s.camera_height;
  rs["table_height"] = s.table_height;
  rs["table_radius"] = s.table_radius;
  rs["seat_distance"] = s.seat_distance;
  for (const SeatSpec& seat : s.seats) {
    rs["seat_azimuths_deg"].push_back(seat.azimuth * 180.0 / kPi);
    rs["seat_roles"].push_back(roleName(seat.role));
  }
  r["scene"] = rs;
  YAML::Node rd;
  rd["turn_median_s"] = d.turn_median_s;
  rd["turn_sigma"] = d.turn_sigma;
  rd["pause_mean_s"] = d.pause_mean_s;
  rd["long_pause_s"] = d.long_pause_s;
  rd["invite_pause_prob"] = d.invite_pause_prob;
  rd["long_turn_s"] = d.long_turn_s;
  r["discussion"] = rd;
  YAML::Node re;
  re["jitter_px"] = e.jitter_px;
  re["jitter_motion_gain"] = e.jitter_motion_gain;
  re["drift_px"] = e.drift_px;
  re["dropout_rate"] = e.dropout_rate;
  re["small_outlier_rate"] = e.small_outlier_rate;
  re["outlier_motion_gain"] = e.outlier_motion_gain;
  re["small_outlier_min_px"] = e.small_outlier_min_px;
  re["small_outlier_max_px"] = e.small_outlier_max_px;
  re["large_interval_min_s"] = e.large_interval_min_s;
  re["large_interval_max_s"] = e.large_interval_max_s;
  re["min_confidence"] = e.min_confidence;
  re["max_confidence"] = e.max_confidence;
  r["estimator"] = re;
  const StyleParams& p = c.style_params;
  YAML::Node rp;
  rp["speak_share"] = p.speak_share;
  rp["speak_gesture_rate"] = p.speak_gesture_rate;
  rp["listen_gesture_rate"] = p.listen_gesture_rate;
  rp["gesture_min_m"] = p.gesture_min_m;
  rp["gesture_max_m"] = p.gesture_max_m;
  rp["stroke_min_s"] = p.stroke_min_s;
  rp["stroke_max_s"] = p.stroke_max_s;
  rp["strokes_min"] = p.strokes_min;
  rp["strokes_max"] = p.strokes_max;
  rp["invite_reach_m"] = p.invite_reach_m;
  rp["idle_drift_m"] = p.idle_drift_m;
  rp["sway_m"] = p.sway_m;
  rp["nod_amplitude_rad"] = p.nod_amplitude_rad;
  rp["rhythm_rate"] = p.rhythm_rate;
  rp["rhythm_amplitude_m"] = p.rhythm_amplitude_m;
  rp["rhythm_hz"] = p.rhythm_hz;
  rp["outlier_max_px"] = p.outlier_max_px;
  r["style_params"] = rp;
  c.resolved = r;
  return c;
}

}  // namespace diffusion_facilitator
