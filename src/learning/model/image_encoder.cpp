#include "diffusion_facilitator/learning/model/image_encoder.h"

#include <torch/torch.h>

#include "diffusion_facilitator/core/errors.h"

namespace diffusion_facilitator {

std::string imagePoolingName(ImagePooling pooling) {
  switch (pooling) {
    case ImagePooling::kAverage:
      return "average";
    case ImagePooling::kFlatten:
      return "flatten";
    case ImagePooling::kSpatialSoftmax:
      return "spatial_softmax";
  }
  throw ConfigError("unknown image pooling value " + std::to_string(static_cast<int>(pooling)));
}

ImagePooling parseImagePooling(const std::string& name) {
  if (name == "average") return ImagePooling::kAverage;
  if (name == "flatten") return ImagePooling::kFlatten;
  if (name == "spatial_softmax") return ImagePooling::kSpatialSoftmax;
  throw ConfigError("unknown image pooling '" + name + "': allowed values are average, flatten, spatial_softmax");
}

namespace {
constexpr int64_t kKernel = 3;

// Output side of the stride-2, padding-1, 3x3 stem.
int64_t stemSide(int64_t image_size) { return (image_size - 1) / 2 + 1; }

void checkOptions(const ImageEncoderOptions& o) {
  TORCH_CHECK(o.image_size() >= 1, "image encoder: image_size must be at least 1, got ", o.image_size());
  TORCH_CHECK(o.in_channels() >= 1, "image encoder: in_channels must be at least 1, got ", o.in_channels());
  TORCH_CHECK(o.stem_channels() >= 1, "image encoder: stem_channels must be at least 1, got ", o.stem_channels());
  TORCH_CHECK(!o.channels().empty(), "the image encoder needs at least one block");
  for (int64_t c : o.channels()) TORCH_CHECK(c >= 1, "image encoder: every block needs at least 1 channel, got ", c);
  int64_t side = stemSide(o.image_size());
  for (size_t i = 0; i < o.channels().size(); ++i) side /= 2;
  TORCH_CHECK(side >= 1, "image size ", o.image_size(), " too small for ", o.channels().size(),
              " down-sampling blocks (needs at least ", (int64_t{2} << o.channels().size()) - 1, ")");
}
}  // namespace

int64_t imageEncoderMapSize(const ImageEncoderOptions& o) {
  checkOptions(o);
  int64_t side = stemSide(o.image_size());
  for (size_t i = 0; i < o.channels().size(); ++i) side /= 2;
  return side;
}

int64_t imageEncoderFeatureDim(const ImageEncoderOptions& o) {
  const int64_t side = imageEncoderMapSize(o);
  const int64_t c = o.channels().back();
  switch (o.pooling()) {
    case ImagePooling::kAverage:
      return c;
    case ImagePooling::kFlatten:
      return c * side * side;
    case ImagePooling::kSpatialSoftmax:
      return 2 * c;
  }
  TORCH_CHECK(false, "image encoder: unknown pooling value ", static_cast<int>(o.pooling()));
}

int64_t imageEncoderMultiplyAdds(const ImageEncoderOptions& o) {
  checkOptions(o);
  const int64_t k2 = kKernel * kKernel;
  int64_t side = stemSide(o.image_size());
  int64_t total = side * side * o.stem_channels() * o.in_channels() * k2;
  int64_t in = o.stem_channels();
  for (int64_t c : o.channels()) {
    // Both convolutions keep the side (padding 1); the max-pool after them halves it.
    total += side * side * c * (in + c) * k2;
    side /= 2;
    in = c;
  }
  return total;
}

ResidualConvBlockImpl::ResidualConvBlockImpl(int64_t in_channels, int64_t out_channels)
    : same_channels_(in_channels == out_channels) {
  conv1_ =
      register_module("conv1", torch::nn::Conv2d(torch::nn::Conv2dOptions(in_channels, out_channels, 3).padding(1)));
  bn1_ = register_module("bn1", torch::nn::BatchNorm2d(out_channels));
  conv2_ =
      register_module("conv2", torch::nn::Conv2d(torch::nn::Conv2dOptions(out_channels, out_channels, 3).padding(1)));
  bn2_ = register_module("bn2", torch::nn::BatchNorm2d(out_channels));
}

torch::Tensor ResidualConvBlockImpl::forward(const torch::Tensor& x) {
  torch::Tensor x1 = torch::gelu(bn1_(conv1_(x)));
  torch::Tensor x2 = torch::gelu(bn2_(conv2_(x1)));
  // With equal widths the input itself is the shortcut; otherwise the first conv's output is.
  return ((same_channels_ ? x : x1) + x2) / 1.414;
}

ImageEncoderImpl::ImageEncoderImpl(const ImageEncoderOptions& o)
    : options_(o), feature_dim_(imageEncoderFeatureDim(o)) {
  const auto stem_options = torch::nn::Conv2dOptions(o.in_channels(), o.stem_channels(), kKernel).stride(2).padding(1);
  stem_ = register_module("stem", torch::nn::Conv2d(stem_options));
  stem_bn_ = register_module("stem_bn", torch::nn::BatchNorm2d(o.stem_channels()));
  blocks_ = register_module("blocks", torch::nn::ModuleList());
  int64_t in = o.stem_channels();
  for (int64_t c : o.channels()) {
    blocks_->push_back(ResidualConvBlock(in, c));
    in = c;
  }
}

namespace {
// Softmax over each channel's h x w positions, then the expected cell centre in (-1, 1):
// [B, C, h, w] -> [B, 2C] as (x_0, y_0, x_1, y_1, ...).
torch::Tensor spatialSoftArgmax(const torch::Tensor& x) {
  const int64_t h = x.size(2), w = x.size(3);
  torch::Tensor p = torch::softmax(x.flatten(2), -1);                          // [B, C, h*w], row-major
  torch::Tensor xs = (torch::arange(w, x.options()) + 0.5) * (2.0 / w) - 1.0;  // column centres
  torch::Tensor ys = (torch::arange(h, x.options()) + 0.5) * (2.0 / h) - 1.0;  // row centres
  torch::Tensor grid_x = xs.repeat({h});                                       // position i*w + j -> xs[j]
  torch::Tensor grid_y = ys.repeat_interleave(w);                              // position i*w + j -> ys[i]
  torch::Tensor ex = (p * grid_x).sum(-1);
  torch::Tensor ey = (p * grid_y).sum(-1);
  return torch::stack({ex, ey}, -1).flatten(1);
}
}  // namespace

torch::Tensor ImageEncoderImpl::forward(const torch::Tensor& images) {
  const int64_t s = options_.image_size();
  TORCH_CHECK(
      images.dim() == 4 && images.size(1) == options_.in_channels() && images.size(2) == s && images.size(3) == s,
      "image encoder expects [batch, ", options_.in_channels(), ", ", s, ", ", s, "], got ", images.sizes());
  torch::Tensor x = torch::gelu(stem_bn_(stem_(images)));
  for (const auto& block : *blocks_) x = torch::max_pool2d(block->as<ResidualConvBlock>()->forward(x), 2);
  switch (options_.pooling()) {
    case ImagePooling::kAverage:
      return x.mean({2, 3});
    case ImagePooling::kFlatten:
      return x.flatten(1);
    case ImagePooling::kSpatialSoftmax:
      return spatialSoftArgmax(x);
  }
  TORCH_CHECK(false, "image encoder: unknown pooling value ", static_cast<int>(options_.pooling()));
}

}  // namespace diffusion_facilitator
