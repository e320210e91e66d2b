#include "diffusion_facilitator/core/observation/discussion_context.h"

#include <algorithm>
#include <cmath>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/core/observation/keypoint_features.h"

namespace diffusion_facilitator {

std::vector<int> DiscussionMoment::quietest() const {
  std::vector<std::pair<int, double>> order = spoken_s;
  // The simulator's order (facilitator_behaviour.cpp): fewest seconds first, then the lower seat id.
  std::sort(order.begin(), order.end(), [](const auto& a, const auto& b) {
    return a.second != b.second ? a.second < b.second : a.first < b.first;
  });
  std::vector<int> ids;
  for (std::size_t k = 0; k < order.size() && k < 2; ++k) ids.push_back(order[k].first);
  return ids;
}

int discussionContextDim(const ObservationSpec& spec) {
  if (spec.discussion_context == DiscussionContext::kNone) return 0;
  return 1 + (spec.max_people - 1) * kDiscussionFeaturesPerSlot;
}

int observationFeatureDim(const ObservationSpec& spec) {
  return keypointFeatureDim(spec) + discussionContextDim(spec);
}

std::vector<float> discussionContextFeatures(const DiscussionMoment& moment, const PeopleFrame& frame,
                                             const ObservationSpec& spec) {
  std::vector<float> out(static_cast<std::size_t>(discussionContextDim(spec)), 0.f);
  if (out.empty()) return out;
  if (!(moment.silence_s >= 0.0) || !std::isfinite(moment.silence_s))
    throw InputError("discussion context: the silence must be 0 or more seconds, got " +
                     std::to_string(moment.silence_s));
  out[0] = static_cast<float>(std::min(moment.silence_s, kDiscussionSilenceCapSeconds));
  const std::vector<int> quiet = moment.quietest();
  double total = 0.0;
  for (const auto& [id, seconds] : moment.spoken_s) total += seconds;
  const std::vector<const Person*> slots = keypointSlotPeople(frame, spec);
  for (std::size_t slot = 1; slot < slots.size(); ++slot) {
    const Person* p = slots[slot];
    if (!p || p->id < 0) continue;  // an empty slot, or a person no seat can be told for
    float* f = out.data() + 1 + (slot - 1) * kDiscussionFeaturesPerSlot;
    f[0] = p->id == moment.speaker ? 1.f : 0.f;
    f[1] = std::find(quiet.begin(), quiet.end(), p->id) != quiet.end() ? 1.f : 0.f;
    for (const auto& [id, seconds] : moment.spoken_s)
      if (id == p->id && total > 0.0) f[2] = static_cast<float>(seconds / total);
  }
  return out;
}

}  // namespace diffusion_facilitator
