// Residual CNN encoder for the square equirectangular observations, trained end to end with the denoiser.
// Pearce et al.'s block (Conv3x3-BatchNorm-GELU twice, summed, / 1.414, then 2x max-pool); the input gets a
// stride-2 stem and one block per entry of `channels`, then a pooling head turns the final feature map
// [C, h, w] (C = channels.back(), h = w = imageEncoderMapSize()) into the feature vector the denoiser sees.
//
// Pooling heads, and why there is more than one. In the 360-degree frame the columns are azimuth (the
// facilitator straight ahead at the image centre, seats at +-120 degrees at x = 1/6 W and 5/6 W, the seat
// behind the camera at 180 degrees split across the left and right edges, see equirect_geometry.h). The
// policy has to relate the facilitator to where the others sit, which is a question of *where*:
//  - kAverage (the original head): global average pooling to C features. It keeps *what* is in the frame
//    and discards where, so a person at 0 degrees and one at 120 degrees look alike to the denoiser.
//  - kFlatten: the whole final map, C x h x w features in (channel, row, column) order. It keeps the
//    layout; the head can learn, for instance, that the leftmost and rightmost columns are both 180 degrees.
//    Its width grows with the map, so pair it with a small encoder (see the compute figures below).
//  - kSpatialSoftmax (Levine et al. 2016's spatial soft-argmax, which Chi et al.'s Diffusion Policy puts in
//    place of ResNet's global average pooling): for each channel a softmax over the h x w positions of that
//    channel's map and the expected position under it, 2C features (x_c, y_c) interleaved per channel.
//    Coordinates are the final map's cell centres scaled to (-1, 1): x = 2 (j + 0.5) / w - 1,
//    y = 2 (i + 0.5) / h - 1, so x is the azimuth / pi of the region the cell summarises (for power-of-two
//    sizes, to within half an input pixel) and y = -1 is straight up. It adds no parameters (BatchNorm's
//    scale lets the network sharpen the softmax), so the parameters are the same whatever the head.
//    Caveat: an expectation of x is not circular; a response split across the seam (a person sitting at
//    180 degrees) averages towards x = 0, the image centre.
// The convolutions zero-pad, so nothing before the head connects the two edges of the frame.
//
// Compute (imageEncoderMultiplyAdds, convolutions only, per sample): the original 128x128 [32, 64, 128]
// stem 16 encoder costs 171,638,784 multiply-adds (the stem 1.8 M, each block 56.6 M: a block's side halves
// as its widths double), against about 1.5 M in the denoiser, so on a CPU it is over 99% of the model and
// only a few epochs fit. 128x128 [16, 32, 64] costs 49.0 M (8x8 map); 64x64 [32, 64, 128] 42.9 M; 64x64
// [16, 32, 64] 12.2 M with stem 16, 10.8 M with stem 8 (4x4 map: 1,024 flatten features, 128 spatial-softmax
// features). Stacking two frames (in_channels 6) adds only the stem's share (1.8 M at 128x128).
#pragma once

#include <cstdint>
#include <string>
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

enum class ImagePooling { kAverage, kFlatten, kSpatialSoftmax };
std::string imagePoolingName(ImagePooling pooling);  // "average", "flatten", "spatial_softmax"
// Throws ConfigError naming the allowed values and the value given.
ImagePooling parseImagePooling(const std::string& name);

struct ImageEncoderOptions {
  TORCH_ARG(int64_t, image_size) = 128;
  // 3 for one BGR frame; a history of frames stacked as channels gives 3 x frames (6 for two frames).
  TORCH_ARG(int64_t, in_channels) = 3;
  TORCH_ARG(int64_t, stem_channels) = 16;
  TORCH_ARG(std::vector<int64_t>, channels) = std::vector<int64_t>{32, 64, 128};
  TORCH_ARG(ImagePooling, pooling) = ImagePooling::kAverage;
};

// Side of the final (square) feature map: ceil(image_size / 2) after the stem, halved (rounding down) by
// each block's max-pool; 8 for 128 with three blocks, 4 for 64. Throws c10::Error (TORCH_CHECK) for invalid
// options: sizes or channel counts below 1, no block, or an image too small to leave a map of at least 1x1
// (image_size >= 2^(blocks + 1) - 1; 15 for three blocks).
int64_t imageEncoderMapSize(const ImageEncoderOptions& options);
// Width of the encoder's output for these options (the ImageEncoder's featureDim()): C for kAverage,
// C x side x side for kFlatten, 2C for kSpatialSoftmax (C = channels.back()). Throws as imageEncoderMapSize.
int64_t imageEncoderFeatureDim(const ImageEncoderOptions& options);
// Multiply-adds per sample of the convolutions alone (out_h x out_w x out_c x in_c x 3 x 3 for each of the
// stem and the two convolutions of every block), from the sizes. Biases, BatchNorm, GELU, the residual sums,
// the max-pools and the pooling head are not counted (a few operations per activation: a few percent of
// the total for the sizes above). Throws as imageEncoderMapSize.
int64_t imageEncoderMultiplyAdds(const ImageEncoderOptions& options);

// Input [B, in_channels, S, S] float (already scaled to [-1, 1]), S = image_size; output [B, featureDim()].
// Throws c10::Error for invalid options (construction) or an input of another shape (forward).
class ImageEncoderImpl : public torch::nn::Module {
 public:
  explicit ImageEncoderImpl(const ImageEncoderOptions& options);
  torch::Tensor forward(const torch::Tensor& images);
  int64_t featureDim() const { return feature_dim_; }
  const ImageEncoderOptions& options() const { return options_; }

 private:
  ImageEncoderOptions options_;
  int64_t feature_dim_;
  torch::nn::Conv2d stem_{nullptr};
  torch::nn::BatchNorm2d stem_bn_{nullptr};
  torch::nn::ModuleList blocks_{nullptr};
};
TORCH_MODULE(ImageEncoder);

}  // namespace diffusion_facilitator
