// DDPM reverse steps and the samplers built on them (Diffusion-X, plain DDPM, DDIM), independent of any network:
// the caller passes the denoiser as a callable and (for deterministic tests) the noise. The observation is not an
// argument: a caller embeds it once and captures the embedding in the denoiser, so it is not recomputed at each
// of the sampler's steps.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <ATen/core/Tensor.h>

#include "diffusion_facilitator/learning/diffusion/noise_schedule.h"

namespace diffusion_facilitator {

// Predicted noise for noisy actions `a_t` ([B, D]) at step t (1..T; the network is fed t / T).
using Denoiser = std::function<at::Tensor(const at::Tensor& a_t, int t)>;
// The noise z added by the reverse step that leaves step t (called only for steps that add noise; never for
// the step that ends the schedule or for Diffusion-X's extra steps).
using StepNoise = std::function<at::Tensor(int t)>;

// One DDPM reverse step: a_{t-1} = (a_t - beta_t / sqrt(1 - alphabar_t) * eps) / sqrt(alpha_t) + sigma_t * z,
// with z ignored (may be undefined) at t = 1.
at::Tensor ddpmReverseStep(const NoiseSchedule& schedule, const at::Tensor& a_t, const at::Tensor& eps, int t,
                           const at::Tensor& z);

// The same step in its x0 form, which is where clipping can act: x0_hat = (a_t - sqrt(1 - ab_t) eps) / sqrt(ab_t),
// clipped to [-clip_sample, clip_sample] if clip_sample > 0, then the posterior mean
//   coef0 * x0_hat + coef_t * a_t,  coef0 = sqrt(ab_{t-1}) beta_t / (1 - ab_t),
//                                   coef_t = sqrt(alpha_t) (1 - ab_{t-1}) / (1 - ab_t),  ab_0 = 1,
// plus Pearce's sigma_t * z = sqrt(beta_t) * z for t > 1 (z ignored at t = 1, where the result is x0_hat itself).
// Unclipped it equals ddpmReverseStep up to float rounding. Throws ConfigError if clip_sample < 0.
at::Tensor ddpmPosteriorStep(const NoiseSchedule& schedule, const at::Tensor& a_t, const at::Tensor& eps, int t,
                             const at::Tensor& z, double clip_sample);

// Forward process for training: sqrt(alphabar_t) * a_0 + sqrt(1 - alphabar_t) * eps, t a [B] integer tensor.
at::Tensor addNoise(const NoiseSchedule& schedule, const at::Tensor& a_0, const at::Tensor& eps, const at::Tensor& t);

struct DiffusionXOptions {
  int extra_steps = 8;  // M: noise-free steps at t = 1 after the T ordinary ones (0 gives plain DDPM)
};

// Starts from a_T = `initial` and runs i = T .. 1 - M with tau = max(i, 1): T + M denoiser calls.
// Throws InputError if `initial` is not [B, D] or a noise tensor has another shape.
at::Tensor sampleDiffusionX(const NoiseSchedule& schedule, const Denoiser& denoiser, const at::Tensor& initial,
                            const StepNoise& step_noise, const DiffusionXOptions& options = {});

// ---- One entry point for all samplers, chosen by configuration ----

enum class SamplerKind {
  kDiffusionX,  // Pearce et al.: the T DDPM steps, then M noise-free steps at t = 1 (T + M calls)
  kDdpm,        // the T DDPM steps alone (T calls)
  kDdim,        // DDIM (Song et al.) on S strided steps, then the same M steps at t = 1 (S + M calls); the same
                // noise-prediction network serves without retraining (REFERENCE.md section 3)
};

std::string samplerKindName(SamplerKind kind);  // "diffusion_x", "ddpm", "ddim"
// Inverse of samplerKindName; throws ConfigError naming the allowed values and the value given.
SamplerKind parseSamplerKind(const std::string& name);

struct SamplerOptions {
  SamplerKind kind = SamplerKind::kDiffusionX;
  int extra_steps = 8;       // M >= 0: Diffusion-X's noise-free steps at t = 1; used by diffusion_x and ddim,
                             // ignored (taken as 0) by ddpm
  int ddim_steps = 10;       // S, 1..T: DDIM's strided steps (see ddimTimesteps); ddim only
  double ddim_eta = 0.0;     // >= 0; 0: deterministic DDIM, 1: DDPM-like posterior noise; ddim only
  double clip_sample = 0.0;  // > 0: the predicted x0 is clipped to [-clip_sample, clip_sample] at every step
                             // (as diffusers' clip_sample with clip_sample_range); 0: off. Useful when the
                             // actions are normalised to [-1, 1] (REFERENCE.md section 3)
};

// The S timesteps DDIM visits, from T down to 1, both ends included and evenly strided:
//   tau_k = T - floor(k (T - 1) / (S - 1)),  k = 0..S-1  (S = 1: just T).
// E.g. S = 5 of T = 50: 50, 38, 26, 14, 1; S = T: T, T-1, ..., 1 (the DDPM steps). Starting at T matters:
// `initial` is drawn from N(0, I), which only alphaBar(T) is meant to match. Throws ConfigError unless
// 1 <= S <= T.
std::vector<int> ddimTimesteps(int steps, int ddim_steps);

// Denoiser calls one sample() call makes: T + M (diffusion_x), T (ddpm), S + M (ddim). Validates the options
// as sample() does (ConfigError).
int denoiserCalls(const NoiseSchedule& schedule, const SamplerOptions& options);

// Runs the sampler `options.kind` from a_T = `initial` ([B, D], usually N(0, I)).
// - diffusion_x with clip_sample 0 gives exactly sampleDiffusionX's result; ddpm is the same with M = 0.
//   With clip_sample > 0 every step is ddpmPosteriorStep instead. Noise is drawn for steps T..2.
// - ddim: for each tau_k of ddimTimesteps, with ab = alphaBar(tau_k) and ab_prev = alphaBar(tau_{k+1}) (1 after
//   the last timestep):
//     x0_hat = (x - sqrt(1 - ab) eps) / sqrt(ab)  (clipped if clip_sample > 0; eps itself is kept, as diffusers
//              does by default),
//     sigma  = eta * sqrt((1 - ab_prev) / (1 - ab) * (1 - ab / ab_prev)),
//     x_prev = sqrt(ab_prev) x0_hat + sqrt(max(0, 1 - ab_prev - sigma^2)) eps + sigma z
//   (for eta <= 1 the max never acts). step_noise(tau_k) is called only when eta > 0 and never at the last
//   timestep (where sigma = 0). The last timestep lands on x0_hat; then come the M noise-free steps at t = 1
//   as in diffusion_x.
// Throws InputError if `initial` is not [B, D] or the denoiser or noise returns another shape; ConfigError for
// options out of range (M < 0, S outside 1..T, eta < 0, clip_sample < 0).
at::Tensor sample(const NoiseSchedule& schedule, const Denoiser& denoiser, const at::Tensor& initial,
                  const StepNoise& step_noise, const SamplerOptions& options);

}  // namespace diffusion_facilitator
