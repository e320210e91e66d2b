// DDPM noise schedules: the linear one of Pearce et al. (REFERENCE.md section 2) and the squared-cosine one of
// Nichol & Dhariwal that Diffusion Policy trains with (REFERENCE.md section 3).
// Plain numbers, no torch and no network: the samplers and the training loss read them.
#pragma once

#include <string>
#include <vector>

namespace diffusion_facilitator {

class NoiseSchedule {
 public:
  // Steps are numbered 1..steps as in the paper; beta_1 = beta_first, beta_T = beta_last.
  // Throws ConfigError unless steps >= 1 and 0 < beta_first <= beta_last < 1.
  // With the paper's defaults alphaBar(50) is about 0.603: the forward process stops far from N(0, I), yet
  // sampling starts from N(0, I), so the sampler starts from a distribution the network never saw.
  static NoiseSchedule linear(int steps = 50, double beta_first = 1e-4, double beta_last = 0.02);

  // Squared-cosine schedule (Nichol & Dhariwal 2021, built as diffusers' "squaredcos_cap_v2"):
  //   f(u) = cos^2(((u + offset) / (1 + offset)) * pi / 2),  beta_t = min(1 - f(t / T) / f((t - 1) / T), max_beta).
  // alphaBar(T) ends near 0 (about 1e-6 for T = 50), so x_T really is close to N(0, I) and starting the sampler
  // from N(0, I) matches what the network was trained on. This matters most for high-dimensional action chunks:
  // with the linear schedule every one of the D dimensions keeps sqrt(0.603) of its signal at t = T, so the
  // gap between the true x_T and N(0, I) (their KL divergence) grows in proportion to D. beta_T is max_beta
  // (capped), so alpha_T = 1 - max_beta > 0, alphaBar stays in (0, 1) and no step divides by zero. Throws ConfigError
  // unless steps >= 1, 0 < max_beta < 1 and offset >= 0.
  static NoiseSchedule squaredCosine(int steps = 50, double max_beta = 0.999, double offset = 0.008);

  const std::string& name() const { return name_; }  // "linear" or "squared_cosine"
  int steps() const { return steps_; }
  double beta(int t) const;
  double alpha(int t) const;     // 1 - beta_t
  double alphaBar(int t) const;  // prod_{s<=t} alpha_s, in (0, 1) for every t in 1..T
  double sigma(int t) const;     // sqrt(beta_t): the reverse step's noise scale
  // Coefficient of the predicted noise in the reverse step: beta_t / sqrt(1 - alphabar_t).
  double epsilonCoefficient(int t) const;

 private:
  NoiseSchedule() = default;
  void check(int t) const;

  std::string name_;
  int steps_ = 0;
  std::vector<double> beta_;       // index t (0 unused)
  std::vector<double> alpha_bar_;  // index t (index 0 holds 1)
};

}  // namespace diffusion_facilitator
