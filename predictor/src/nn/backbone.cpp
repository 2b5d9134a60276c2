#include "nn/backbone.h"

#include <vector>

#include "catf/predictor/error.h"
#include "nn/conv_blocks.h"

namespace catf::predictor::internal {

namespace nn = torch::nn;
using torch::Tensor;

namespace {

// Each layout's layers appended to `body`; returns the number of features it ends with.

// Four strided convolutions with ReLU, no normalisation: 64 x 64 -> 4 x 4 x 96. Plain dense
// convolutions run well in oneDNN on a CPU, where depthwise ones and batch normalisation
// (forward and backward) cost more than their arithmetic suggests.
std::int64_t conv_tiny(nn::Sequential& body) {
  const std::int64_t widths[] = {24, 48, 64, 96};
  std::int64_t c = 3;
  for (int s = 0; s < 4; ++s) {
    const std::int64_t k = s == 0 ? 5 : 3;
    body->push_back(nn::Conv2d(nn::Conv2dOptions(c, widths[s], k).stride(2).padding(k / 2)));
    body->push_back(nn::ReLU());
    c = widths[s];
  }
  return c;
}

struct Bneck {
  std::int64_t k, exp, out;
  bool se;
  Act act;
  std::int64_t stride;
};

// MobileNetV3-Small (Howard et al. 2019, table 2) and a shorter variant for 64 x 64 rasters.
std::int64_t mobilenet_v3(nn::Sequential& body, bool small) {
  const std::vector<Bneck> blocks =
      small ? std::vector<Bneck>{{3, 16, 16, true, Act::Relu, 2},    {3, 72, 24, false, Act::Relu, 2},
                                 {3, 88, 24, false, Act::Relu, 1},   {5, 96, 40, true, Act::Hswish, 2},
                                 {5, 240, 40, true, Act::Hswish, 1}, {5, 240, 40, true, Act::Hswish, 1},
                                 {5, 120, 48, true, Act::Hswish, 1}, {5, 144, 48, true, Act::Hswish, 1},
                                 {5, 288, 96, true, Act::Hswish, 2}, {5, 576, 96, true, Act::Hswish, 1},
                                 {5, 576, 96, true, Act::Hswish, 1}}
            : std::vector<Bneck>{{3, 32, 16, true, Act::Relu, 2},
                                 {3, 64, 24, false, Act::Relu, 2},
                                 {3, 72, 24, false, Act::Relu, 1},
                                 {5, 96, 40, true, Act::Hswish, 2},
                                 {5, 160, 40, true, Act::Hswish, 1}};
  body->push_back(ConvBn(3, 16, 3, 2, 1, Act::Hswish));
  std::int64_t c = 16;
  for (const Bneck& b : blocks) {
    body->push_back(InvertedResidual(c, b.k, b.exp, b.out, b.se, b.act, b.stride));
    c = b.out;
  }
  const std::int64_t features = small ? 576 : 96;
  body->push_back(ConvBn(c, features, 1, 1, 1, Act::Hswish));
  return features;
}

// ResNet-18 (He et al. 2016) and a narrower, shallower variant of its basic blocks.
std::int64_t resnet_basic(nn::Sequential& body, bool big) {
  if (big) {
    body->push_back(ConvBn(3, 64, 7, 2, 1, Act::Relu));
    body->push_back(nn::MaxPool2d(nn::MaxPool2dOptions(3).stride(2).padding(1)));
  } else {
    body->push_back(ConvBn(3, 32, 3, 2, 1, Act::Relu));
  }
  const std::vector<std::int64_t> widths = big ? std::vector<std::int64_t>{64, 128, 256, 512}
                                               : std::vector<std::int64_t>{32, 64, 128, 128};
  std::int64_t c = big ? 64 : 32;
  for (std::size_t s = 0; s < widths.size(); ++s)
    for (int b = 0; b < (big ? 2 : 1); ++b) {
      body->push_back(BasicBlock(c, widths[s], (s > 0 && b == 0) ? 2 : 1));
      c = widths[s];
    }
  return c;
}

// He et al. 2016, table 1: stages of 3, 4, 6 and 3 bottlenecks; 2048 features.
std::int64_t resnet50(nn::Sequential& body) {
  body->push_back(ConvBn(3, 64, 7, 2, 1, Act::Relu));
  body->push_back(nn::MaxPool2d(nn::MaxPool2dOptions(3).stride(2).padding(1)));
  const std::int64_t depth[] = {3, 4, 6, 3}, mid[] = {64, 128, 256, 512};
  std::int64_t c = 64;
  for (int s = 0; s < 4; ++s)
    for (std::int64_t b = 0; b < depth[s]; ++b) {
      body->push_back(Bottleneck(c, mid[s], (s > 0 && b == 0) ? 2 : 1));
      c = 4 * mid[s];
    }
  return c;
}

}  // namespace

BackboneImpl::BackboneImpl(const std::string& layout) {
  body_ = register_module("body", nn::Sequential());
  if (layout == "conv_tiny")
    features_ = conv_tiny(body_);
  else if (layout == "mnv3_tiny" || layout == "mnv3_small")
    features_ = mobilenet_v3(body_, layout == "mnv3_small");
  else if (layout == "resnet_tiny" || layout == "resnet18")
    features_ = resnet_basic(body_, layout == "resnet18");
  else if (layout == "resnet50")
    features_ = resnet50(body_);
  else
    throw PredictorError("unknown backbone '" + layout + "'");
}

Tensor BackboneImpl::forward(const Tensor& x) { return body_->forward(x).mean({2, 3}); }

}  // namespace catf::predictor::internal
