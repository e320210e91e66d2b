// Simple policies that a learned one has to beat, scored by the same evaluation on the same samples:
//   constant_velocity  each predicted joint of the facilitator keeps the velocity of a least-squares line
//                      through its positions in the observation history (seam-aware); no motion for a joint
//                      seen in fewer than two of those frames.
//   nearest_chunk      retrieval: the training sample whose keypoint features (keypoint_features.h, the
//                      history concatenated) are nearest in L2 to the observation's; its chunk is the
//                      prediction, and the K nearest are the K samples.
//   random_chunk       a control that ignores the observation: a training chunk drawn at random (seeded);
//                      what best-of-K reaches by covering the training distribution alone.
// Training chunks come from the dataset's training split (never a held-out frame); a step whose target is
// invalid holds the previous valid displacement.
#pragma once

#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "diffusion_facilitator/core/dataset/hdf5_dataset.h"
#include "diffusion_facilitator/core/policy/facilitator_policy.h"

namespace diffusion_facilitator {

class ConstantVelocityPolicy : public FacilitatorPolicy {
 public:
  explicit ConstantVelocityPolicy(ObservationSpec spec);
  const ObservationSpec& spec() const override { return spec_; }
  // Throws InputError for an observation without frames or without an image size.
  PolicyPrediction predict(const PolicyObservation& observation) override;
  std::string name() const override { return "constant_velocity"; }

 private:
  ObservationSpec spec_;
};

// The training split's chunks (and, for retrieval, their observations' keypoint features).
struct TrainingChunks {
  std::vector<PolicyPrediction> chunks;
  std::vector<std::vector<float>> features;  // empty unless loaded with features
  // Throws InputError when the dataset has no training sample.
  static TrainingChunks load(const DatasetReader& dataset, bool with_features);
};

class TrainingChunkPolicy : public FacilitatorPolicy {
 public:
  enum class Pick { kNearest, kRandom };
  // kNearest needs `chunks` loaded with features. Throws ConfigError otherwise, or when there is no chunk.
  TrainingChunkPolicy(ObservationSpec spec, std::shared_ptr<const TrainingChunks> chunks, Pick pick,
                      std::uint64_t seed = 0);
  const ObservationSpec& spec() const override { return spec_; }
  PolicyPrediction predict(const PolicyObservation& observation) override;
  // kNearest: the `count` nearest, nearest first; kRandom: `count` independent draws.
  std::vector<PolicyPrediction> predictSamples(const PolicyObservation& observation, int count) override;
  std::string name() const override { return pick_ == Pick::kNearest ? "nearest_chunk" : "random_chunk"; }

 private:
  ObservationSpec spec_;
  std::shared_ptr<const TrainingChunks> chunks_;
  Pick pick_;
  std::mt19937_64 rng_;
};

// The baselines named in `names` ("constant_velocity", "nearest_chunk", "random_chunk"), in that order of
// the list; the training chunks are read once. Throws ConfigError for an unknown name.
std::vector<std::unique_ptr<FacilitatorPolicy>> makeBaselinePolicies(const std::vector<std::string>& names,
                                                                     const DatasetReader& dataset, std::uint64_t seed);
const std::vector<std::string>& baselinePolicyNames();

}  // namespace diffusion_facilitator
