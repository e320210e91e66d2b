// DDPM reverse steps and Diffusion-X sampling, independent of any network: the caller passes the denoiser
// as a callable and (for deterministic tests) the noise. The observation is not an argument: a caller
// embeds it once and captures the embedding in the denoiser, so it is not recomputed at each of the T+M steps.
#pragma once

#include <functional>

#include <ATen/core/Tensor.h>

#include "diffusion_facilitator/core/learning/diffusion/noise_schedule.h"

namespace diffusion_facilitator {

// Predicted noise for noisy actions `a_t` ([B, D]) at step t (1..T; the network is fed t / T).
using Denoiser = std::function<at::Tensor(const at::Tensor& a_t, int t)>;
// The noise z added by the reverse step that leaves step t (called for t = T..2 only; step 1 adds none).
using StepNoise = std::function<at::Tensor(int t)>;

// One DDPM reverse step: a_{t-1} = (a_t - beta_t / sqrt(1 - alphabar_t) * eps) / sqrt(alpha_t) + sigma_t * z,
// with z ignored (may be undefined) at t = 1.
at::Tensor ddpmReverseStep(const NoiseSchedule& schedule, const at::Tensor& a_t, const at::Tensor& eps, int t,
                           const at::Tensor& z);

// Forward process for training: sqrt(alphabar_t) * a_0 + sqrt(1 - alphabar_t) * eps, t a [B] integer tensor.
at::Tensor addNoise(const NoiseSchedule& schedule, const at::Tensor& a_0, const at::Tensor& eps, const at::Tensor& t);

struct DiffusionXOptions {
  int extra_steps = 8;  // M: noise-free steps at t = 1 after the T ordinary ones (0 gives plain DDPM)
};

// Starts from a_T = `initial` and runs i = T .. 1 - M with tau = max(i, 1): T + M denoiser calls.
// Throws InputError if `initial` is not [B, D] or a noise tensor has another shape.
at::Tensor sampleDiffusionX(const NoiseSchedule& schedule, const Denoiser& denoiser, const at::Tensor& initial,
                            const StepNoise& step_noise, const DiffusionXOptions& options = {});

}  // namespace diffusion_facilitator
