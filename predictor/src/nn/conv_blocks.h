// The backbones' blocks: conv + batch norm, squeeze-excite, inverted residual, ResNet's basic and bottleneck.
#pragma once

#include <torch/torch.h>

#include <cstdint>

namespace catf::predictor::internal {

enum class Act { None, Relu, Hswish };

// A k x k convolution (no bias, padding k / 2), batch normalisation, then the activation.
class ConvBnImpl : public torch::nn::Module {
 public:
  ConvBnImpl(std::int64_t in, std::int64_t out, std::int64_t k, std::int64_t stride, std::int64_t groups, Act act);
  torch::Tensor forward(const torch::Tensor& x);

 private:
  torch::nn::Conv2d conv_{nullptr};
  torch::nn::BatchNorm2d bn_{nullptr};
  Act act_;
};
TORCH_MODULE(ConvBn);

class SqueezeExciteImpl : public torch::nn::Module {
 public:
  explicit SqueezeExciteImpl(std::int64_t c);
  torch::Tensor forward(const torch::Tensor& x);

 private:
  torch::nn::Conv2d a_{nullptr}, b_{nullptr};
};
TORCH_MODULE(SqueezeExcite);

// MobileNetV3's bottleneck: 1x1 expansion, depthwise k x k, optional squeeze-excite, 1x1 projection.
class InvertedResidualImpl : public torch::nn::Module {
 public:
  InvertedResidualImpl(std::int64_t in, std::int64_t k, std::int64_t exp, std::int64_t out, bool se, Act act,
                       std::int64_t stride);
  torch::Tensor forward(const torch::Tensor& x);

 private:
  torch::nn::Sequential body_{nullptr};
  bool residual_;
};
TORCH_MODULE(InvertedResidual);

// ResNet's basic block.
class BasicBlockImpl : public torch::nn::Module {
 public:
  BasicBlockImpl(std::int64_t in, std::int64_t out, std::int64_t stride);
  torch::Tensor forward(const torch::Tensor& x);

 private:
  ConvBn a_{nullptr}, b_{nullptr}, short_{nullptr};
};
TORCH_MODULE(BasicBlock);

// ResNet's bottleneck block (ResNet-50): 1x1 to `mid`, 3x3 (strided), 1x1 to 4 x mid.
class BottleneckImpl : public torch::nn::Module {
 public:
  BottleneckImpl(std::int64_t in, std::int64_t mid, std::int64_t stride);
  torch::Tensor forward(const torch::Tensor& x);

 private:
  ConvBn a_{nullptr}, b_{nullptr}, c_{nullptr}, short_{nullptr};
};
TORCH_MODULE(Bottleneck);

}  // namespace catf::predictor::internal
