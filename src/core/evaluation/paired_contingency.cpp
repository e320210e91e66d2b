#include "diffusion_facilitator/core/evaluation/paired_contingency.h"

#include <cmath>
#include <map>
#include <set>
#include <tuple>
#include <utility>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/session/session.h"

namespace diffusion_facilitator {

ContingencyMoments contingencyMoments(const Session& session, const SkeletonGeometry& geometry) {
  const SessionInfo& info = session.info();
  ContingencyMoments m;
  m.reference = (info.style.empty() ? "-" : info.style) + "/seed " + std::to_string(info.seed) + "/" +
                std::to_string(info.frame_count) + " frames";
  m.turns = headAtTurnOnsets(session, geometry);
  m.invitations = reachAtInvitations(session);
  m.control_moments = reachAtControlMoments(session);
  return m;
}

namespace {

// A moment of a reference session: its time in milliseconds (the same timeline gives the same times to the
// digit) and, for a turn, its speaker.
using MomentKey = std::tuple<std::string, std::int64_t, int>;

MomentKey momentKey(const std::string& reference, double time_s, int speaker = -1) {
  return {reference, std::llround(time_s * 1000.0), speaker};
}

// The mean over one side's rollouts of a measure at each moment.
class MomentMeans {
 public:
  void add(const MomentKey& key, double value) {
    if (!std::isfinite(value)) return;
    auto& [sum, n] = sums_[key];
    sum += value;
    ++n;
  }
  const std::map<MomentKey, std::pair<double, int>>& sums() const { return sums_; }

 private:
  std::map<MomentKey, std::pair<double, int>> sums_;
};

// The moments both sides observed, as parallel vectors (policy, control, one id per moment).
struct PairedValues {
  std::vector<double> policy, control;
  std::vector<std::int64_t> ids;
};

PairedValues pairMoments(const MomentMeans& policy, const MomentMeans& control) {
  PairedValues p;
  for (const auto& [key, sum] : policy.sums()) {
    const auto it = control.sums().find(key);
    if (it == control.sums().end()) continue;
    p.policy.push_back(sum.first / sum.second);
    p.control.push_back(it->second.first / it->second.second);
    p.ids.push_back(static_cast<std::int64_t>(p.ids.size()));
  }
  return p;
}

PairedMeasure pairedMeasure(const PairedValues& v, int resamples, std::uint64_t seed) {
  return {blockBootstrapMean(v.policy, v.ids, resamples, seed), blockBootstrapMean(v.control, v.ids, resamples, seed),
          pairedBlockBootstrapDifference(v.policy, v.control, v.ids, resamples, seed)};
}

// One side's per-moment means of every measure.
struct SideMoments {
  MomentMeans head_toward, head_angle, head_turned, head_approach, head_specific, invitation_toward, control_reached;
};

SideMoments sideMoments(const std::vector<ContingencyMoments>& rollouts) {
  SideMoments s;
  for (const ContingencyMoments& r : rollouts) {
    for (const TurnOnsetHead& t : r.turns) {
      const MomentKey key = momentKey(r.reference, t.start_s, t.speaker);
      s.head_toward.add(key, t.toward ? 1.0 : 0.0);
      s.head_angle.add(key, t.angle_deg);
      s.head_approach.add(key, t.approach_deg);
      s.head_specific.add(key, t.approach_deg - t.decoy_approach_deg);
      if (std::isfinite(t.approach_deg)) s.head_turned.add(key, t.turned_toward ? 1.0 : 0.0);
    }
    for (const WindowReach& w : r.invitations)
      s.invitation_toward.add(momentKey(r.reference, w.time_s), w.toward ? 1.0 : 0.0);
    for (const WindowReach& w : r.control_moments)
      s.control_reached.add(momentKey(r.reference, w.time_s), w.reached ? 1.0 : 0.0);
  }
  return s;
}

std::vector<double> differences(const PairedValues& v) {
  std::vector<double> d;
  for (std::size_t i = 0; i < v.ids.size(); ++i) d.push_back(v.policy[i] - v.control[i]);
  return d;
}

}  // namespace

PairedContingency comparePairedContingency(const std::vector<ContingencyMoments>& policy,
                                           const std::vector<ContingencyMoments>& control, int resamples,
                                           std::uint64_t seed) {
  PairedContingency c;
  std::set<std::string> policy_references, shared;
  for (const ContingencyMoments& p : policy) policy_references.insert(p.reference);
  for (const ContingencyMoments& q : control)
    if (policy_references.count(q.reference)) shared.insert(q.reference);
  c.references = static_cast<int>(shared.size());
  if (c.references == 0)
    throw InputError("the policy's and the control's rollouts share no reference session (style, seed and frames)");
  const SideMoments a = sideMoments(policy), b = sideMoments(control);
  c.head_toward = pairedMeasure(pairMoments(a.head_toward, b.head_toward), resamples, seed);
  c.head_angle_deg = pairedMeasure(pairMoments(a.head_angle, b.head_angle), resamples, seed);
  c.head_turned = pairedMeasure(pairMoments(a.head_turned, b.head_turned), resamples, seed);
  c.head_approach_deg = pairedMeasure(pairMoments(a.head_approach, b.head_approach), resamples, seed);
  c.head_speaker_minus_decoy = pairedMeasure(pairMoments(a.head_specific, b.head_specific), resamples, seed);
  const PairedValues invitations = pairMoments(a.invitation_toward, b.invitation_toward);
  const PairedValues controls = pairMoments(a.control_reached, b.control_reached);
  c.invitation_toward = pairedMeasure(invitations, resamples, seed);
  c.control_reached = pairedMeasure(controls, resamples, seed);
  c.lift_difference = independentBlockBootstrapDifference(differences(invitations), invitations.ids,
                                                          differences(controls), controls.ids, resamples, seed);
  return c;
}

}  // namespace diffusion_facilitator
