// A keypoints-only simulated session written to a folder and read back, for tests of what reads sessions.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "diffusion_facilitator/core/config/config_node.h"
#include "diffusion_facilitator/core/session/session.h"
#include "diffusion_facilitator/core/session/session_writer.h"
#include "diffusion_facilitator/core/sim/simulator.h"

namespace diffusion_facilitator {

// Simulates `settings` (simulator keys, e.g. duration_s, style, seed) into `folder` and opens it; `edit` may
// change the metadata before it is written.
inline Session writeSimulatedSession(const std::string& folder, const ConfigNode& settings,
                                     const std::function<void(SessionInfo&)>& edit = {}) {
  Simulator sim(loadSimulatorConfig(settings));
  SessionWriter writer(folder, SessionWriterOptions{});
  while (!sim.done()) {
    const SimFrame& f = sim.step();
    writer.writeFrame(f.keypoints, &f.truth, nullptr);
  }
  SessionInfo info = sim.sessionInfo("simulated");
  if (edit) edit(info);
  writer.finish(info);
  return Session::open(folder);
}

// Teacher sessions of duration_s with the invitation rate raised (discussion.invite_pause_prob 0.8), one per
// seed, in dir/session_<seed>; `edit(seed, info)` may change a session's metadata before it is written.
inline std::vector<Session> writeInvitingSessions(const std::string& dir, const std::vector<int>& seeds,
                                                  double duration_s,
                                                  const std::function<void(int, SessionInfo&)>& edit = {}) {
  std::vector<Session> sessions;
  for (int seed : seeds) {
    ConfigNode cfg;
    cfg.set("duration_s", std::to_string(duration_s));
    cfg.set("style", "teacher");
    cfg.set("seed", std::to_string(seed));
    cfg.set("discussion.invite_pause_prob", "0.8");
    sessions.push_back(writeSimulatedSession(dir + "/session_" + std::to_string(seed), cfg, [&](SessionInfo& info) {
      if (edit) edit(seed, info);
    }));
  }
  return sessions;
}

}  // namespace diffusion_facilitator
