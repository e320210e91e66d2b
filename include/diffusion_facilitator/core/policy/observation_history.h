// The frames a policy looks back on, for a stream of camera frames (a node, a rollout): keeps the last
// lookbackFrames() + 1 frames and hands out the spec's history (newest first, history_stride apart). At
// the start of a stream, before enough frames have come, the oldest frame stands in for the missing ones,
// as the dataset pads the first frames of a recording.
#pragma once

#include <deque>

#include "diffusion_facilitator/core/policy/facilitator_policy.h"

namespace diffusion_facilitator {

class ObservationHistory {
 public:
  explicit ObservationHistory(const ObservationSpec& spec);
  void push(ObservedFrame frame);
  bool empty() const { return frames_.empty(); }
  // Throws InputError if no frame was pushed yet.
  PolicyObservation observation() const;
  void reset() { frames_.clear(); }

 private:
  int history_;
  int stride_;
  std::size_t keep_;                  // lookbackFrames() + 1
  std::deque<ObservedFrame> frames_;  // newest first
};

}  // namespace diffusion_facilitator
