// The transformer's encoder and decoder layers (post-norm residual attention and feed-forward blocks).
#pragma once

#include <torch/torch.h>

#include <cstdint>

#include "catf/predictor/config.h"
#include "nn/attention.h"
#include "nn/feed_forward.h"

namespace catf::predictor::internal {

class EncoderLayerImpl : public torch::nn::Module {
 public:
  EncoderLayerImpl(const ModelConfig& c);
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& E);

 private:
  Attention self_{nullptr};
  FeedForward ffn_{nullptr};
  torch::nn::LayerNorm n1_{nullptr}, n2_{nullptr};
  double dropout_;
};
TORCH_MODULE(EncoderLayer);

class DecoderLayerImpl : public torch::nn::Module {
 public:
  DecoderLayerImpl(const ModelConfig& c);
  // x (B*K, J, D) with a causal mask (J, J); memory keys/values (B, h, L', d_k).
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& causal, const torch::Tensor& mk,
                        const torch::Tensor& mv);
  // One new token x (B*K, 1, D) at position j: its keys and values go into the caches
  // (B*K, h, J, d_k) at j, and it attends to positions 0..j.
  torch::Tensor step(const torch::Tensor& x, torch::Tensor& cache_k, torch::Tensor& cache_v, std::int64_t j,
                     const torch::Tensor& mk, const torch::Tensor& mv);
  Attention cross() { return cross_; }

 private:
  torch::Tensor cross_attend(const torch::Tensor& x, const torch::Tensor& mk, const torch::Tensor& mv);
  Attention self_{nullptr}, cross_{nullptr};
  FeedForward ffn_{nullptr};
  torch::nn::LayerNorm n1_{nullptr}, n2_{nullptr}, n3_{nullptr};
  double dropout_;
};
TORCH_MODULE(DecoderLayer);

}  // namespace catf::predictor::internal
