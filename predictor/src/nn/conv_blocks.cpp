#include "nn/conv_blocks.h"

#include <algorithm>

namespace catf::predictor::internal {

namespace nn = torch::nn;
using torch::Tensor;

namespace {

Tensor activate(const Tensor& x, Act a) {
  switch (a) {
    case Act::Relu: return torch::relu(x);
    case Act::Hswish: return torch::hardswish(x);
    case Act::None: break;
  }
  return x;
}

std::int64_t make_divisible(std::int64_t v, std::int64_t d = 8) { return std::max(d, (v + d / 2) / d * d); }

}  // namespace

ConvBnImpl::ConvBnImpl(std::int64_t in, std::int64_t out, std::int64_t k, std::int64_t stride, std::int64_t groups,
                       Act act)
    : act_(act) {
  conv_ = register_module("conv", nn::Conv2d(nn::Conv2dOptions(in, out, k).stride(stride).padding(k / 2).groups(groups).bias(false)));
  bn_ = register_module("bn", nn::BatchNorm2d(out));
}

Tensor ConvBnImpl::forward(const Tensor& x) { return activate(bn_->forward(conv_->forward(x)), act_); }

SqueezeExciteImpl::SqueezeExciteImpl(std::int64_t c) {
  const std::int64_t s = make_divisible(c / 4);
  a_ = register_module("a", nn::Conv2d(nn::Conv2dOptions(c, s, 1)));
  b_ = register_module("b", nn::Conv2d(nn::Conv2dOptions(s, c, 1)));
}

Tensor SqueezeExciteImpl::forward(const Tensor& x) {
  Tensor s = x.mean({2, 3}, true);
  s = torch::hardsigmoid(b_->forward(torch::relu(a_->forward(s))));
  return x * s;
}

InvertedResidualImpl::InvertedResidualImpl(std::int64_t in, std::int64_t k, std::int64_t exp, std::int64_t out, bool se,
                                           Act act, std::int64_t stride)
    : residual_(stride == 1 && in == out) {
  body_ = register_module("body", nn::Sequential());
  if (exp != in) body_->push_back(ConvBn(in, exp, 1, 1, 1, act));
  body_->push_back(ConvBn(exp, exp, k, stride, exp, act));
  if (se) body_->push_back(SqueezeExcite(exp));
  body_->push_back(ConvBn(exp, out, 1, 1, 1, Act::None));
}

Tensor InvertedResidualImpl::forward(const Tensor& x) {
  Tensor y = body_->forward(x);
  return residual_ ? x + y : y;
}

BasicBlockImpl::BasicBlockImpl(std::int64_t in, std::int64_t out, std::int64_t stride) {
  a_ = register_module("a", ConvBn(in, out, 3, stride, 1, Act::Relu));
  b_ = register_module("b", ConvBn(out, out, 3, 1, 1, Act::None));
  if (stride != 1 || in != out) short_ = register_module("short", ConvBn(in, out, 1, stride, 1, Act::None));
}

Tensor BasicBlockImpl::forward(const Tensor& x) {
  const Tensor s = short_ ? short_->forward(x) : x;
  return torch::relu(b_->forward(a_->forward(x)) + s);
}

BottleneckImpl::BottleneckImpl(std::int64_t in, std::int64_t mid, std::int64_t stride) {
  a_ = register_module("a", ConvBn(in, mid, 1, 1, 1, Act::Relu));
  b_ = register_module("b", ConvBn(mid, mid, 3, stride, 1, Act::Relu));
  c_ = register_module("c", ConvBn(mid, 4 * mid, 1, 1, 1, Act::None));
  if (stride != 1 || in != 4 * mid) short_ = register_module("short", ConvBn(in, 4 * mid, 1, stride, 1, Act::None));
}

Tensor BottleneckImpl::forward(const Tensor& x) {
  const Tensor s = short_ ? short_->forward(x) : x;
  return torch::relu(c_->forward(b_->forward(a_->forward(x))) + s);
}

}  // namespace catf::predictor::internal
