// Multi-head attention, with CATF_l's projection of keys and values along the sequence (eq. 4).
#pragma once

#include <torch/torch.h>

#include <utility>

namespace catf::predictor::internal {

class AttentionImpl : public torch::nn::Module {
 public:
  AttentionImpl(int d, int heads, double dropout);
  // Keys and values of `source` (B, L, D) as (B, h, L', d_k); with a projection E (p, L) they
  // are E K and E V (L' = p), eq. 4.
  std::pair<torch::Tensor, torch::Tensor> keys_values(const torch::Tensor& source, const torch::Tensor& E);
  // query (B, Lq, D) against keys and values (B, h, L', d_k); mask (Lq, L') additive or undefined.
  torch::Tensor attend(const torch::Tensor& query, const torch::Tensor& k, const torch::Tensor& v,
                       const torch::Tensor& mask);
  torch::Tensor forward(const torch::Tensor& query, const torch::Tensor& source, const torch::Tensor& mask,
                        const torch::Tensor& E = {});

 private:
  int d_, heads_, dk_;
  double dropout_;
  torch::nn::Linear q_{nullptr}, kv_{nullptr}, o_{nullptr};
};
TORCH_MODULE(Attention);

}  // namespace catf::predictor::internal
