// The lagged facilitator: a lagged row shows the participants of its frame with the facilitator (its whole
// history) of a frame `lag` earlier, and its target runs from that lagged pose to the same future frames.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "diffusion_facilitator/core/config/config_node.h"
#include "diffusion_facilitator/core/dataset/dataset_builder.h"
#include "diffusion_facilitator/core/dataset/facilitator_lag.h"
#include "diffusion_facilitator/core/dataset/hdf5_dataset.h"
#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/observation/keypoint_features.h"
#include "simulated_session.h"
#include "test_temp_dir.h"

namespace diffusion_facilitator {
namespace {

class FacilitatorLagTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ConfigNode cfg;
    cfg.set("duration_s", "20");
    cfg.set("style", "teacher");
    cfg.set("seed", "4");
    const Session session = writeSimulatedSession((dir_.path() / "session").string(), cfg);
    DatasetBuildOptions o;  // keypoints, history 2 x 3, horizon 30
    o.eval_fraction = 0.0;
    buildDataset(session, (dir_.path() / "k.h5").string(), o);
    reader_ = std::make_unique<DatasetReader>((dir_.path() / "k.h5").string());
  }
  const ObservationSpec& spec() const { return reader_->spec(); }
  std::vector<std::int64_t> starts() const { return segmentStarts(reader_->frames()); }

  TestTempDir dir_;
  std::unique_ptr<DatasetReader> reader_;
};

TEST_F(FacilitatorLagTest, ALaggedRowShowsTheEarlierFacilitatorAndItsFutureFromThere) {
  const std::int64_t t = 300, lag = 6;
  DatasetBatch lagged = reader_->read({t, t + 1});
  const DatasetBatch as_read = lagged;
  EXPECT_EQ(lagFacilitator(lagged, reader_->frames(), starts(), spec(), {static_cast<int>(lag), 0}),
            (std::vector<int>{static_cast<int>(lag), 0}));
  const DatasetBatch earlier = reader_->read({t - lag});

  const auto frame_dim = static_cast<std::size_t>(keypointFrameFeatureDim(spec()));
  const auto history = static_cast<std::size_t>(spec().history);
  for (std::size_t h = 0; h < history; ++h) {
    const auto at = h * frame_dim;
    // The facilitator's slot (its own pose about its own centre) is that of the frame lag earlier.
    for (int i = 0; i < kKeypointFeaturesPerPerson; ++i)
      EXPECT_FLOAT_EQ(lagged.features[at + static_cast<std::size_t>(i)],
                      earlier.features[at + static_cast<std::size_t>(i)]);
    // The participants are those of frame t: every slot present as it was.
    for (int p = 1; p < spec().max_people; ++p) {
      const auto present = at + static_cast<std::size_t>(p * kKeypointFeaturesPerPerson);
      EXPECT_EQ(lagged.features[present], as_read.features[present]);
    }
  }
  // The target: from the lagged pose to t + 1 .. t + H, the chunk of t plus the motion from t - lag to t.
  const FacilitatorTrack& track = reader_->frames().track;
  const std::size_t joints = spec().joints.size();
  int compared = 0;
  for (int s = 0; s < spec().horizon; ++s)
    for (std::size_t j = 0; j < joints; ++j) {
      const std::size_t v = static_cast<std::size_t>(s) * joints + j;
      const bool valid =
          track.valid[track.at(t - lag, static_cast<int>(j))] && track.valid[track.at(t, static_cast<int>(j))];
      if (!as_read.action_valid[v] || !valid) continue;
      EXPECT_EQ(lagged.action_valid[v], 1);
      const float moved_x = track.x[track.at(t, static_cast<int>(j))] - track.x[track.at(t - lag, static_cast<int>(j))];
      const float moved_y = track.y[track.at(t, static_cast<int>(j))] - track.y[track.at(t - lag, static_cast<int>(j))];
      EXPECT_NEAR(lagged.actions[2 * v], as_read.actions[2 * v] + moved_x, 1e-3);
      EXPECT_NEAR(lagged.actions[2 * v + 1], as_read.actions[2 * v + 1] + moved_y, 1e-3);
      ++compared;
    }
  EXPECT_GT(compared, spec().horizon * static_cast<int>(joints) / 2);
  // The row with lag 0 is as read.
  const auto row_features = frame_dim * history;
  EXPECT_TRUE(std::equal(as_read.features.begin() + static_cast<std::ptrdiff_t>(row_features), as_read.features.end(),
                         lagged.features.begin() + static_cast<std::ptrdiff_t>(row_features)));
  const auto row_actions = static_cast<std::ptrdiff_t>(spec().actionDim());
  EXPECT_TRUE(
      std::equal(as_read.actions.begin() + row_actions, as_read.actions.end(), lagged.actions.begin() + row_actions));
}

TEST_F(FacilitatorLagTest, TheLagStopsAtTheSegmentsStartAndBadArgumentsAreErrors) {
  // Frame 2 can lag 2 frames at most: lag 9 is lag 2; frame 0 cannot lag at all.
  DatasetBatch clamped = reader_->read({2, 0});
  const DatasetBatch first = clamped;
  // The lags applied are returned (the trainer marks the lagged rows with them).
  EXPECT_EQ(lagFacilitator(clamped, reader_->frames(), starts(), spec(), {9, 9}), (std::vector<int>{2, 0}));
  DatasetBatch two = reader_->read({2});
  lagFacilitator(two, reader_->frames(), starts(), spec(), {2});
  const auto row_actions = static_cast<std::ptrdiff_t>(spec().actionDim());
  EXPECT_TRUE(std::equal(two.actions.begin(), two.actions.end(), clamped.actions.begin()));
  EXPECT_TRUE(
      std::equal(first.actions.begin() + row_actions, first.actions.end(), clamped.actions.begin() + row_actions));

  DatasetBatch batch = reader_->read({100});
  EXPECT_THROW(lagFacilitator(batch, reader_->frames(), starts(), spec(), {}), InputError);
  EXPECT_THROW(lagFacilitator(batch, reader_->frames(), starts(), spec(), {-1}), InputError);
  ObservationSpec plotted = spec();
  plotted.conditioning = Conditioning::kPlotted;
  EXPECT_THROW(lagFacilitator(batch, reader_->frames(), starts(), plotted, {3}), InputError);
}

TEST(FacilitatorLagDraw, DrawsTheShareOfRowsLateByOneToTheMostFramesAndFlagsTheLaggedOnes) {
  std::mt19937_64 none_rng(3), all_rng(3), half_rng(3), again_rng(3);
  EXPECT_EQ(drawFacilitatorLags(50, 0.0, 9, none_rng), std::vector<int>(50, 0));
  const std::vector<int> all = drawFacilitatorLags(200, 1.0, 9, all_rng);
  EXPECT_EQ(*std::min_element(all.begin(), all.end()), 1);
  EXPECT_EQ(*std::max_element(all.begin(), all.end()), 9);
  const std::vector<int> half = drawFacilitatorLags(2000, 0.5, 4, half_rng);
  const auto late = std::count_if(half.begin(), half.end(), [](int lag) { return lag > 0; });
  EXPECT_GT(late, 900);
  EXPECT_LT(late, 1100);
  EXPECT_EQ(drawFacilitatorLags(2000, 0.5, 4, again_rng), half);  // the same seed draws the same lags
  EXPECT_EQ(laggedRowFlags({0, 3, 0, 1}), std::vector<float>({0.0f, 1.0f, 0.0f, 1.0f}));
}

}  // namespace
}  // namespace diffusion_facilitator
