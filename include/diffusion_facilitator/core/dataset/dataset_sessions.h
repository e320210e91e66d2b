// A dataset's rows, session by session: the sessions are stored in the order of session_folders, and row
// `first + i` of a session's range is the session's frame i. Labels and inputs that only a session's
// session.yaml records (the simulator's speaking_timeline and invitations) are read through this, one value
// per dataset frame.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/session/session.h"

namespace diffusion_facilitator {

struct DatasetFrames;

// One session's rows of a dataset.
struct DatasetSessionRows {
  std::string folder;      // as session_folders lists it
  std::int64_t first = 0;  // its first row
  std::int64_t rows = 0;   // how many
};

// The row range of each of session_folders, in order. Throws InputError naming `dataset_path` when rows are
// left that belong to no session of the list (a dataset and a folder list that do not match).
std::vector<DatasetSessionRows> datasetSessionRows(const DatasetFrames& frames,
                                                   const std::vector<std::string>& session_folders,
                                                   const std::string& dataset_path);

// `of_session(session)` for each of the dataset's sessions, opened in turn, its first `rows` values kept: one
// value per dataset frame, in row order. `purpose` says what the values are for. Throws InputError naming the
// dataset, the session and the purpose when a session cannot be opened, or `of_session` throws, or returns
// fewer values than the session's rows (a session recorded since the dataset was built).
template <typename Value>
std::vector<Value> datasetFrameValues(const DatasetFrames& frames, const std::vector<std::string>& session_folders,
                                      const std::string& dataset_path, const std::string& purpose,
                                      const std::function<std::vector<Value>(const Session&)>& of_session) {
  std::vector<Value> values;
  for (const DatasetSessionRows& range : datasetSessionRows(frames, session_folders, dataset_path)) {
    const std::string where = dataset_path + ": session " + range.folder;
    std::vector<Value> of_this;
    try {
      of_this = of_session(Session::open(range.folder));
    } catch (const std::exception& e) {
      throw InputError(where + ": no " + purpose + ": " + e.what());
    }
    if (static_cast<std::int64_t>(of_this.size()) < range.rows)
      throw InputError(where + " has " + std::to_string(of_this.size()) + " frames, the dataset " +
                       std::to_string(range.rows) + " of it (" + purpose + ")");
    values.insert(values.end(), of_this.begin(), of_this.begin() + range.rows);
  }
  return values;
}

// Whether the facilitator's invitation begins within the next lead_s of each dataset frame
// (invitationComingFrames). Throws as datasetFrameValues, and InputError for a session that records no
// invitations (a real recording: only the simulator writes them).
std::vector<bool> datasetInvitationComing(const DatasetFrames& frames, const std::vector<std::string>& session_folders,
                                          const std::string& dataset_path, double lead_s);

}  // namespace diffusion_facilitator
