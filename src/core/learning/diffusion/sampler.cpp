#include "diffusion_facilitator/core/learning/diffusion/sampler.h"

#include <algorithm>
#include <cmath>
#include <string>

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
    throw InputError("diffusion steps tensor has shape " + shapeOf(t) + ", expected [" + std::to_string(a_0.size(0)) + "]");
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

at::Tensor sampleDiffusionX(const NoiseSchedule& schedule, const Denoiser& denoiser, const at::Tensor& initial,
                            const StepNoise& step_noise, const DiffusionXOptions& options) {
  if (!initial.defined() || initial.dim() != 2)
    throw InputError("initial noise must be [batch, action_dim], got " + shapeOf(initial));
  if (options.extra_steps < 0) throw ConfigError("Diffusion-X extra steps must be >= 0");
  at::Tensor a = initial;
  const int T = schedule.steps();
  for (int i = T; i >= 1 - options.extra_steps; --i) {
    const int tau = std::max(i, 1);
    at::Tensor eps = denoiser(a, tau);
    // Only the ordinary steps above 1 add noise; step 1 and all M extra steps are deterministic.
    at::Tensor z = (i > 1) ? step_noise(tau) : at::Tensor();
    a = ddpmReverseStep(schedule, a, eps, tau, z);
  }
  return a;
}

}  // namespace diffusion_facilitator
