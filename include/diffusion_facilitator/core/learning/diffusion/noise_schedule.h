// The DDPM noise schedule of Pearce et al. (REFERENCE.md section 2): linear beta from beta_1 to beta_T.
// Plain numbers, no torch and no network: the samplers and the training loss read them.
#pragma once

#include <vector>

namespace diffusion_facilitator {

class NoiseSchedule {
 public:
  // Steps are numbered 1..steps as in the paper; beta_1 = beta_first, beta_T = beta_last.
  // Throws ConfigError unless steps >= 1 and 0 < beta_first <= beta_last < 1.
  static NoiseSchedule linear(int steps = 50, double beta_first = 1e-4, double beta_last = 0.02);

  int steps() const { return steps_; }
  double beta(int t) const;
  double alpha(int t) const;             // 1 - beta_t
  double alphaBar(int t) const;          // prod_{s<=t} alpha_s
  double sigma(int t) const;             // sqrt(beta_t): the reverse step's noise scale
  // Coefficient of the predicted noise in the reverse step: beta_t / sqrt(1 - alphabar_t).
  double epsilonCoefficient(int t) const;

 private:
  NoiseSchedule() = default;
  void check(int t) const;

  int steps_ = 0;
  std::vector<double> beta_;       // index t (0 unused)
  std::vector<double> alpha_bar_;  // index t (0 unused)
};

}  // namespace diffusion_facilitator
