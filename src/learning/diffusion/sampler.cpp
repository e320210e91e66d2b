#include "diffusion_facilitator/learning/diffusion/sampler.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "diffusion_facilitator/core/errors.h"

namespace diffusion_facilitator {
namespace {

std::string shapeOf(const at::Tensor& t) {
  if (!t.defined()) return "undefined";
  std::string s = "[";
  for (int64_t i = 0; i < t.dim(); ++i) s += (i ? ", " : "") + std::to_string(t.size(i));
  return s + "]";
}

void requireSameShape(const at::Tensor& reference, const at::Tensor& t, const std::string& what) {
  if (!t.defined() || t.sizes() != reference.sizes())
    throw InputError(what + " has shape " + shapeOf(t) + ", expected " + shapeOf(reference));
}

std::string number(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

void checkInitial(const at::Tensor& initial) {
  if (!initial.defined() || initial.dim() != 2)
    throw InputError("initial noise must be [batch, action_dim], got " + shapeOf(initial));
}

void checkExtraSteps(int extra_steps) {
  if (extra_steps < 0)
    throw ConfigError("Diffusion-X extra steps must be >= 0 (0 turns them off), got " + std::to_string(extra_steps));
}

void checkClip(double clip_sample) {
  if (!(clip_sample >= 0.0 && std::isfinite(clip_sample)))
    throw ConfigError("clip_sample must be >= 0 (0 turns clipping off; e.g. 1 for actions in [-1, 1]), got " +
                      number(clip_sample));
}

// Checks only the fields the chosen sampler uses.
void checkOptions(const NoiseSchedule& schedule, const SamplerOptions& options) {
  checkClip(options.clip_sample);
  if (options.kind != SamplerKind::kDdpm) checkExtraSteps(options.extra_steps);
  if (options.kind == SamplerKind::kDdim) {
    ddimTimesteps(schedule.steps(), options.ddim_steps);  // throws for S outside 1..T
    if (!(options.ddim_eta >= 0.0 && std::isfinite(options.ddim_eta)))
      throw ConfigError("DDIM eta must be >= 0 (0: deterministic, 1: DDPM-like noise), got " +
                        number(options.ddim_eta));
  }
}

// x0_hat = (a_t - sqrt(1 - ab_t) eps) / sqrt(ab_t), clipped when clip_sample > 0. ab_t > 0 for every schedule.
at::Tensor predictX0(const at::Tensor& a_t, const at::Tensor& eps, double ab_t, double clip_sample) {
  at::Tensor x0 = (a_t - std::sqrt(1.0 - ab_t) * eps) / std::sqrt(ab_t);
  return clip_sample > 0.0 ? x0.clamp(-clip_sample, clip_sample) : x0;
}

// One DDPM step; the eps form unless clipping asks for the x0 form.
at::Tensor ddpmStep(const NoiseSchedule& schedule, const at::Tensor& a, const at::Tensor& eps, int t,
                    const at::Tensor& z, double clip) {
  return clip > 0.0 ? ddpmPosteriorStep(schedule, a, eps, t, z, clip) : ddpmReverseStep(schedule, a, eps, t, z);
}

// The T ordinary DDPM steps; noise for steps T..2, none at step 1.
at::Tensor ddpmSteps(const NoiseSchedule& schedule, const Denoiser& denoiser, const at::Tensor& initial,
                     const StepNoise& step_noise, double clip) {
  at::Tensor a = initial;
  for (int t = schedule.steps(); t >= 1; --t) {
    at::Tensor eps = denoiser(a, t);
    at::Tensor z = (t > 1) ? step_noise(t) : at::Tensor();
    a = ddpmStep(schedule, a, eps, t, z, clip);
  }
  return a;
}

// Diffusion-X's M noise-free steps at t = 1.
at::Tensor extraSteps(const NoiseSchedule& schedule, const Denoiser& denoiser, at::Tensor a, int extra_steps,
                      double clip) {
  for (int i = 0; i < extra_steps; ++i) a = ddpmStep(schedule, a, denoiser(a, 1), 1, at::Tensor(), clip);
  return a;
}

at::Tensor ddimSteps(const NoiseSchedule& schedule, const Denoiser& denoiser, const at::Tensor& initial,
                     const StepNoise& step_noise, const SamplerOptions& options) {
  const std::vector<int> taus = ddimTimesteps(schedule.steps(), options.ddim_steps);
  at::Tensor a = initial;
  for (std::size_t k = 0; k < taus.size(); ++k) {
    const int t = taus[k];
    const bool last = k + 1 == taus.size();
    const double ab = schedule.alphaBar(t);
    const double ab_prev = last ? 1.0 : schedule.alphaBar(taus[k + 1]);
    at::Tensor eps = denoiser(a, t);
    requireSameShape(a, eps, "predicted noise at step " + std::to_string(t));
    const at::Tensor x0 = predictX0(a, eps, ab, options.clip_sample);
    const double sigma = options.ddim_eta * std::sqrt((1.0 - ab_prev) / (1.0 - ab) * (1.0 - ab / ab_prev));
    const double direction = std::sqrt(std::max(0.0, 1.0 - ab_prev - sigma * sigma));
    at::Tensor next = std::sqrt(ab_prev) * x0 + direction * eps;
    if (options.ddim_eta > 0.0 && !last) {
      at::Tensor z = step_noise(t);
      requireSameShape(a, z, "sampling noise at step " + std::to_string(t));
      next = next + sigma * z;
    }
    a = next;
  }
  return a;
}

}  // namespace

at::Tensor ddpmReverseStep(const NoiseSchedule& schedule, const at::Tensor& a_t, const at::Tensor& eps, int t,
                           const at::Tensor& z) {
  requireSameShape(a_t, eps, "predicted noise at step " + std::to_string(t));
  at::Tensor mean = (a_t - schedule.epsilonCoefficient(t) * eps) / std::sqrt(schedule.alpha(t));
  if (t == 1) return mean;
  requireSameShape(a_t, z, "sampling noise at step " + std::to_string(t));
  return mean + schedule.sigma(t) * z;
}

at::Tensor addNoise(const NoiseSchedule& schedule, const at::Tensor& a_0, const at::Tensor& eps, const at::Tensor& t) {
  requireSameShape(a_0, eps, "training noise");
  if (t.dim() != 1 || t.size(0) != a_0.size(0))
    throw InputError("diffusion steps tensor has shape " + shapeOf(t) + ", expected [" + std::to_string(a_0.size(0)) +
                     "]");
  std::vector<float> sqrt_ab(static_cast<std::size_t>(schedule.steps()) + 1, 1.0f);
  std::vector<float> sqrt_1mab(sqrt_ab.size(), 0.0f);
  for (int s = 1; s <= schedule.steps(); ++s) {
    sqrt_ab[s] = static_cast<float>(std::sqrt(schedule.alphaBar(s)));
    sqrt_1mab[s] = static_cast<float>(std::sqrt(1.0 - schedule.alphaBar(s)));
  }
  const auto opts = torch::TensorOptions().dtype(a_0.scalar_type()).device(a_0.device());
  at::Tensor idx = t.to(torch::kLong).to(a_0.device());
  at::Tensor c0 = torch::tensor(sqrt_ab).to(opts).index_select(0, idx).unsqueeze(1);
  at::Tensor c1 = torch::tensor(sqrt_1mab).to(opts).index_select(0, idx).unsqueeze(1);
  return c0 * a_0 + c1 * eps;
}

at::Tensor ddpmPosteriorStep(const NoiseSchedule& schedule, const at::Tensor& a_t, const at::Tensor& eps, int t,
                             const at::Tensor& z, double clip_sample) {
  checkClip(clip_sample);
  requireSameShape(a_t, eps, "predicted noise at step " + std::to_string(t));
  const double ab_t = schedule.alphaBar(t);  // also checks t
  const double ab_prev = t > 1 ? schedule.alphaBar(t - 1) : 1.0;
  const double beta = schedule.beta(t);
  const at::Tensor x0 = predictX0(a_t, eps, ab_t, clip_sample);
  // 1 - ab_t > 0 for every schedule (beta_t > 0), so neither coefficient divides by zero.
  const double coef0 = std::sqrt(ab_prev) * beta / (1.0 - ab_t);
  const double coef_t = std::sqrt(1.0 - beta) * (1.0 - ab_prev) / (1.0 - ab_t);
  at::Tensor mean = coef0 * x0 + coef_t * a_t;
  if (t == 1) return mean;
  requireSameShape(a_t, z, "sampling noise at step " + std::to_string(t));
  return mean + schedule.sigma(t) * z;
}

at::Tensor sampleDiffusionX(const NoiseSchedule& schedule, const Denoiser& denoiser, const at::Tensor& initial,
                            const StepNoise& step_noise, const DiffusionXOptions& options) {
  checkInitial(initial);
  checkExtraSteps(options.extra_steps);
  at::Tensor a = ddpmSteps(schedule, denoiser, initial, step_noise, 0.0);
  return extraSteps(schedule, denoiser, a, options.extra_steps, 0.0);
}

std::string samplerKindName(SamplerKind kind) {
  switch (kind) {
    case SamplerKind::kDiffusionX:
      return "diffusion_x";
    case SamplerKind::kDdpm:
      return "ddpm";
    case SamplerKind::kDdim:
      return "ddim";
  }
  throw ConfigError("unknown sampler kind " + std::to_string(static_cast<int>(kind)));
}

SamplerKind parseSamplerKind(const std::string& name) {
  for (SamplerKind kind : {SamplerKind::kDiffusionX, SamplerKind::kDdpm, SamplerKind::kDdim})
    if (name == samplerKindName(kind)) return kind;
  throw ConfigError("unknown sampler '" + name + "'; allowed: diffusion_x, ddpm, ddim");
}

std::vector<int> ddimTimesteps(int steps, int ddim_steps) {
  if (ddim_steps < 1 || ddim_steps > steps)
    throw ConfigError("DDIM steps must be in 1.." + std::to_string(steps) + " (the schedule's steps), got " +
                      std::to_string(ddim_steps));
  if (ddim_steps == 1) return {steps};
  std::vector<int> taus;
  taus.reserve(static_cast<std::size_t>(ddim_steps));
  // S <= T makes the stride (T - 1) / (S - 1) >= 1, so the timesteps are distinct and strictly decreasing.
  for (int k = 0; k < ddim_steps; ++k)
    taus.push_back(steps - static_cast<int>(static_cast<int64_t>(k) * (steps - 1) / (ddim_steps - 1)));
  return taus;
}

int denoiserCalls(const NoiseSchedule& schedule, const SamplerOptions& options) {
  checkOptions(schedule, options);
  switch (options.kind) {
    case SamplerKind::kDiffusionX:
      return schedule.steps() + options.extra_steps;
    case SamplerKind::kDdpm:
      return schedule.steps();
    case SamplerKind::kDdim:
      return options.ddim_steps + options.extra_steps;
  }
  throw ConfigError("unknown sampler kind " + std::to_string(static_cast<int>(options.kind)));
}

at::Tensor sample(const NoiseSchedule& schedule, const Denoiser& denoiser, const at::Tensor& initial,
                  const StepNoise& step_noise, const SamplerOptions& options) {
  checkOptions(schedule, options);
  checkInitial(initial);
  const double clip = options.clip_sample;
  switch (options.kind) {
    case SamplerKind::kDiffusionX:
      return extraSteps(schedule, denoiser, ddpmSteps(schedule, denoiser, initial, step_noise, clip),
                        options.extra_steps, clip);
    case SamplerKind::kDdpm:
      return ddpmSteps(schedule, denoiser, initial, step_noise, clip);
    case SamplerKind::kDdim:
      return extraSteps(schedule, denoiser, ddimSteps(schedule, denoiser, initial, step_noise, options),
                        options.extra_steps, clip);
  }
  throw ConfigError("unknown sampler kind " + std::to_string(static_cast<int>(options.kind)));
}

}  // namespace diffusion_facilitator
