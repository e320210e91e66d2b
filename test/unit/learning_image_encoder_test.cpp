// The image encoder's options: pooling heads (average, flatten, spatial softmax), stacked input channels,
// small (64x64) inputs, the analytic multiply-add count, and the errors for bad options and inputs.
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "diffusion_facilitator/core/errors.h"
#include "diffusion_facilitator/learning/model/image_encoder.h"

using namespace diffusion_facilitator;

namespace {
// Small models gain nothing from threads on the shared 2-core machine (see learning_model_test.cpp).
const bool kSingleThreaded = [] {
  torch::set_num_threads(1);
  return true;
}();

const std::vector<ImagePooling> kAllPoolings = {ImagePooling::kAverage, ImagePooling::kFlatten,
                                                ImagePooling::kSpatialSoftmax};

ImageEncoderOptions smallOptions(ImagePooling pooling, int64_t stem = 16) {
  return ImageEncoderOptions().image_size(64).stem_channels(stem).channels({16, 32, 64}).pooling(pooling);
}

// Every convolution's weights drawn uniformly from [0.5, 1.5] x gain / fan_in (a non-negative local
// weighted average, times about gain) and its bias set to zero; BatchNorm left at its defaults and used in
// eval mode (the identity up to eps). See SpatialSoftmaxFollowsABrightBlob.
void makeBrightnessDetector(ImageEncoderImpl& enc, double gain) {
  torch::NoGradGuard no_grad;
  torch::manual_seed(1);
  for (const auto& m : enc.modules(/*include_self=*/false)) {
    if (auto* conv = m->as<torch::nn::Conv2dImpl>()) {
      conv->weight.uniform_(0.5, 1.5).mul_(gain / static_cast<double>(conv->weight[0].numel()));
      conv->bias.zero_();
    }
  }
}

// A dark image (-1) with a bright (+1) square of side `side` whose top-left corner is (row, col).
torch::Tensor blobImage(int64_t size, int64_t row, int64_t col, int64_t side) {
  torch::Tensor img = -torch::ones({1, 3, size, size});
  img.index_put_({torch::indexing::Slice(), torch::indexing::Slice(), torch::indexing::Slice(row, row + side),
                  torch::indexing::Slice(col, col + side)},
                 1.0);
  return img;
}
}  // namespace

TEST(LearningImageEncoder, PoolingNamesRoundTripAndConfigError) {
  EXPECT_EQ(imagePoolingName(ImagePooling::kAverage), "average");
  EXPECT_EQ(imagePoolingName(ImagePooling::kFlatten), "flatten");
  EXPECT_EQ(imagePoolingName(ImagePooling::kSpatialSoftmax), "spatial_softmax");
  for (ImagePooling p : kAllPoolings) EXPECT_EQ(parseImagePooling(imagePoolingName(p)), p);
  EXPECT_THROW(parseImagePooling("spatial-softmax"), ConfigError);
  EXPECT_THROW(parseImagePooling(""), ConfigError);
  try {
    parseImagePooling("max");
    FAIL() << "parseImagePooling accepted 'max'";
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("'max'"), std::string::npos) << what;
    for (const char* allowed : {"average", "flatten", "spatial_softmax"})
      EXPECT_NE(what.find(allowed), std::string::npos) << what;
  }
}

TEST(LearningImageEncoder, DefaultsKeepTheOriginalEncoder) {
  const ImageEncoderOptions o;
  EXPECT_EQ(o.image_size(), 128);
  EXPECT_EQ(o.in_channels(), 3);
  EXPECT_EQ(o.stem_channels(), 16);
  EXPECT_EQ(o.channels(), (std::vector<int64_t>{32, 64, 128}));
  EXPECT_EQ(o.pooling(), ImagePooling::kAverage);
  EXPECT_EQ(imageEncoderMapSize(o), 8);
  EXPECT_EQ(imageEncoderFeatureDim(o), 128);
}

TEST(LearningImageEncoder, MultiplyAddsHandCount) {
  // 8x8, 2 input channels, stem 3, one block of 4: stem out 4x4: 16*3*2*9 = 864; block at 4x4: conv 3->4
  // 16*4*3*9 = 1728, conv 4->4 16*4*4*9 = 2304.
  EXPECT_EQ(imageEncoderMultiplyAdds(ImageEncoderOptions().image_size(8).in_channels(2).stem_channels(3).channels({4})),
            864 + 1728 + 2304);
  // Odd size 9, 1 channel, stem 2, blocks 3 and 5: stem out 5x5 (ceil 9/2): 25*2*1*9 = 450; block 1 at 5x5:
  // 25*3*2*9 = 1350 + 25*3*3*9 = 2025; pool to 2x2 (floor); block 2: 4*5*3*9 = 540 + 4*5*5*9 = 900.
  const ImageEncoderOptions odd = ImageEncoderOptions().image_size(9).in_channels(1).stem_channels(2).channels({3, 5});
  EXPECT_EQ(imageEncoderMultiplyAdds(odd), 450 + 1350 + 2025 + 540 + 900);
  EXPECT_EQ(imageEncoderMapSize(odd), 1);
  // The pooling head is not counted.
  EXPECT_EQ(imageEncoderMultiplyAdds(ImageEncoderOptions().pooling(ImagePooling::kFlatten)),
            imageEncoderMultiplyAdds(ImageEncoderOptions()));
  // The default 128x128 [32, 64, 128] stem 16 encoder, "about 172 M": stem 64*64*16*3*9 = 1,769,472, and each
  // block 56,623,104 (its side halves as its widths double).
  EXPECT_EQ(imageEncoderMultiplyAdds(ImageEncoderOptions()), 1'769'472 + 3 * 56'623'104);
  EXPECT_EQ(imageEncoderMultiplyAdds(ImageEncoderOptions()), 171'638'784);
  // Stacked frames only make the stem wider.
  EXPECT_EQ(imageEncoderMultiplyAdds(ImageEncoderOptions().in_channels(6)),
            imageEncoderMultiplyAdds(ImageEncoderOptions()) + 1'769'472);
  // The small encoder is 14 times cheaper.
  EXPECT_EQ(imageEncoderMultiplyAdds(smallOptions(ImagePooling::kFlatten)), 12'238'848);
}

TEST(LearningImageEncoder, ShapesAndFeatureDimForEveryPooling) {
  torch::NoGradGuard no_grad;
  struct Case {
    ImageEncoderOptions options;
    int64_t side;
  };
  std::vector<Case> cases;
  for (ImagePooling p : kAllPoolings) {
    cases.push_back({ImageEncoderOptions().pooling(p), 8});
    cases.push_back({smallOptions(p, 16), 4});
    cases.push_back({smallOptions(p, 8), 4});
    cases.push_back({ImageEncoderOptions().image_size(64).pooling(p), 4});
  }
  for (const Case& c : cases) {
    const ImageEncoderOptions& o = c.options;
    SCOPED_TRACE(imagePoolingName(o.pooling()) + " at " + std::to_string(o.image_size()) + ", stem " +
                 std::to_string(o.stem_channels()) + ", last block " + std::to_string(o.channels().back()));
    EXPECT_EQ(imageEncoderMapSize(o), c.side);
    const int64_t last = o.channels().back();
    const int64_t expected = o.pooling() == ImagePooling::kAverage   ? last
                             : o.pooling() == ImagePooling::kFlatten ? last * c.side * c.side
                                                                     : 2 * last;
    ImageEncoder enc(o);
    enc->eval();
    EXPECT_EQ(enc->featureDim(), expected);
    EXPECT_EQ(imageEncoderFeatureDim(o), expected);
    torch::Tensor f = enc->forward(torch::randn({2, 3, o.image_size(), o.image_size()}));
    EXPECT_EQ(f.sizes(), (std::vector<int64_t>{2, expected}));
    EXPECT_TRUE(torch::isfinite(f).all().item<bool>());
  }
}

TEST(LearningImageEncoder, PoolingHeadsShareParametersAndAgree) {
  // The heads add no parameters, so encoders built from one seed are the same network; average and spatial
  // softmax are then functions of the flattened (channel, row, column) map.
  torch::NoGradGuard no_grad;
  std::vector<ImageEncoder> encs;
  for (ImagePooling p : kAllPoolings) {
    torch::manual_seed(11);
    encs.emplace_back(smallOptions(p));
    encs.back()->eval();
  }
  EXPECT_EQ(encs[0]->parameters().size(), encs[1]->parameters().size());
  EXPECT_EQ(encs[0]->parameters().size(), encs[2]->parameters().size());
  torch::manual_seed(12);
  torch::Tensor images = torch::randn({3, 3, 64, 64});
  torch::Tensor average = encs[0]->forward(images);
  torch::Tensor map = encs[1]->forward(images).view({3, 64, 4, 4});
  torch::Tensor keypoints = encs[2]->forward(images).view({3, 64, 2});
  EXPECT_TRUE(torch::allclose(average, map.mean({2, 3}), 1e-5, 1e-6));
  torch::Tensor p = torch::softmax(map.flatten(2), -1).view({3, 64, 4, 4});
  torch::Tensor centres = torch::tensor({-0.75, -0.25, 0.25, 0.75});
  EXPECT_TRUE(torch::allclose(keypoints.select(2, 0), (p.sum(2) * centres).sum(-1), 1e-5, 1e-6));  // x: columns
  EXPECT_TRUE(torch::allclose(keypoints.select(2, 1), (p.sum(3) * centres).sum(-1), 1e-5, 1e-6));  // y: rows
}

TEST(LearningImageEncoder, StackedFramesAsChannels) {
  torch::NoGradGuard no_grad;
  ImageEncoder enc(smallOptions(ImagePooling::kSpatialSoftmax).in_channels(6));
  enc->eval();
  EXPECT_EQ(enc->named_parameters()["stem.weight"].sizes(), (std::vector<int64_t>{16, 6, 3, 3}));
  EXPECT_EQ(enc->forward(torch::randn({2, 6, 64, 64})).sizes(), (std::vector<int64_t>{2, 128}));
  EXPECT_THROW(enc->forward(torch::randn({2, 3, 64, 64})), c10::Error);
  ImageEncoder flat(ImageEncoderOptions().in_channels(6).pooling(ImagePooling::kFlatten));
  flat->eval();
  EXPECT_EQ(flat->forward(torch::randn({1, 6, 128, 128})).sizes(), (std::vector<int64_t>{1, 128 * 8 * 8}));
}

TEST(LearningImageEncoder, GradientsReachTheStem) {
  for (ImagePooling p : kAllPoolings) {
    SCOPED_TRACE(imagePoolingName(p));
    torch::manual_seed(5);
    ImageEncoder enc(smallOptions(p));
    enc->train();
    torch::Tensor f = enc->forward(torch::randn({4, 3, 64, 64}));
    (f * torch::randn_like(f)).sum().backward();
    for (const char* name : {"stem.weight", "stem.bias"}) {
      torch::Tensor g = enc->named_parameters()[name].grad();
      ASSERT_TRUE(g.defined()) << name;
      EXPECT_TRUE(torch::isfinite(g).all().item<bool>()) << name;
      EXPECT_GT(g.abs().max().item<double>(), 0.0) << name;
    }
  }
}

TEST(LearningImageEncoder, SpatialSoftmaxStaysInRange) {
  torch::NoGradGuard no_grad;
  torch::manual_seed(7);
  ImageEncoder enc(smallOptions(ImagePooling::kSpatialSoftmax));
  enc->eval();
  // Large inputs saturate the softmax; the expectation must stay a convex combination of cell centres.
  for (double scale : {1.0, 100.0}) {
    torch::Tensor f = enc->forward(scale * torch::randn({4, 3, 64, 64}));
    EXPECT_TRUE(torch::isfinite(f).all().item<bool>());
    EXPECT_LE(f.max().item<double>(), 1.0);
    EXPECT_GE(f.min().item<double>(), -1.0);
  }
}

// With every convolution a non-negative local average (times a gain of about 2) and BatchNorm at its defaults,
// each channel of the final map increases with the brightness around each cell: the dark background goes
// strongly negative and GELU maps it to about 0, while the bright blob grows with the gain at each layer.
// Every channel's softmax therefore peaks on the blob's cells, and the x features follow the blob from the
// left edge (about -0.75, the leftmost of the 4 cell centres) to the right edge (about +0.75). A blob at the
// centre straddles the two middle cells (centres -0.25 and +0.25) and may lean to either (the stride-2 stem
// samples the input half a pixel to the left of the cells' nominal centres), hence the bound 0.3.
// A flipped or transposed grid, or one whose order does not match the flattened map, fails this.
TEST(LearningImageEncoder, SpatialSoftmaxFollowsABrightBlob) {
  torch::NoGradGuard no_grad;
  ImageEncoder enc(smallOptions(ImagePooling::kSpatialSoftmax));
  makeBrightnessDetector(*enc, 2.0);
  enc->eval();
  // An 8x8 blob at mid-height (rows 28..35), at column `col`: [64 channels, (x, y)].
  auto keypoints = [&](int64_t row, int64_t col) { return enc->forward(blobImage(64, row, col, 8)).view({64, 2}); };
  torch::Tensor left = keypoints(28, 0), centre = keypoints(28, 28), right = keypoints(28, 56);
  EXPECT_LT(left.select(1, 0).max().item<double>(), -0.5);
  EXPECT_GT(right.select(1, 0).min().item<double>(), 0.5);
  EXPECT_LT(centre.select(1, 0).abs().max().item<double>(), 0.3);
  for (const torch::Tensor& k : {left, centre, right}) EXPECT_LT(k.select(1, 1).abs().max().item<double>(), 0.3);
  // Every channel's x moves right with the blob.
  EXPECT_TRUE((centre.select(1, 0) > left.select(1, 0)).all().item<bool>());
  EXPECT_TRUE((right.select(1, 0) > centre.select(1, 0)).all().item<bool>());
  // The same blob at the top moves y up (towards -1), not x.
  torch::Tensor top = keypoints(0, 28);
  EXPECT_LT(top.select(1, 1).max().item<double>(), -0.5);
  EXPECT_LT(top.select(1, 0).abs().max().item<double>(), 0.3);
}

TEST(LearningImageEncoder, RejectsWrongInputShapes) {
  torch::NoGradGuard no_grad;
  for (ImagePooling p : kAllPoolings) {
    SCOPED_TRACE(imagePoolingName(p));
    ImageEncoder enc(smallOptions(p));
    enc->eval();
    EXPECT_THROW(enc->forward(torch::randn({3, 64, 64})), c10::Error);        // no batch dimension
    EXPECT_THROW(enc->forward(torch::randn({2, 1, 64, 64})), c10::Error);     // channels
    EXPECT_THROW(enc->forward(torch::randn({2, 64, 64, 3})), c10::Error);     // channels last
    EXPECT_THROW(enc->forward(torch::randn({2, 3, 128, 128})), c10::Error);   // another size
    EXPECT_THROW(enc->forward(torch::randn({2, 3, 64, 128})), c10::Error);    // not square
    EXPECT_THROW(enc->forward(torch::randn({1, 2, 3, 64, 64})), c10::Error);  // 5-d
  }
}

TEST(LearningImageEncoder, RejectsInvalidOptions) {
  // Three blocks need at least a 15x15 image (stem 8x8, then 4, 2, 1).
  EXPECT_EQ(imageEncoderMapSize(ImageEncoderOptions().image_size(15)), 1);
  EXPECT_THROW(imageEncoderMapSize(ImageEncoderOptions().image_size(14)), c10::Error);
  EXPECT_THROW(ImageEncoder(ImageEncoderOptions().image_size(14)), c10::Error);
  EXPECT_THROW(imageEncoderMultiplyAdds(ImageEncoderOptions().image_size(14)), c10::Error);
  EXPECT_THROW(ImageEncoder(ImageEncoderOptions().channels({})), c10::Error);
  EXPECT_THROW(ImageEncoder(ImageEncoderOptions().channels({32, 0})), c10::Error);
  EXPECT_THROW(ImageEncoder(ImageEncoderOptions().in_channels(0)), c10::Error);
  EXPECT_THROW(ImageEncoder(ImageEncoderOptions().stem_channels(0)), c10::Error);
  EXPECT_THROW(imageEncoderFeatureDim(ImageEncoderOptions().image_size(0)), c10::Error);
}
