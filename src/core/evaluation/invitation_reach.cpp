#include "diffusion_facilitator/core/evaluation/invitation_reach.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/evaluation/head_contingency.h"
#include "diffusion_facilitator/core/pose/equirect_geometry.h"
#include "diffusion_facilitator/core/pose/keypoint_formats.h"
#include "diffusion_facilitator/core/session/session.h"
#include "diffusion_facilitator/core/session/speaking_timeline.h"

namespace diffusion_facilitator {
namespace {

std::optional<double> seatAzimuth(const SessionInfo& info, int id) {
  for (const SeatInfo& seat : info.seats)
    if (seat.id == id) return seat.azimuth;
  return std::nullopt;
}

std::int64_t windowFrames(const Session& session, const InvitationReachOptions& options) {
  return std::max<std::int64_t>(1, std::lround(options.window_s * session.info().fps));
}

// The facilitator's farthest wrist displacement over frames [first, first + frames) from where that wrist
// was at `first` (each wrist from its own start; a wrist not seen at `first` is not measured).
WindowReach reachOver(const Session& session, std::int64_t first, std::int64_t frames,
                      const InvitationReachOptions& options) {
  WindowReach r;
  r.time_s = session.stamp(first);
  const PeopleFrame& start_frame = session.keypoints(first);
  const Person* start = start_frame.facilitator();
  if (!start || start_frame.image_width <= 0) return r;
  const EquirectGeometry geometry(start_frame.image_width, start_frame.image_height);
  for (const int wrist : {kRWrist, kLWrist}) {
    const Keypoint& from = start->keypoints[static_cast<std::size_t>(wrist)];
    if (!from.valid()) continue;
    for (std::int64_t i = first + 1; i < first + frames; ++i) {
      const Person* p = session.keypoints(i).facilitator();
      if (!p) continue;
      const Keypoint& to = p->keypoints[static_cast<std::size_t>(wrist)];
      if (!to.valid()) continue;
      const Eigen::Vector2d d = geometry.seamAwareDifference({from.x, from.y}, {to.x, to.y});
      if (d.norm() > r.peak_px) {
        r.peak_px = d.norm();
        r.peak_dx = d.x();
      }
    }
  }
  r.reached = r.peak_px >= options.min_reach_width * start_frame.image_width;
  return r;
}

}  // namespace

std::vector<WindowReach> reachAtInvitations(const Session& session, const InvitationReachOptions& options) {
  const SessionInfo& info = session.info();
  const std::vector<Invitation> invitations = sessionInvitations(session);
  const std::optional<double> own = seatAzimuth(info, info.facilitator_id);
  if (invitations.empty() || !own) return {};
  const std::int64_t frames = windowFrames(session, options);
  std::vector<WindowReach> out;
  for (const Invitation& invitation : invitations) {
    const auto first = static_cast<std::int64_t>(std::lround(invitation.time_s * info.fps));
    if (first < 0 || first + frames > session.frameCount()) continue;
    WindowReach r = reachOver(session, first, frames, options);
    for (const int candidate : invitation.candidates) {
      const std::optional<double> azimuth = seatAzimuth(info, candidate);
      if (!azimuth)
        throw FormatError(session.folder() + ": invitation candidate " + std::to_string(candidate) + " has no seat");
      const double bearing = seatBearing(*own, *azimuth);
      const bool side = std::abs(bearing) < options.min_bearing_rad || r.peak_dx * bearing > 0.0;
      r.toward = r.toward || (r.reached && side);
    }
    out.push_back(r);
  }
  return out;
}

std::vector<WindowReach> reachAtControlMoments(const Session& session, const InvitationReachOptions& options) {
  const std::int64_t frames = windowFrames(session, options);
  std::vector<double> invitation_times;
  for (const Invitation& invitation : sessionInvitations(session)) invitation_times.push_back(invitation.time_s);
  if (invitation_times.empty()) return {};
  const auto nearInvitation = [&](double t) {
    return std::any_of(invitation_times.begin(), invitation_times.end(),
                       [&](double s) { return std::abs(t - s) < 2.0 * options.window_s; });
  };
  std::vector<WindowReach> out;
  for (std::int64_t first = 0; first + frames <= session.frameCount(); first += frames) {
    // A window [t, t + w) lies w away from an invitation at s on both sides when |t - s| >= 2 w.
    if (nearInvitation(session.stamp(first))) continue;
    out.push_back(reachOver(session, first, frames, options));
  }
  return out;
}

InvitationReach summarizeInvitationReach(const std::vector<WindowReach>& invitations,
                                         const std::vector<WindowReach>& control, int resamples, std::uint64_t seed) {
  // One block per window: they lie seconds apart.
  const auto indicator = [](const std::vector<WindowReach>& windows, bool toward, std::vector<std::int64_t>& ids) {
    std::vector<double> values;
    for (const WindowReach& w : windows) {
      values.push_back((toward ? w.toward : w.reached) ? 1.0 : 0.0);
      ids.push_back(static_cast<std::int64_t>(ids.size()));
    }
    return values;
  };
  std::vector<std::int64_t> invitation_ids, control_ids;
  const std::vector<double> toward = indicator(invitations, true, invitation_ids);
  const std::vector<double> reached = indicator(control, false, control_ids);
  InvitationReach r;
  r.toward_share = blockBootstrapMean(toward, invitation_ids, resamples, seed);
  r.control_share = blockBootstrapMean(reached, control_ids, resamples, seed);
  r.lift = independentBlockBootstrapDifference(toward, invitation_ids, reached, control_ids, resamples, seed);
  return r;
}

}  // namespace diffusion_facilitator
