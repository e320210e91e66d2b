#include "diffusion_facilitator/core/sim/sim_config.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

#include "diffusion_facilitator/core/config/field_table.h"
#include "diffusion_facilitator/core/errors.h"

namespace diffusion_facilitator {
namespace {

constexpr double kPi = 3.14159265358979323846;

double wrapAngle(double a) {
  a = std::fmod(a + kPi, 2 * kPi);
  if (a < 0) a += 2 * kPi;
  return a - kPi;
}

const EnumNames<FacilitatorStyle>& styleEnumNames() {
  static const EnumNames<FacilitatorStyle> names = {{"teacher", FacilitatorStyle::kTeacher},
                                                    {"musician", FacilitatorStyle::kMusician},
                                                    {"music_teacher", FacilitatorStyle::kMusicTeacher}};
  return names;
}

const EnumNames<FacilitatorSeat>& seatEnumNames() {
  static const EnumNames<FacilitatorSeat> names = {{"human", FacilitatorSeat::kHuman},
                                                   {"robot", FacilitatorSeat::kRobot}};
  return names;
}

// The settings of each record, declared once (field_table.h): reading, unknown keys and the resolved dump
// in session.yaml all follow from these tables.
const FieldTable<StyleParams>& styleFields() {
  using S = StyleParams;
  static const auto table =
      FieldTable<S>()
          .number("speak_share", &S::speak_share, 0.0, 0.9)
          .number("speak_gesture_rate", &S::speak_gesture_rate, 0.0, 600.0)
          .number("listen_gesture_rate", &S::listen_gesture_rate, 0.0, 600.0)
          .number("gesture_min_m", &S::gesture_min_m, 0.0, 1.0)
          .number("gesture_max_m", &S::gesture_max_m, &S::gesture_min_m, 1.0)
          .number("stroke_min_s", &S::stroke_min_s, 0.05, 10.0)
          .number("stroke_max_s", &S::stroke_max_s, &S::stroke_min_s, 10.0)
          .integer<int>("strokes_min", &S::strokes_min, 1, 50)
          .integer<int>(
              "strokes_max", &S::strokes_max, [](const S& s) { return std::int64_t{s.strokes_min}; }, 50)
          .number("invite_reach_m", &S::invite_reach_m, 0.0, 0.8)
          .number("idle_drift_m", &S::idle_drift_m, 0.0, 0.2)
          .number("sway_m", &S::sway_m, 0.0, 0.2)
          .number("nod_amplitude_rad", &S::nod_amplitude_rad, 0.0, 0.6)
          .number("rhythm_rate", &S::rhythm_rate, 0.0, 60.0)
          .number("rhythm_amplitude_m", &S::rhythm_amplitude_m, 0.0, 0.5)
          .number("rhythm_hz", &S::rhythm_hz, 0.2, 5.0)
          .number("outlier_max_px", &S::outlier_max_px, 0.0, 2000.0);
  return table;
}

// The seat layout: two lists of one entry per seat, read and written together.
void readSeats(const ConfigNode& sc, SceneParams& s) {
  const std::vector<SeatSpec> defaults = s.seats.empty() ? defaultSeats() : s.seats;
  std::vector<double> az_default;
  std::vector<std::string> role_default;
  for (const SeatSpec& d : defaults) {
    az_default.push_back(d.azimuth * 180.0 / kPi);
    role_default.push_back(roleName(d.role));
  }
  const std::vector<double> az = sc.getDoubleList("seat_azimuths_deg", az_default);
  const std::vector<std::string> roles = sc.getStringList("seat_roles", role_default);
  if (az.size() != roles.size())
    throw ConfigError("scene: seat_azimuths_deg has " + std::to_string(az.size()) + " entries but seat_roles has " +
                      std::to_string(roles.size()) + "; give one role per seat");
  s.seats.clear();
  for (std::size_t i = 0; i < az.size(); ++i) {
    SeatSpec seat;
    seat.id = static_cast<int>(i);
    seat.azimuth = wrapAngle(az[i] * kPi / 180.0);
    if (roles[i] != "facilitator" && roles[i] != "participant")
      throw ConfigError("scene.seat_roles[" + std::to_string(i) +
                        "]: allowed values are facilitator, participant; "
                        "got '" +
                        roles[i] + "'");
    seat.role = parseRole(roles[i]);
    s.seats.push_back(seat);
  }
  validateSeats(s.seats);
}

void dumpSeats(const SceneParams& s, YAML::Node& out) {
  for (const SeatSpec& seat : s.seats) {
    out["seat_azimuths_deg"].push_back(seat.azimuth * 180.0 / kPi);
    out["seat_roles"].push_back(roleName(seat.role));
  }
}

const FieldTable<SceneParams>& sceneFields() {
  using S = SceneParams;
  static const auto table =
      FieldTable<S>()
          .number("camera_height", &S::camera_height, 0.3, 2.5)
          .number("table_height", &S::table_height, 0.2, [](const S& s) { return s.camera_height - 0.05; })
          .number("table_radius", &S::table_radius, 0.1, 3.0)
          .number(
              "seat_distance", &S::seat_distance, [](const S& s) { return s.table_radius + 0.2; }, 5.0)
          .custom("seat_azimuths_deg", readSeats, dumpSeats)
          .known("seat_roles");  // read and dumped with seat_azimuths_deg
  return table;
}

const FieldTable<DiscussionParams>& discussionFields() {
  using D = DiscussionParams;
  static const auto table = FieldTable<D>()
                                .number("turn_median_s", &D::turn_median_s, 0.5, 600.0)
                                .number("turn_sigma", &D::turn_sigma, 0.0, 2.0)
                                .number("pause_mean_s", &D::pause_mean_s, 0.05, 60.0)
                                .number("long_pause_s", &D::long_pause_s, 0.5, 120.0)
                                .number("invite_pause_prob", &D::invite_pause_prob, 0.0, 1.0)
                                .number("long_turn_s", &D::long_turn_s, 0.5, 600.0)
                                .integer<int>("force_invite_index", &D::force_invite_index, -1, 100000)
                                .integer<int>("force_invite_candidate", &D::force_invite_candidate, 0, 1)
                                .integer<int>("force_invite_hand", &D::force_invite_hand, 0, 1);
  return table;
}

const FieldTable<EstimatorNoiseParams>& estimatorFields() {
  using E = EstimatorNoiseParams;
  static const auto table =
      FieldTable<E>()
          .number("jitter_px", &E::jitter_px, 0.0, 100.0)
          .number("jitter_motion_gain", &E::jitter_motion_gain, 0.0, 10.0)
          .number("drift_px", &E::drift_px, 0.0, 100.0)
          .number("dropout_rate", &E::dropout_rate, 0.0, 0.5)
          .number("small_outlier_rate", &E::small_outlier_rate, 0.0, 0.5)
          .number("outlier_motion_gain", &E::outlier_motion_gain, 0.0, 1.0)
          .number("small_outlier_min_px", &E::small_outlier_min_px, 0.0, 2000.0)
          .number("small_outlier_max_px", &E::small_outlier_max_px, &E::small_outlier_min_px, 2000.0)
          .number("large_interval_min_s", &E::large_interval_min_s, 1.0, 1e6)
          .number("large_interval_max_s", &E::large_interval_max_s, &E::large_interval_min_s, 1e6)
          .number("min_confidence", &E::min_confidence, 0.01, 1.0)
          .number("max_confidence", &E::max_confidence, &E::min_confidence, 1.0);
  return table;
}

const FieldTable<SimulatorConfig>& simulatorFields() {
  using C = SimulatorConfig;
  static const auto table = FieldTable<C>()
                                .choice("style", &C::style, styleEnumNames())
                                .number("duration_s", &C::duration_s, 0.1, 24 * 3600.0)
                                .number("fps", &C::fps, 1.0, 240.0)
                                .integer<int>("image_width", &C::image_width, 64, 16384)
                                .integer<int>("image_height", &C::image_height, 32, 8192)
                                .integer<std::uint64_t>("seed", &C::seed, 0, INT64_MAX)
                                .flag("render", &C::render)
                                .choice("facilitator", &C::facilitator, seatEnumNames())
                                .integer<int>("jpeg_quality", &C::jpeg_quality, 10, 100)
                                .section("scene", &C::scene, sceneFields())
                                .section("discussion", &C::discussion, discussionFields())
                                .section("estimator", &C::estimator, estimatorFields())
                                .known("styles");  // per-style blocks, read by loadSimulatorConfig (styleFields)
  return table;
}

template <typename E>
std::vector<std::string> namesOf(const EnumNames<E>& names) {
  std::vector<std::string> out;
  for (const auto& entry : names) out.push_back(entry.first);
  return out;
}

template <typename E>
E parseName(const EnumNames<E>& names, const std::string& name, const std::string& what) {
  for (const auto& [n, v] : names)
    if (n == name) return v;
  std::string allowed;
  for (const auto& entry : names) allowed += (allowed.empty() ? "" : ", ") + entry.first;
  throw ConfigError("unknown " + what + " '" + name + "'; allowed: " + allowed);
}

}  // namespace

const std::vector<std::string>& styleNames() {
  static const std::vector<std::string> names = namesOf(styleEnumNames());
  return names;
}

std::string styleName(FacilitatorStyle style) { return enumName(styleEnumNames(), style); }

FacilitatorStyle parseFacilitatorStyle(const std::string& name) {
  return parseName(styleEnumNames(), name == "music-teacher" ? "music_teacher" : name, "facilitator style");
}

const std::vector<std::string>& facilitatorSeatNames() {
  static const std::vector<std::string> names = namesOf(seatEnumNames());
  return names;
}

std::string facilitatorSeatName(FacilitatorSeat seat) { return enumName(seatEnumNames(), seat); }

FacilitatorSeat parseFacilitatorSeat(const std::string& name) {
  return parseName(seatEnumNames(), name, "facilitator");
}

std::int64_t SimulatorConfig::frameCount() const { return static_cast<std::int64_t>(std::llround(duration_s * fps)); }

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
        msg << "scene.seat_azimuths_deg: seats " << seats[i].id << " and " << seats[j].id << " are " << d * 180.0 / kPi
            << " degrees apart; people need at least " << min_separation * 180.0 / kPi
            << " degrees (an impossible seat layout)";
        throw ConfigError(msg.str());
      }
    }
}

SimulatorConfig loadSimulatorConfig(const ConfigNode& node) {
  SimulatorConfig c = simulatorFields().read(node);
  if (c.image_width != 2 * c.image_height)
    throw ConfigError("image_width must be twice image_height for an equirectangular frame, got " +
                      std::to_string(c.image_width) + "x" + std::to_string(c.image_height));

  const ConfigNode styles = node.child("styles");
  styles.rejectUnknownKeys(styleNames());
  c.style_params = styleFields().read(styles.child(styleName(c.style)), defaultStyleParams(c.style));
  // Check the other styles' blocks too, so a typo there is not found only when that style is used.
  for (const std::string& name : styleNames())
    styleFields().read(styles.child(name), defaultStyleParams(parseFacilitatorStyle(name)));

  // The resolved settings, recorded in session.yaml so the session can be made again.
  YAML::Node r = simulatorFields().dump(c);
  r["style_params"] = styleFields().dump(c.style_params);
  c.resolved = r;
  return c;
}

}  // namespace diffusion_facilitator
