// Simulated teacher sessions with the invitation rate raised (writeInvitingSessions) in one keypoints dataset,
// for the tests of what reads a dataset's invitation and speaking labels.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "diffusion_facilitator/core/dataset/dataset_builder.h"
#include "simulated_session.h"
#include "test_temp_dir.h"

namespace diffusion_facilitator {

// One session per seed in dir/session_<seed>, the dataset in dir/keypoints.h5. Horizon 6 and 3 executed
// steps keep a training on it quick; `edit(seed, info)` may change a session's metadata before it is written.
struct InvitingDataset {
  TestTempDir dir;
  std::vector<Session> sessions;
  std::string path;
  InvitingDataset(const std::vector<int>& seeds, double duration_s,
                  const std::function<void(int, SessionInfo&)>& edit = {}) {
    sessions = writeInvitingSessions(dir.str(), seeds, duration_s, edit);
    std::vector<const Session*> inputs;
    for (const Session& s : sessions) inputs.push_back(&s);
    DatasetBuildOptions o;
    o.spec.conditioning = Conditioning::kKeypoints;
    o.spec.horizon = 6;
    o.spec.execute_steps = 3;
    path = dir.str() + "/keypoints.h5";
    buildDataset(inputs, path, o);
  }
};

}  // namespace diffusion_facilitator
