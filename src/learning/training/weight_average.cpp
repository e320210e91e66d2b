#include "diffusion_facilitator/learning/training/weight_average.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <torch/torch.h>

namespace diffusion_facilitator {
namespace {

// The tensor of `to` named `name`; the networks are of the same settings, so a missing one is a bug.
torch::Tensor& counterpart(torch::OrderedDict<std::string, torch::Tensor>& to, const std::string& name) {
  torch::Tensor* t = to.find(name);
  if (!t) throw std::logic_error("weight average: the networks differ (no " + name + ")");
  return *t;
}

void copyBuffers(PolicyNetwork& to, const PolicyNetwork& from,
                 const std::function<bool(const std::string&)>& take = nullptr) {
  auto buffers = to->named_buffers();
  for (const auto& b : from->named_buffers())
    if (!take || take(b.key())) counterpart(buffers, b.key()).copy_(b.value());
}

}  // namespace

double averageDecay(std::int64_t steps_done, double max_decay) {
  const double warm = 1.0 - std::pow(1.0 + static_cast<double>(std::max<std::int64_t>(steps_done, 0)), -0.75);
  return std::min(warm, max_decay);
}

void updateAverage(PolicyNetwork& average, const PolicyNetwork& network, double decay) {
  torch::NoGradGuard no_grad;
  auto parameters = average->named_parameters();
  for (const auto& p : network->named_parameters())
    counterpart(parameters, p.key()).mul_(decay).add_(p.value().detach(), 1.0 - decay);
  copyBuffers(average, network);
}

void copyWeights(PolicyNetwork& to, const PolicyNetwork& from) { copyWeightsWhere(to, from, nullptr); }

void copyWeightsWhere(PolicyNetwork& to, const PolicyNetwork& from,
                      const std::function<bool(const std::string&)>& take) {
  torch::NoGradGuard no_grad;
  auto parameters = to->named_parameters();
  for (const auto& p : from->named_parameters())
    if (!take || take(p.key())) counterpart(parameters, p.key()).copy_(p.value().detach());
  copyBuffers(to, from, take);
}

}  // namespace diffusion_facilitator
