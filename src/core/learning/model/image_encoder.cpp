#include "diffusion_facilitator/core/learning/model/image_encoder.h"

#include <torch/torch.h>

namespace diffusion_facilitator {

ResidualConvBlockImpl::ResidualConvBlockImpl(int64_t in_channels, int64_t out_channels)
    : same_channels_(in_channels == out_channels) {
  conv1_ = register_module("conv1", torch::nn::Conv2d(torch::nn::Conv2dOptions(in_channels, out_channels, 3).padding(1)));
  bn1_ = register_module("bn1", torch::nn::BatchNorm2d(out_channels));
  conv2_ = register_module("conv2", torch::nn::Conv2d(torch::nn::Conv2dOptions(out_channels, out_channels, 3).padding(1)));
  bn2_ = register_module("bn2", torch::nn::BatchNorm2d(out_channels));
}

torch::Tensor ResidualConvBlockImpl::forward(const torch::Tensor& x) {
  torch::Tensor x1 = torch::gelu(bn1_(conv1_(x)));
  torch::Tensor x2 = torch::gelu(bn2_(conv2_(x1)));
  // With equal widths the input itself is the shortcut; otherwise the first conv's output is.
  return ((same_channels_ ? x : x1) + x2) / 1.414;
}

ImageEncoderImpl::ImageEncoderImpl(const ImageEncoderOptions& o) : options_(o) {
  TORCH_CHECK(!o.channels().empty(), "the image encoder needs at least one block");
  TORCH_CHECK(o.image_size() >= (2 << o.channels().size()), "image size ", o.image_size(), " too small for ",
              o.channels().size(), " down-sampling blocks");
  stem_ = register_module("stem", torch::nn::Conv2d(torch::nn::Conv2dOptions(3, o.stem_channels(), 3).stride(2).padding(1)));
  stem_bn_ = register_module("stem_bn", torch::nn::BatchNorm2d(o.stem_channels()));
  blocks_ = register_module("blocks", torch::nn::ModuleList());
  int64_t in = o.stem_channels();
  for (int64_t c : o.channels()) {
    blocks_->push_back(ResidualConvBlock(in, c));
    in = c;
  }
}

torch::Tensor ImageEncoderImpl::forward(const torch::Tensor& images) {
  TORCH_CHECK(images.dim() == 4 && images.size(1) == 3 && images.size(2) == options_.image_size() &&
                  images.size(3) == options_.image_size(),
              "image encoder expects [batch, 3, ", options_.image_size(), ", ", options_.image_size(), "], got ",
              images.sizes());
  torch::Tensor x = torch::gelu(stem_bn_(stem_(images)));
  for (const auto& block : *blocks_) x = torch::max_pool2d(block->as<ResidualConvBlock>()->forward(x), 2);
  return x.mean({2, 3});
}

}  // namespace diffusion_facilitator
