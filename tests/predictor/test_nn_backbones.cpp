// The CNN backbones (nn/backbone.h): ResNet-50 as torchvision's, the raster CNN's presets.
#include <gtest/gtest.h>

#include "catf/predictor/config.h"
#include "nn/backbone.h"

namespace cp = catf::predictor;
namespace ci = catf::predictor::internal;
using torch::Tensor;

TEST(PredictorNetworks, ResNet50IsTheL5kitBaselinesBackbone) {
  // He et al.'s ResNet-50 without its classifier: torchvision's 25,557,032 parameters less the
  // 2048 x 1000 + 1000 of the fully connected layer; 2048 features.
  ci::Backbone b("resnet50");
  std::int64_t n = 0;
  for (const Tensor& p : b->parameters()) n += p.numel();
  EXPECT_EQ(n, 23508032);
  EXPECT_EQ(b->features(), 2048);
  b->eval();
  torch::NoGradGuard no_grad;
  EXPECT_EQ(b->forward(torch::zeros({2, 3, 64, 64})).sizes(), (std::vector<std::int64_t>{2, 2048}));
  // `--kind resnet50` is the raster CNN; the paper preset's backbone is ResNet-50.
  EXPECT_EQ(cp::parse_kind("resnet50"), cp::ModelKind::RasterCnn);
  EXPECT_EQ(cp::make_config(cp::ModelKind::RasterCnn, "paper").backbone, "resnet50");
  EXPECT_EQ(cp::make_config(cp::ModelKind::RasterCnn, "cpu").backbone, "resnet_tiny");
}
