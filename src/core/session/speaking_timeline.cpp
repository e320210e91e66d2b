#include "diffusion_facilitator/core/session/speaking_timeline.h"

#include <string>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/session/session.h"

namespace diffusion_facilitator {

YAML::Node speakingTimelineYaml(const std::vector<SpeakingTurn>& turns) {
  YAML::Node list(YAML::NodeType::Sequence);
  for (const SpeakingTurn& turn : turns) {
    YAML::Node n(YAML::NodeType::Map);
    n["speaker"] = turn.speaker;
    n["start_s"] = turn.start_s;
    n["end_s"] = turn.end_s;
    n["invited"] = turn.invited;
    n.SetStyle(YAML::EmitterStyle::Flow);
    list.push_back(n);
  }
  return list;
}

YAML::Node invitationsYaml(const std::vector<Invitation>& invitations) {
  YAML::Node list(YAML::NodeType::Sequence);
  for (const Invitation& invitation : invitations) {
    YAML::Node n(YAML::NodeType::Map);
    n["time_s"] = invitation.time_s;
    n["target"] = invitation.target;
    n["candidates"] = YAML::Node(YAML::NodeType::Sequence);
    for (const int c : invitation.candidates) n["candidates"].push_back(c);
    n["hand"] = invitation.right_hand ? "right" : "left";
    n.SetStyle(YAML::EmitterStyle::Flow);
    list.push_back(n);
  }
  return list;
}

std::vector<SpeakingTurn> speakingTurns(const Session& session) {
  const YAML::Node& extra = session.info().extra;
  if (!extra || !extra["speaking_timeline"]) return {};
  std::vector<SpeakingTurn> turns;
  for (const YAML::Node& node : extra["speaking_timeline"]) {
    if (!node["start_s"] || !node["end_s"])
      throw FormatError(session.folder() + ": a speaking_timeline turn lacks start_s or end_s");
    SpeakingTurn turn;
    turn.start_s = node["start_s"].as<double>();
    turn.end_s = node["end_s"].as<double>();
    turn.speaker = node["speaker"] ? node["speaker"].as<int>() : -1;
    turn.invited = node["invited"] && node["invited"].as<bool>();
    if (!(turn.end_s >= turn.start_s))
      throw FormatError(session.folder() + ": a speaking_timeline turn ends (" + std::to_string(turn.end_s) +
                        " s) before it starts (" + std::to_string(turn.start_s) + " s)");
    turns.push_back(turn);
  }
  return turns;
}

std::vector<Invitation> sessionInvitations(const Session& session) {
  const YAML::Node& extra = session.info().extra;
  if (!extra || !extra["invitations"]) return {};
  std::vector<Invitation> out;
  for (const YAML::Node& node : extra["invitations"]) {
    if (!node["time_s"] || !node["target"] || !node["candidates"] || !node["candidates"].IsSequence())
      throw FormatError(session.folder() + ": an invitation lacks time_s, target or candidates");
    Invitation invitation;
    invitation.time_s = node["time_s"].as<double>();
    invitation.target = node["target"].as<int>();
    for (const YAML::Node& c : node["candidates"]) invitation.candidates.push_back(c.as<int>());
    invitation.right_hand = !node["hand"] || node["hand"].as<std::string>() != "left";
    out.push_back(invitation);
  }
  return out;
}

std::vector<bool> speakingFrames(const Session& session) {
  const YAML::Node& extra = session.info().extra;
  if (!extra || !extra["speaking_timeline"]) return {};
  const std::vector<SpeakingTurn> turns = speakingTurns(session);
  std::vector<bool> speaking(static_cast<std::size_t>(session.frameCount()), false);
  for (std::int64_t i = 0; i < session.frameCount(); ++i)
    for (const SpeakingTurn& turn : turns)
      if (session.stamp(i) >= turn.start_s && session.stamp(i) < turn.end_s)
        speaking[static_cast<std::size_t>(i)] = true;
  return speaking;
}

std::vector<bool> invitationComingFrames(const Session& session, double lead_s) {
  const YAML::Node& extra = session.info().extra;
  if (!extra || !extra["invitations"]) return {};
  std::vector<bool> coming(static_cast<std::size_t>(session.frameCount()), false);
  for (const Invitation& invitation : sessionInvitations(session))
    for (std::int64_t i = 0; i < session.frameCount(); ++i)
      if (session.stamp(i) < invitation.time_s && invitation.time_s <= session.stamp(i) + lead_s)
        coming[static_cast<std::size_t>(i)] = true;
  return coming;
}

}  // namespace diffusion_facilitator
