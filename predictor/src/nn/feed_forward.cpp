#include "nn/feed_forward.h"

#include "nn/dropout.h"

namespace catf::predictor::internal {

namespace nn = torch::nn;
using torch::Tensor;

FeedForwardImpl::FeedForwardImpl(int d, int hidden, const std::string& activation, double dropout)
    : activation_(activation == "relu" ? 1 : activation == "gelu" ? 2 : 0), dropout_(dropout) {
  a_ = register_module("a", nn::Linear(d, hidden));
  b_ = register_module("b", nn::Linear(hidden, d));
}

Tensor FeedForwardImpl::forward(const Tensor& x) {
  Tensor h = a_->forward(x);
  h = activation_ == 1 ? torch::relu(h) : activation_ == 2 ? torch::gelu(h) : torch::sigmoid(h);
  h = apply_dropout(h, dropout_, is_training());
  return b_->forward(h);
}

}  // namespace catf::predictor::internal
