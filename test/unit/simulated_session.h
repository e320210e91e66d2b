// A keypoints-only simulated session written to a folder and read back, for tests of what reads sessions.
#pragma once

#include <functional>
#include <string>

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

}  // namespace diffusion_facilitator
