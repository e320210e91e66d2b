#include "diffusion_facilitator/core/policy/observation_history.h"

#include <algorithm>

#include "diffusion_facilitator/core/errors.h"

namespace diffusion_facilitator {

ObservationHistory::ObservationHistory(const ObservationSpec& spec)
    : history_(spec.history), stride_(spec.history_stride), keep_(static_cast<std::size_t>(spec.lookbackFrames()) + 1) {
  spec.validate();
}

void ObservationHistory::push(ObservedFrame frame) {
  frames_.push_front(std::move(frame));
  while (frames_.size() > keep_) frames_.pop_back();
}

PolicyObservation ObservationHistory::observation() const {
  if (frames_.empty()) throw InputError("no frame observed yet");
  PolicyObservation o;
  for (int k = 0; k < history_; ++k) {
    const std::size_t index = std::min(frames_.size() - 1, static_cast<std::size_t>(k * stride_));
    o.frames.push_back(frames_[index]);
  }
  return o;
}

}  // namespace diffusion_facilitator
