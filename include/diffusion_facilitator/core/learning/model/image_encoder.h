// Residual CNN encoder for the 128x128 observations, trained end to end with the denoiser. Pearce et al.'s
// block (Conv3x3-BatchNorm-GELU twice, summed, / 1.414, then 2x max-pool); a 128x128 input gets a stride-2
// stem and one block per entry of `channels`, then global average pooling to a channels.back()-d feature.
#pragma once

#include <vector>

#include <torch/nn/module.h>
#include <torch/nn/modules/batchnorm.h>
#include <torch/nn/modules/container/modulelist.h>
#include <torch/nn/modules/conv.h>
#include <torch/nn/pimpl.h>

namespace diffusion_facilitator {

class ResidualConvBlockImpl : public torch::nn::Module {
 public:
  ResidualConvBlockImpl(int64_t in_channels, int64_t out_channels);
  torch::Tensor forward(const torch::Tensor& x);

 private:
  bool same_channels_;
  torch::nn::Conv2d conv1_{nullptr};
  torch::nn::BatchNorm2d bn1_{nullptr};
  torch::nn::Conv2d conv2_{nullptr};
  torch::nn::BatchNorm2d bn2_{nullptr};
};
TORCH_MODULE(ResidualConvBlock);

struct ImageEncoderOptions {
  TORCH_ARG(int64_t, image_size) = 128;
  TORCH_ARG(int64_t, stem_channels) = 16;
  TORCH_ARG(std::vector<int64_t>, channels) = std::vector<int64_t>{32, 64, 128};
};

// Input [B, 3, S, S] float (already scaled to [-1, 1]); output [B, channels.back()].
class ImageEncoderImpl : public torch::nn::Module {
 public:
  explicit ImageEncoderImpl(const ImageEncoderOptions& options);
  torch::Tensor forward(const torch::Tensor& images);
  int64_t featureDim() const { return options_.channels().back(); }

 private:
  ImageEncoderOptions options_;
  torch::nn::Conv2d stem_{nullptr};
  torch::nn::BatchNorm2d stem_bn_{nullptr};
  torch::nn::ModuleList blocks_{nullptr};
};
TORCH_MODULE(ImageEncoder);

}  // namespace diffusion_facilitator
