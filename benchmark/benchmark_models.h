// The model sizes the decision benchmarks measure, named once: the reference size of Pearce et al. (the
// PolicyNetworkConfig defaults, attention 1024 x 16 heads, feed-forward 256) and the compact size meant for a
// 2-core CPU (attention 128 x 4 heads, feed-forward 128, the main job's), with the default image encoder.
#pragma once

#include "diffusion_facilitator/learning/model/policy_network.h"

namespace diffusion_facilitator {
namespace bench {

inline PolicyNetworkConfig benchmarkModel(const ObservationSpec& spec, bool compact,
                                          PolicyKind kind = PolicyKind::kDiffusion) {
  PolicyNetworkConfig c;
  c.kind = kind;
  c.encoder.stem_channels(16).channels({16, 32, 64}).pooling(ImagePooling::kFlatten);
  if (compact) {
    c.attention_dim = 128;
    c.heads = 4;
    c.feedforward_dim = 128;
  }
  c.configureFor(spec);
  return c;
}

}  // namespace bench
}  // namespace diffusion_facilitator
