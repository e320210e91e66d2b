// Own-motion dropout: the chosen rows show the facilitator's newest slot in every older frame (its motion zero)
// and leave the participants' slots and the newest frame as they were; the share is the share of rows.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/observation/keypoint_features.h"
#include "diffusion_facilitator/learning/training/own_motion_dropout.h"

namespace diffusion_facilitator {
namespace {

using torch::indexing::Slice;
constexpr int64_t kSlot = kKeypointFeaturesPerPerson;

// [rows, history * people * slot] random features.
torch::Tensor features(int64_t rows, int64_t history, int64_t people) {
  return torch::randn({rows, history * people * kSlot});
}

TEST(OwnMotionDropout, HeldRowsShowTheNewestFacilitatorSlotInEveryOlderFrameAndNothingElseChanges) {
  torch::manual_seed(3);
  const int64_t rows = 8, history = 3, people = 4;
  const torch::Tensor x = features(rows, history, people);
  const torch::Tensor y = dropOwnMotion(x, history, 1.0).reshape({rows, history, people * kSlot});
  const torch::Tensor frames = x.reshape({rows, history, people * kSlot});
  for (int64_t k = 1; k < history; ++k)
    EXPECT_TRUE(torch::equal(y.index({Slice(), k, Slice(0, kSlot)}), frames.index({Slice(), 0, Slice(0, kSlot)})));
  // The participants' slots of every frame, and the whole newest frame, as given.
  EXPECT_TRUE(torch::equal(y.index({Slice(), Slice(), Slice(kSlot, torch::indexing::None)}),
                           frames.index({Slice(), Slice(), Slice(kSlot, torch::indexing::None)})));
  EXPECT_TRUE(torch::equal(y.index({Slice(), 0}), frames.index({Slice(), 0})));
  // The input is not changed in place.
  EXPECT_FALSE(torch::equal(y.reshape({rows, -1}), x));
}

TEST(OwnMotionDropout, TheShareIsTheShareOfRowsHeld) {
  torch::manual_seed(5);
  const int64_t rows = 2000, history = 2, people = 2;
  const torch::Tensor x = features(rows, history, people);
  EXPECT_TRUE(torch::equal(dropOwnMotion(x, history, 0.0), x));
  EXPECT_TRUE(torch::equal(dropOwnMotion(x, 1, 0.7), x));  // one frame: no motion to hide
  const torch::Tensor y = dropOwnMotion(x, history, 0.25).reshape({rows, history, -1});
  const torch::Tensor held = (y.index({Slice(), 1, Slice(0, kSlot)}) == y.index({Slice(), 0, Slice(0, kSlot)})).all(1);
  const double share = held.to(torch::kDouble).mean().item<double>();
  EXPECT_NEAR(share, 0.25, 0.04);
  // A row not held is the input row.
  const torch::Tensor kept = held.logical_not();
  EXPECT_TRUE(torch::equal(y.reshape({rows, -1}).index({kept}), x.index({kept})));
}

TEST(OwnMotionDropout, ShapesThatAreNotWholeSlotsAndSharesOutsideZeroToOneAreErrors) {
  const torch::Tensor x = features(4, 2, 3);
  EXPECT_THROW(dropOwnMotion(x, 2, 1.5), InputError);
  EXPECT_THROW(dropOwnMotion(x, 2, -0.1), InputError);
  EXPECT_THROW(dropOwnMotion(x.index({Slice(), Slice(0, -1)}), 2, 0.5), InputError);
  EXPECT_THROW(dropOwnMotion(x, 4, 0.5), InputError);  // 6 slots do not split into 4 frames of whole slots
  EXPECT_THROW(dropOwnMotion(torch::zeros({2, 3, kSlot}), 1, 0.5), InputError);
}

}  // namespace
}  // namespace diffusion_facilitator
