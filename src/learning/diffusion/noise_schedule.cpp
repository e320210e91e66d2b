#include "diffusion_facilitator/learning/diffusion/noise_schedule.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "diffusion_facilitator/core/errors.h"

namespace diffusion_facilitator {

NoiseSchedule NoiseSchedule::linear(int steps, double beta_first, double beta_last) {
  if (steps < 1) throw ConfigError("diffusion steps must be >= 1, got " + std::to_string(steps));
  if (!(beta_first > 0.0 && beta_first <= beta_last && beta_last < 1.0))
    throw ConfigError("beta schedule needs 0 < beta_first <= beta_last < 1, got " + std::to_string(beta_first) +
                      " .. " + std::to_string(beta_last));
  NoiseSchedule s;
  s.name_ = "linear";
  s.steps_ = steps;
  s.beta_.assign(static_cast<std::size_t>(steps) + 1, 0.0);
  s.alpha_bar_.assign(static_cast<std::size_t>(steps) + 1, 1.0);
  for (int t = 1; t <= steps; ++t) {
    // Step 1 gets beta_first and step T gets beta_last, evenly spaced in between.
    const double f = steps == 1 ? 0.0 : static_cast<double>(t - 1) / (steps - 1);
    s.beta_[t] = beta_first + f * (beta_last - beta_first);
    s.alpha_bar_[t] = s.alpha_bar_[t - 1] * (1.0 - s.beta_[t]);
  }
  return s;
}

NoiseSchedule NoiseSchedule::squaredCosine(int steps, double max_beta, double offset) {
  if (steps < 1) throw ConfigError("diffusion steps must be >= 1, got " + std::to_string(steps));
  if (!(max_beta > 0.0 && max_beta < 1.0))
    throw ConfigError("squared-cosine schedule needs 0 < max_beta < 1, got " + std::to_string(max_beta));
  if (!(offset >= 0.0 && std::isfinite(offset)))
    throw ConfigError("squared-cosine schedule needs offset >= 0, got " + std::to_string(offset));
  const double pi = std::acos(-1.0);
  auto f = [&](double u) {
    const double c = std::cos((u + offset) / (1.0 + offset) * pi / 2.0);
    return c * c;
  };
  NoiseSchedule s;
  s.name_ = "squared_cosine";
  s.steps_ = steps;
  s.beta_.assign(static_cast<std::size_t>(steps) + 1, 0.0);
  s.alpha_bar_.assign(static_cast<std::size_t>(steps) + 1, 1.0);
  for (int t = 1; t <= steps; ++t) {
    const double beta =
        std::min(1.0 - f(static_cast<double>(t) / steps) / f(static_cast<double>(t - 1) / steps), max_beta);
    // f is strictly decreasing, so beta > 0 unless steps is so large that neighbouring values round together.
    if (!(beta > 0.0))
      throw ConfigError("squared-cosine schedule with " + std::to_string(steps) + " steps has a zero beta at step " +
                        std::to_string(t) + "; use fewer steps");
    s.beta_[t] = beta;
    s.alpha_bar_[t] = s.alpha_bar_[t - 1] * (1.0 - beta);
  }
  return s;
}

void NoiseSchedule::check(int t) const {
  if (t < 1 || t > steps_)
    throw InputError("diffusion step " + std::to_string(t) + " outside 1.." + std::to_string(steps_));
}

double NoiseSchedule::beta(int t) const {
  check(t);
  return beta_[t];
}
double NoiseSchedule::alpha(int t) const {
  check(t);
  return 1.0 - beta_[t];
}
double NoiseSchedule::alphaBar(int t) const {
  check(t);
  return alpha_bar_[t];
}
double NoiseSchedule::sigma(int t) const {
  check(t);
  return std::sqrt(beta_[t]);
}
double NoiseSchedule::epsilonCoefficient(int t) const {
  check(t);
  return beta_[t] / std::sqrt(1.0 - alpha_bar_[t]);
}

}  // namespace diffusion_facilitator
