#include "diffusion_facilitator/core/evaluation/head_contingency.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/pose/equirect_geometry.h"
#include "diffusion_facilitator/core/retarget/skeleton_mapper.h"
#include "diffusion_facilitator/core/session/session.h"
#include "diffusion_facilitator/core/session/speaking_timeline.h"

namespace diffusion_facilitator {

std::optional<double> headPanOf(const Body25Pose& pose, const EquirectGeometry& frame,
                                const SkeletonGeometry& geometry) {
  return SkeletonMapper(geometry).measure(pose, frame)[static_cast<int>(MappedQuantity::kHeadPan)];
}

namespace {

double wrapAngle(double a) { return std::remainder(a, 2.0 * M_PI); }

bool isToward(double head_pan, double bearing, const HeadContingencyOptions& options) {
  return head_pan * (bearing > 0.0 ? 1.0 : -1.0) >= options.toward_threshold_rad;
}

// The mean of the measured pans of frames [begin, end); empty when none was measured.
std::optional<double> meanPan(const std::vector<std::optional<double>>& pans, std::int64_t begin, std::int64_t end) {
  double sum = 0.0;
  int n = 0;
  for (std::int64_t i = begin; i < end; ++i)
    if (const std::optional<double>& p = pans[static_cast<std::size_t>(i)]) {
      sum += *p;
      ++n;
    }
  if (n == 0) return std::nullopt;
  return sum / n;
}

void setApproach(TurnOnsetHead& t, std::optional<double> start_pan, std::optional<double> end_pan,
                 const HeadContingencyOptions& options) {
  t.approach_deg = start_pan && end_pan ? headApproachDeg(*start_pan, *end_pan, t.bearing) : std::nan("");
  t.decoy_approach_deg =
      start_pan && end_pan ? meanHeadApproachDeg(*start_pan, *end_pan, t.decoy_bearings) : std::nan("");
  t.turned_toward = t.approach_deg >= options.toward_threshold_rad * 180.0 / M_PI;
}

// The facilitator's head pan in every frame (empty where it cannot be measured).
std::vector<std::optional<double>> headPans(const Session& session, const SkeletonGeometry& geometry) {
  std::vector<std::optional<double>> pans(static_cast<std::size_t>(session.frameCount()));
  for (std::int64_t i = 0; i < session.frameCount(); ++i) {
    const PeopleFrame& frame = session.keypoints(i);
    const Person* facilitator = frame.facilitator();
    if (facilitator)
      pans[static_cast<std::size_t>(i)] =
          headPanOf(facilitator->keypoints, EquirectGeometry(frame.image_width, frame.image_height), geometry);
  }
  return pans;
}

}  // namespace

double headApproachDeg(double start_pan, double end_pan, double bearing) {
  const double side = bearing > start_pan ? 1.0 : (bearing < start_pan ? -1.0 : 0.0);
  return side * (end_pan - start_pan) * 180.0 / M_PI;
}

double meanHeadApproachDeg(double start_pan, double end_pan, const std::vector<double>& bearings) {
  if (bearings.empty()) return std::nan("");
  double sum = 0.0;
  for (double b : bearings) sum += headApproachDeg(start_pan, end_pan, b);
  return sum / static_cast<double>(bearings.size());
}

double seatBearing(double facilitator_azimuth, double speaker_azimuth) {
  const double d = wrapAngle(speaker_azimuth - facilitator_azimuth);
  if (d == 0.0) return 0.0;
  return std::copysign((M_PI - std::abs(d)) / 2.0, d);
}

std::vector<TurnOnsetHead> headAtTurnOnsets(const Session& session, const SkeletonGeometry& geometry,
                                            const HeadContingencyOptions& options) {
  const SessionInfo& info = session.info();
  const std::vector<SpeakingTurn> turns = speakingTurns(session);
  if (turns.empty() || info.seats.empty() || session.frameCount() == 0) return {};
  const auto azimuthOf = [&](int id) -> std::optional<double> {
    for (const SeatInfo& seat : info.seats)
      if (seat.id == id) return seat.azimuth;
    return std::nullopt;
  };
  const std::optional<double> facilitator_azimuth = azimuthOf(info.facilitator_id);
  if (!facilitator_azimuth) return {};

  const std::vector<std::optional<double>> pans = headPans(session, geometry);

  std::vector<TurnOnsetHead> out;
  const auto window_frames = static_cast<std::int64_t>(std::lround(options.window_s * info.fps));
  for (const SpeakingTurn& turn : turns) {
    if (turn.speaker == info.facilitator_id) continue;
    const std::optional<double> speaker_azimuth = azimuthOf(turn.speaker);
    if (!speaker_azimuth)
      throw FormatError(session.folder() + ": the speaking timeline names speaker " + std::to_string(turn.speaker) +
                        ", who has no seat");
    TurnOnsetHead t;
    t.speaker = turn.speaker;
    t.start_s = turn.start_s;
    t.bearing = seatBearing(*facilitator_azimuth, *speaker_azimuth);
    if (std::abs(t.bearing) < options.min_bearing_rad) continue;
    for (const SeatInfo& seat : info.seats) {
      if (seat.id == info.facilitator_id || seat.id == turn.speaker) continue;
      const double b = seatBearing(*facilitator_azimuth, seat.azimuth);
      if (std::abs(b) >= options.min_bearing_rad) t.decoy_bearings.push_back(b);
    }
    const auto first = static_cast<std::int64_t>(std::ceil(turn.start_s * info.fps));
    if (first < 0 || first + window_frames > session.frameCount()) continue;
    double pan_sum = 0.0, angle_sum = 0.0;
    std::int64_t n = 0;
    for (std::int64_t i = first; i < first + window_frames; ++i) {
      const std::optional<double>& p = pans[static_cast<std::size_t>(i)];
      if (!p) continue;
      pan_sum += *p;
      angle_sum += std::abs(*p - t.bearing);
      ++n;
    }
    if (2 * n < window_frames || n == 0) continue;
    t.mean_head_pan = pan_sum / static_cast<double>(n);
    t.angle_deg = angle_sum / static_cast<double>(n) * 180.0 / M_PI;
    t.toward = isToward(t.mean_head_pan, t.bearing, options);
    const std::int64_t edge = std::clamp<std::int64_t>(std::lround(options.edge_s * info.fps), 1, window_frames);
    setApproach(t, meanPan(pans, first, first + edge),
                meanPan(pans, first + window_frames - edge, first + window_frames), options);
    out.push_back(t);
  }
  return out;
}

std::vector<TurnOnsetHead> stillHeadAtTurnOnsets(std::vector<TurnOnsetHead> turns, double head_pan,
                                                 const HeadContingencyOptions& options) {
  for (TurnOnsetHead& t : turns) {
    t.mean_head_pan = head_pan;
    t.angle_deg = std::abs(head_pan - t.bearing) * 180.0 / M_PI;
    t.toward = isToward(head_pan, t.bearing, options);
    setApproach(t, head_pan, head_pan, options);
  }
  return turns;
}

HeadContingency summarizeHeadContingency(const std::vector<TurnOnsetHead>& turns, int resamples, std::uint64_t seed) {
  std::vector<double> angles, toward, approach, turned, decoy;
  std::vector<std::int64_t> ids;
  for (std::size_t i = 0; i < turns.size(); ++i) {
    const TurnOnsetHead& t = turns[i];
    angles.push_back(t.angle_deg);
    toward.push_back(t.toward ? 1.0 : 0.0);
    approach.push_back(t.approach_deg);
    decoy.push_back(t.decoy_approach_deg);
    // A turn without a measured approach is no evidence either way (blockBootstrapMean skips NaN).
    turned.push_back(std::isfinite(t.approach_deg) ? (t.turned_toward ? 1.0 : 0.0) : std::nan(""));
    ids.push_back(static_cast<std::int64_t>(i));
  }
  return {blockBootstrapMean(angles, ids, resamples, seed), blockBootstrapMean(toward, ids, resamples, seed),
          blockBootstrapMean(approach, ids, resamples, seed), blockBootstrapMean(turned, ids, resamples, seed),
          pairedBlockBootstrapDifference(approach, decoy, ids, resamples, seed)};
}

}  // namespace diffusion_facilitator
