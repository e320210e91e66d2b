// A training augmentation for a robot that lags behind the scene: the facilitator shown some frames late.
// The human facilitator of the training data turns toward a new speaker within 0.3 s, so its observed pose
// is never behind the participants and a policy learns to carry its own turn on; held at a turn's onset its
// plans stopped following the speaker (docs/experiment.md, "Held still"). A robot that has not turned yet is
// in exactly that state. A lagged row shows the participants of frame t with the facilitator of frame t - lag
// (its whole history lagged alike), and its target is the human's future from that lagged pose: the chunk
// of frame t - lag over lag + H steps, its last H steps, so the policy learns to catch up with where the
// human went, as DART-style perturbations teach behaviour cloning to recover.
#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include "diffusion_facilitator/core/dataset/hdf5_dataset.h"

namespace diffusion_facilitator {

// Rewrites row k of `batch` (read by DatasetReader::read for the keypoints conditioning) as its lagged copy for
// `lags[k]` > 0 frames, the lag shortened so frame t - lag stays in t's segment (`segment_start`:
// segmentStarts(frames)); a row whose lag is 0 after that is left as read. Returns the lag applied to each row
// (after the shortening). Throws InputError for an image conditioning (there is no facilitator slot to lag), a
// lag list of another length, or a negative lag.
std::vector<int> lagFacilitator(DatasetBatch& batch, const DatasetFrames& frames,
                                const std::vector<std::int64_t>& segment_start, const ObservationSpec& spec,
                                const std::vector<int>& lags);

// The lags training draws for `rows` rows from `rng`: each row, with probability `share`, 1 to `max_frames`
// frames (uniform), else 0. The trainer and its loss probe draw them alike, so the probe scores the rows
// as the network learns them.
std::vector<int> drawFacilitatorLags(std::size_t rows, double share, int max_frames, std::mt19937_64& rng);

// 1 for each row whose applied lag (lagFacilitator's result) is above 0, else 0: the rows a mean head kept
// to the lagged rows learns on (TrainerOptions::mean_loss_rows "lagged").
std::vector<float> laggedRowFlags(const std::vector<int>& applied);

}  // namespace diffusion_facilitator
