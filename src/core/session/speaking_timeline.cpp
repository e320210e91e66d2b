#include "diffusion_facilitator/core/session/speaking_timeline.h"

#include <string>
#include <utility>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/session/session.h"

namespace diffusion_facilitator {

std::vector<bool> speakingFrames(const Session& session) {
  const YAML::Node& extra = session.info().extra;
  if (!extra || !extra["speaking_timeline"]) return {};
  std::vector<std::pair<double, double>> turns;
  for (const YAML::Node& turn : extra["speaking_timeline"]) {
    if (!turn["start_s"] || !turn["end_s"])
      throw FormatError(session.folder() + ": a speaking_timeline turn lacks start_s or end_s");
    const double start = turn["start_s"].as<double>(), end = turn["end_s"].as<double>();
    if (!(end >= start))
      throw FormatError(session.folder() + ": a speaking_timeline turn ends (" + std::to_string(end) +
                        " s) before it starts (" + std::to_string(start) + " s)");
    turns.emplace_back(start, end);
  }
  std::vector<bool> speaking(static_cast<std::size_t>(session.frameCount()), false);
  for (std::int64_t i = 0; i < session.frameCount(); ++i)
    for (const auto& [start, end] : turns)
      if (session.stamp(i) >= start && session.stamp(i) < end) speaking[static_cast<std::size_t>(i)] = true;
  return speaking;
}

}  // namespace diffusion_facilitator
