#include "nn/transformer_layers.h"

#include "nn/dropout.h"

namespace catf::predictor::internal {

namespace nn = torch::nn;
using torch::Tensor;

namespace {

nn::LayerNorm layer_norm(int d) { return nn::LayerNorm(nn::LayerNormOptions({d})); }

}  // namespace

EncoderLayerImpl::EncoderLayerImpl(const ModelConfig& c) : dropout_(c.dropout) {
  self_ = register_module("self", Attention(c.d_model, c.heads, c.dropout));
  ffn_ = register_module("ffn", FeedForward(c.d_model, c.ffn, c.activation, c.dropout));
  n1_ = register_module("n1", layer_norm(c.d_model));
  n2_ = register_module("n2", layer_norm(c.d_model));
}

Tensor EncoderLayerImpl::forward(const Tensor& x0, const Tensor& E) {
  Tensor x = n1_->forward(x0 + apply_dropout(self_->forward(x0, x0, {}, E), dropout_, is_training()));
  return n2_->forward(x + apply_dropout(ffn_->forward(x), dropout_, is_training()));
}

DecoderLayerImpl::DecoderLayerImpl(const ModelConfig& c) : dropout_(c.dropout) {
  self_ = register_module("self", Attention(c.d_model, c.heads, c.dropout));
  cross_ = register_module("cross", Attention(c.d_model, c.heads, c.dropout));
  ffn_ = register_module("ffn", FeedForward(c.d_model, c.ffn, c.activation, c.dropout));
  n1_ = register_module("n1", layer_norm(c.d_model));
  n2_ = register_module("n2", layer_norm(c.d_model));
  n3_ = register_module("n3", layer_norm(c.d_model));
}

Tensor DecoderLayerImpl::cross_attend(const Tensor& x, const Tensor& mk, const Tensor& mv) {
  // The K hypotheses of an agent share its memory: their queries are laid side by side along the
  // query axis, (B*K, J, D) -> (B, K*J, D), so no copy of the memory per hypothesis is made.
  const std::int64_t B = mk.size(0), BK = x.size(0), J = x.size(1), D = x.size(2);
  return cross_->attend(x.reshape({B, (BK / B) * J, D}), mk, mv, {}).view({BK, J, D});
}

Tensor DecoderLayerImpl::forward(const Tensor& x0, const Tensor& causal, const Tensor& mk, const Tensor& mv) {
  const bool t = is_training();
  Tensor x = n1_->forward(x0 + apply_dropout(self_->forward(x0, x0, causal), dropout_, t));
  x = n2_->forward(x + apply_dropout(cross_attend(x, mk, mv), dropout_, t));
  return n3_->forward(x + apply_dropout(ffn_->forward(x), dropout_, t));
}

Tensor DecoderLayerImpl::step(const Tensor& x0, Tensor& cache_k, Tensor& cache_v, std::int64_t j, const Tensor& mk,
                              const Tensor& mv) {
  const bool t = is_training();
  auto [k, v] = self_->keys_values(x0, {});  // (B*K, h, 1, d_k)
  cache_k.narrow(2, j, 1).copy_(k);
  cache_v.narrow(2, j, 1).copy_(v);
  Tensor a = self_->attend(x0, cache_k.narrow(2, 0, j + 1), cache_v.narrow(2, 0, j + 1), {});
  Tensor x = n1_->forward(x0 + apply_dropout(a, dropout_, t));
  x = n2_->forward(x + apply_dropout(cross_attend(x, mk, mv), dropout_, t));
  return n3_->forward(x + apply_dropout(ffn_->forward(x), dropout_, t));
}

}  // namespace catf::predictor::internal
