#include "nn/attention.h"

#include <cmath>

#include "nn/dropout.h"

namespace catf::predictor::internal {

namespace nn = torch::nn;
using torch::Tensor;

AttentionImpl::AttentionImpl(int d, int heads, double dropout)
    : d_(d), heads_(heads), dk_(d / heads), dropout_(dropout) {
  q_ = register_module("q", nn::Linear(d, d));
  kv_ = register_module("kv", nn::Linear(d, 2 * d));
  o_ = register_module("o", nn::Linear(d, d));
}

std::pair<Tensor, Tensor> AttentionImpl::keys_values(const Tensor& source, const Tensor& E) {
  Tensor kv = kv_->forward(source);             // (B, L, 2D)
  if (E.defined()) kv = torch::matmul(E, kv);   // (B, p, 2D): one projection for keys and values
  const std::int64_t B = kv.size(0), L = kv.size(1);
  kv = kv.view({B, L, 2, heads_, dk_}).permute({2, 0, 3, 1, 4});  // (2, B, h, L, d_k)
  return {kv[0], kv[1]};
}

Tensor AttentionImpl::attend(const Tensor& query, const Tensor& k, const Tensor& v, const Tensor& mask) {
  const std::int64_t B = query.size(0), Lq = query.size(1);
  const Tensor q = q_->forward(query).view({B, Lq, heads_, dk_}).transpose(1, 2);  // (B, h, Lq, d_k)
  Tensor scores = torch::matmul(q, k.transpose(-2, -1)).mul_(1.0 / std::sqrt(static_cast<double>(dk_)));
  if (mask.defined()) scores = scores + mask;
  Tensor attn = torch::softmax(scores, -1);
  attn = apply_dropout(attn, dropout_, is_training());
  const Tensor out = torch::matmul(attn, v).transpose(1, 2).reshape({B, Lq, d_});
  return o_->forward(out);
}

Tensor AttentionImpl::forward(const Tensor& query, const Tensor& source, const Tensor& mask, const Tensor& E) {
  auto [k, v] = keys_values(source, E);
  return attend(query, k, v, mask);
}

}  // namespace catf::predictor::internal
