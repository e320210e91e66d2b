// The walk over a dataset's rows session by session (core/dataset/dataset_sessions.h): the row ranges, the
// per-frame values read from each session, and the invitation labels the training's oversampling reads.
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "diffusion_facilitator/core/dataset/dataset_sessions.h"
#include "diffusion_facilitator/core/dataset/hdf5_dataset.h"
#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/session/speaking_timeline.h"
#include "inviting_dataset.h"

using namespace diffusion_facilitator;

namespace {

std::string messageOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// Two simulated teacher sessions of 20 s with the invitation rate raised, the second without its
// `invitations` entry (as a session simulated before the simulator wrote it), in one keypoints dataset.
const InvitingDataset& twoSessions() {
  static const InvitingDataset d({7, 8}, 20.0, [](int seed, SessionInfo& info) {
    if (seed == 8) info.extra.remove("invitations");
  });
  return d;
}

}  // namespace

TEST(DatasetSessions, EachSessionsRowsFollowInOrder) {
  DatasetFrames frames;
  frames.count = 5;
  frames.session = {0, 0, 1, 1, 1};
  const std::vector<DatasetSessionRows> ranges = datasetSessionRows(frames, {"a", "b"}, "d.h5");
  ASSERT_EQ(ranges.size(), 2u);
  EXPECT_EQ(ranges[0].folder, "a");
  EXPECT_EQ(ranges[0].first, 0);
  EXPECT_EQ(ranges[0].rows, 2);
  EXPECT_EQ(ranges[1].folder, "b");
  EXPECT_EQ(ranges[1].first, 2);
  EXPECT_EQ(ranges[1].rows, 3);
  // Rows of a session the list does not name, or stored out of order, are an error naming the dataset.
  EXPECT_NE(messageOf([&] { datasetSessionRows(frames, {"a"}, "d.h5"); }).find("d.h5: 3 frames belong to no session"),
            std::string::npos);
  frames.session = {0, 1, 0, 1, 1};
  EXPECT_THROW(datasetSessionRows(frames, {"a", "b"}, "d.h5"), InputError);
}

TEST(DatasetSessions, ValuesOfEveryFrameAreEachSessionsOwn) {
  const DatasetReader reader(twoSessions().path);
  const std::vector<int> values = [&] {
    // The frame index within its session, as a value per frame.
    return datasetFrameValues<int>(reader.frames(), reader.metadata().session_folders, reader.path(), "indices",
                                   [](const Session& s) {
                                     std::vector<int> v;
                                     for (std::int64_t i = 0; i < s.frameCount(); ++i) v.push_back(static_cast<int>(i));
                                     return v;
                                   });
  }();
  const std::int64_t first_count = twoSessions().sessions[0].frameCount();
  ASSERT_EQ(static_cast<std::int64_t>(values.size()), reader.frames().count);
  EXPECT_EQ(values[0], 0);
  EXPECT_EQ(values[static_cast<std::size_t>(first_count - 1)], first_count - 1);
  EXPECT_EQ(values[static_cast<std::size_t>(first_count)], 0);
  // Fewer values than a session's rows, or a reader that throws: an error naming the session and the purpose.
  const std::string short_values = messageOf([&] {
    datasetFrameValues<int>(reader.frames(), reader.metadata().session_folders, reader.path(), "indices",
                            [](const Session&) { return std::vector<int>(3, 0); });
  });
  EXPECT_NE(short_values.find("session_7"), std::string::npos) << short_values;
  EXPECT_NE(short_values.find("indices"), std::string::npos) << short_values;
  const std::string thrown = messageOf([&] {
    datasetFrameValues<int>(reader.frames(), reader.metadata().session_folders, reader.path(), "indices",
                            [](const Session&) -> std::vector<int> { throw InputError("unreadable"); });
  });
  EXPECT_NE(thrown.find("no indices: unreadable"), std::string::npos) << thrown;
}

TEST(DatasetSessions, InvitationLabelsComeFromTheSessionsAndTheirAbsenceIsRefused) {
  const DatasetReader reader(twoSessions().path);
  const Session& first = twoSessions().sessions[0];
  // The first session alone: its frames' labels are invitationComingFrames'.
  DatasetFrames one = reader.frames();
  one.count = first.frameCount();
  one.session.resize(static_cast<std::size_t>(one.count));
  const std::vector<bool> coming =
      datasetInvitationComing(one, {reader.metadata().session_folders[0]}, reader.path(), 1.0);
  EXPECT_EQ(coming, invitationComingFrames(first, 1.0));
  ASSERT_FALSE(sessionInvitations(first).empty()) << "the raised rate gives an invitation in 20 s";
  // The second session records no invitations: refused by name.
  const std::string refused = messageOf(
      [&] { datasetInvitationComing(reader.frames(), reader.metadata().session_folders, reader.path(), 1.0); });
  EXPECT_NE(refused.find("session_8"), std::string::npos) << refused;
  EXPECT_NE(refused.find("records no invitations"), std::string::npos) << refused;
}
