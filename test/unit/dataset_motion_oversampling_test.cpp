// The choice of the training rows to oversample: by how far the chunk travels, on a hand-made track.
#include <algorithm>

#include <gtest/gtest.h>

#include "diffusion_facilitator/core/dataset/hdf5_dataset.h"
#include "diffusion_facilitator/core/dataset/motion_oversampling.h"
#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/pose/keypoint_formats.h"

using namespace diffusion_facilitator;

namespace {
// 40 frames of one session, two joints at rest; joint 1 jumps `jump` px to the right at frame 20 and
// stays there. Joint 0 of frame 30 is missing.
DatasetFrames track(float jump) {
  DatasetFrames f;
  f.count = 40;
  f.image_width = 1920;
  f.image_height = 960;
  f.session.assign(40, 0);
  f.split.assign(40, 0);
  f.block.assign(40, 0);
  f.track.joints = 2;
  f.track.frames = 40;
  for (int t = 0; t < 40; ++t)
    for (int j = 0; j < 2; ++j) {
      f.track.x.push_back(500.0f + (j == 1 && t >= 20 ? jump : 0.0f));
      f.track.y.push_back(300.0f);
      f.track.valid.push_back(!(t == 30 && j == 0));
    }
  return f;
}

std::vector<std::int64_t> allRows() {
  std::vector<std::int64_t> rows(40);
  for (int t = 0; t < 40; ++t) rows[t] = t;
  return rows;
}
}  // namespace

TEST(MotionOversampling, ChunkTravelIsTheFarthestAnyJointMovesWithinTheChunk) {
  const DatasetFrames f = track(100.0f);
  EXPECT_DOUBLE_EQ(chunkTravelPx(f, 0, 4), 0.0);     // frames 1-4: at rest
  EXPECT_DOUBLE_EQ(chunkTravelPx(f, 16, 4), 100.0);  // frame 20 is its last step
  EXPECT_DOUBLE_EQ(chunkTravelPx(f, 15, 4), 0.0);    // ends at frame 19
  EXPECT_DOUBLE_EQ(chunkTravelPx(f, 20, 4), 0.0);    // already moved
  EXPECT_DOUBLE_EQ(chunkTravelPx(f, 39, 4), 0.0);    // past the end: no valid entry
  // Across the 360-degree seam the shorter way counts (1910 -> 10 is 20 px, not 1900).
  DatasetFrames seam = track(0.0f);
  for (int t = 0; t < 40; ++t) seam.track.x[seam.track.at(t, 1)] = t < 20 ? 1910.0f : 10.0f;
  EXPECT_NEAR(chunkTravelPx(seam, 18, 4), 20.0, 1e-4);
}

TEST(MotionOversampling, UnexplainedTravelIsWhatConstantVelocityMisses) {
  // Joint 1 glides 5 px a frame from frame 10 on: a glide under way is explained, its onset is not (row 8
  // has no 10 frames before it: no velocity).
  DatasetFrames f = track(0.0f);
  for (int t = 10; t < 40; ++t) f.track.x[f.track.at(t, 1)] = 500.0f + 5.0f * static_cast<float>(t - 10);
  EXPECT_NEAR(chunkTravelPx(f, 20, 4), 20.0, 1e-4);
  EXPECT_NEAR(chunkUnexplainedTravelPx(f, 20, 4), 0.0, 1e-4);
  EXPECT_NEAR(chunkUnexplainedTravelPx(f, 8, 4), 10.0, 1e-4);  // at rest at 8, 5 and 10 px on at 11 and 12
  // The first frame of a session has no velocity: all its travel is unexplained.
  f.session.assign(40, 0);
  for (int t = 20; t < 40; ++t) f.session[t] = 1;
  EXPECT_NEAR(chunkUnexplainedTravelPx(f, 20, 4), 20.0, 1e-4);
  // The jump of track(100): the rows before it score 100; the ten after it 40, by extrapolating its mean
  // velocity over the last 10 frames (10 px a frame) over a chunk in which nothing moves.
  const DatasetFrames jump = track(100.0f);
  EXPECT_DOUBLE_EQ(chunkUnexplainedTravelPx(jump, 16, 4), 100.0);
  EXPECT_DOUBLE_EQ(chunkUnexplainedTravelPx(jump, 20, 4), 40.0);
  EXPECT_DOUBLE_EQ(chunkUnexplainedTravelPx(jump, 29, 4), 40.0);
  EXPECT_DOUBLE_EQ(chunkUnexplainedTravelPx(jump, 30, 4), 0.0);
  const MotionOversampling drawn = oversampleMovingRows(jump, allRows(), 4, 0.125, 2, ChunkScore::kUnexplainedTravel);
  EXPECT_EQ(std::vector<std::int64_t>(drawn.rows.begin() + 40, drawn.rows.end()),
            (std::vector<std::int64_t>{16, 17, 18, 19, 20}));
  EXPECT_DOUBLE_EQ(drawn.threshold_px, 40.0);
}

TEST(MotionOversampling, TheFarthestTravellingRowsAreRepeatedAndTheRestKept) {
  const DatasetFrames f = track(100.0f);
  const std::vector<std::int64_t> rows = allRows();
  // Rows 16-19 hold the jump (travel 100); 10% of 40 is those 4.
  const MotionOversampling drawn = oversampleMovingRows(f, rows, 4, 0.1, 3);
  EXPECT_EQ(drawn.oversampled, 4);
  EXPECT_DOUBLE_EQ(drawn.threshold_px, 100.0);
  ASSERT_EQ(drawn.rows.size(), 40u + 2 * 4u);
  EXPECT_TRUE(std::equal(rows.begin(), rows.end(), drawn.rows.begin()));  // every row once, in order
  const std::vector<std::int64_t> extra(drawn.rows.begin() + 40, drawn.rows.end());
  EXPECT_EQ(extra, (std::vector<std::int64_t>{16, 17, 18, 19, 16, 17, 18, 19}));
  // A fraction that is not a whole number of rows is rounded up: 0.11 of 40 is 5 rows, ties by row order.
  const MotionOversampling five = oversampleMovingRows(f, rows, 4, 0.11, 2);
  EXPECT_EQ(five.oversampled, 5);
  EXPECT_EQ(five.threshold_px, 0.0);
  EXPECT_EQ(std::vector<std::int64_t>(five.rows.begin() + 40, five.rows.end()),
            (std::vector<std::int64_t>{0, 16, 17, 18, 19}));
}

TEST(MotionOversampling, OffLeavesTheRowsAsTheyAreAndBadSettingsAreErrors) {
  const DatasetFrames f = track(100.0f);
  const std::vector<std::int64_t> rows = allRows();
  EXPECT_EQ(oversampleMovingRows(f, rows, 4, 0.0, 4).rows, rows);
  EXPECT_EQ(oversampleMovingRows(f, rows, 4, 0.5, 1).rows, rows);
  EXPECT_EQ(oversampleMovingRows(f, rows, 4, 0.0, 4).oversampled, 0);
  EXPECT_THROW(oversampleMovingRows(f, rows, 4, -0.1, 4), ConfigError);
  EXPECT_THROW(oversampleMovingRows(f, rows, 4, 1.5, 4), ConfigError);
  EXPECT_THROW(oversampleMovingRows(f, rows, 4, 0.1, 0), ConfigError);
}

TEST(MotionOversampling, HeadTravelCountsOnlyTheHeadsJoints) {
  const DatasetFrames f = track(100.0f);
  const std::vector<std::int64_t> rows = allRows();
  // Joint 1 (the one that jumps) is a wrist: the head does not move; it is the nose: the head jumps.
  const std::vector<int> wrist_jumps{kNose, kRWrist}, nose_jumps{kRWrist, kNose};
  EXPECT_DOUBLE_EQ(chunkHeadTravelPx(f, 17, 4, wrist_jumps), 0.0);
  EXPECT_DOUBLE_EQ(chunkHeadTravelPx(f, 17, 4, nose_jumps), 100.0);
  EXPECT_DOUBLE_EQ(chunkTravelPx(f, 17, 4), 100.0);
  const MotionOversampling drawn = oversampleMovingRows(f, rows, 4, 0.1, 2, ChunkScore::kHeadTravel, nose_jumps);
  EXPECT_EQ(std::vector<std::int64_t>(drawn.rows.begin() + 40, drawn.rows.end()),
            (std::vector<std::int64_t>{16, 17, 18, 19}));
  // Ranked by the head alone, the wrist's jump is no motion: the first rows by order tie at 0.
  const MotionOversampling still = oversampleMovingRows(f, rows, 4, 0.1, 2, ChunkScore::kHeadTravel, wrist_jumps);
  EXPECT_EQ(still.threshold_px, 0.0);
  EXPECT_EQ(std::vector<std::int64_t>(still.rows.begin() + 40, still.rows.end()),
            (std::vector<std::int64_t>{0, 1, 2, 3}));
  // The joints must be the track's, and one of them the head's.
  EXPECT_THROW(oversampleMovingRows(f, rows, 4, 0.1, 2, ChunkScore::kHeadTravel, {}), ConfigError);
  EXPECT_THROW(oversampleMovingRows(f, rows, 4, 0.1, 2, ChunkScore::kHeadTravel, {kRWrist, kLWrist}), ConfigError);
}
