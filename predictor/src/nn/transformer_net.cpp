#include "nn/transformer_net.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "catf/predictor/error.h"
#include "coverage.h"
#include "nn/dropout.h"
#include "nn/mode_selection.h"
#include "nn/sinusoid_encoding.h"

namespace catf::predictor::internal {

namespace nn = torch::nn;
using torch::Tensor;

TransformerNetImpl::TransformerNetImpl(const ModelConfig& c) : NetImpl(c) {
  const std::int64_t T = c.tokens(), D = c.d_model, K = c.modes, J = c.decoder_tokens(), C = c.decoder_chunk;
  std::int64_t in = kStateSize;
  if (c.kind != ModelKind::Tf) {
    backbone_ = register_module("backbone", Backbone(c.backbone));
    in += backbone_->features();
  }
  in_proj_ = register_module("in_proj", nn::Linear(in, D));
  for (int l = 0; l < c.layers; ++l) enc_.push_back(register_module("enc" + std::to_string(l), EncoderLayer(c)));
  for (int l = 0; l < c.layers; ++l) dec_.push_back(register_module("dec" + std::to_string(l), DecoderLayer(c)));
  if (queries()) {
    // Each mode query's decoded state gives its trajectory (H x 2 offsets from the constant
    // velocity extrapolation, zero at the start: the untrained model is constant velocity) and
    // its logit.
    head_ = register_module("head", nn::Linear(D, 2 * c.future));
    {
      torch::NoGradGuard no_grad;
      head_->weight.mul_(0.1);
      head_->bias.zero_();
    }
    conf1_ = register_module("conf1", nn::Linear(D, D));
    conf2_ = register_module("conf2", nn::Linear(D, 1));
  } else {
    tok_proj_ = register_module("tok_proj", nn::Linear(4, D));
    head_ = register_module("head", nn::Linear(D, 2 * C));
    conf1_ = register_module("conf1", nn::Linear(D, D));
    conf2_ = register_module("conf2", nn::Linear(D, K));
  }
  const std::int64_t queries_n = queries() && c.decoder_modes > 0 ? c.decoder_modes : K;
  mode_emb_ = register_parameter("mode_emb", torch::randn({queries_n, D}) * 0.5);
  if (c.kind == ModelKind::CatfLinear) {
    // One projection E (p x T), shared by every layer, head, key and value (Linformer's
    // "layerwise sharing"); Xavier-normal initialised.
    E_ = register_parameter("E", torch::randn({c.linear_p, T}) * std::sqrt(2.0 / static_cast<double>(c.linear_p + T)));
  }
  pe_ = register_buffer("pe", sinusoid_encoding(std::max(T, J), D));
  causal_ = register_buffer("causal", torch::full({J, J}, -std::numeric_limits<float>::infinity()).triu(1));
  chunk_index_ = register_buffer("chunk_index", torch::arange(0, J * C, C, torch::kLong));
}

Tensor TransformerNetImpl::encode(const Batch& b) {
  const std::int64_t B = b.size(), T = config_.tokens();
  if (b.history.size(1) != T) throw PredictorError("batch history length differs from the model's");
  Tensor x = b.history * state_scale_;
  if (backbone_) {
    if (!b.raster.defined()) throw PredictorError("this model needs rasters");
    const Tensor f = backbone_->forward(b.raster);  // (B, F)
    x = torch::cat({x, f.unsqueeze(1).expand({B, T, f.size(1)})}, 2);
  }
  x = in_proj_->forward(x) + pe_.narrow(0, 0, T);
  x = apply_dropout(x, config_.dropout, is_training());
  for (EncoderLayer& layer : enc_) x = layer->forward(x, E_);
  return x;
}

Tensor TransformerNetImpl::first_displacement(const Batch& b) {
  const std::int64_t T = b.history.size(1);
  if (T < 2) return torch::zeros({b.size(), 2});
  const Tensor last = b.history.select(1, T - 1), prev = b.history.select(1, T - 2);
  return (last.narrow(1, 0, 2) - prev.narrow(1, 0, 2)) * prev.narrow(1, 6, 1);
}

Tensor TransformerNetImpl::tokens_from(const Tensor& positions, const Tensor& first_disp) {
  // Anchors: the origin, then the position at the end of each chunk before the token.
  const std::int64_t N = positions.size(0), C = config_.decoder_chunk;
  const Tensor ext = torch::cat({torch::zeros({N, 1, 2}), positions}, 1);  // (N, H + 1, 2)
  const Tensor anchors = ext.index_select(1, chunk_index_);                // (N, J, 2)
  Tensor disp = first_disp.unsqueeze(1);
  if (anchors.size(1) > 1) {
    const std::int64_t J = anchors.size(1);
    const Tensor d = (anchors.narrow(1, 1, J - 1) - anchors.narrow(1, 0, J - 1)) / static_cast<double>(C);
    disp = torch::cat({disp, d}, 1);
  }
  return torch::cat({anchors * 0.1, disp}, 2);  // (N, J, 4)
}

Tensor TransformerNetImpl::teacher_tokens(const Batch& b) {
  if (!b.future.defined()) throw PredictorError("teacher forcing needs the future");
  return tokens_from(b.future, first_displacement(b));
}

Tensor TransformerNetImpl::embed(const Tensor& tokens, std::int64_t offset, std::int64_t batch) {
  const std::int64_t L = tokens.size(1);
  Tensor x = tok_proj_->forward(tokens) + mode_emb_.repeat({batch, 1}).unsqueeze(1) + pe_.narrow(0, offset, L);
  return apply_dropout(x, config_.dropout, is_training());
}

Tensor TransformerNetImpl::decode_parallel(const Tensor& memory, const Tensor& tokens) {
  const std::int64_t B = memory.size(0), J = tokens.size(1), C = config_.decoder_chunk;
  Tensor x = embed(tokens, 0, B);
  const Tensor mask = causal_.narrow(0, 0, J).narrow(1, 0, J);
  for (DecoderLayer& layer : dec_) {
    auto [mk, mv] = layer->cross()->keys_values(memory, E_);
    x = layer->forward(x, mask, mk, mv);
  }
  return head_->forward(x).view({tokens.size(0), J, C, 2});
}

TransformerNetImpl::DecoderCache TransformerNetImpl::decoder_cache(const Tensor& memory, std::int64_t rows,
                                                                  std::int64_t tokens) {
  const std::int64_t h = config_.heads, dk = config_.d_model / config_.heads;
  DecoderCache cache;
  for (DecoderLayer& layer : dec_) {
    cache.cross.push_back(layer->cross()->keys_values(memory, E_));
    cache.keys.push_back(torch::empty({rows, h, tokens, dk}));
    cache.values.push_back(torch::empty({rows, h, tokens, dk}));
  }
  return cache;
}

Tensor TransformerNetImpl::decode_step(DecoderCache& cache, Tensor x, std::int64_t j) {
  for (std::size_t l = 0; l < dec_.size(); ++l)
    x = dec_[l]->step(x, cache.keys[l], cache.values[l], j, cache.cross[l].first, cache.cross[l].second);
  return x;
}

Tensor TransformerNetImpl::decode_incremental(const Tensor& memory, const Tensor& tokens) {
  const std::int64_t B = memory.size(0), BK = tokens.size(0), J = tokens.size(1), C = config_.decoder_chunk;
  DecoderCache cache = decoder_cache(memory, BK, J);
  std::vector<Tensor> out;
  for (std::int64_t j = 0; j < J; ++j)
    out.push_back(head_->forward(decode_step(cache, embed(tokens.narrow(1, j, 1), j, B), j)).view({BK, 1, C, 2}));
  return torch::cat(out, 1);
}

Tensor TransformerNetImpl::positions_from(const Tensor& tokens, const Tensor& deltas) {
  // Each token's steps start at its anchor: p = anchor + cumulative displacement.
  const std::int64_t N = tokens.size(0), J = tokens.size(1), C = deltas.size(2);
  const Tensor anchors = tokens.narrow(2, 0, 2) * 10.0;  // (N, J, 2)
  const Tensor p = anchors.unsqueeze(2) + deltas.cumsum(2);  // (N, J, C, 2)
  return p.reshape({N, J * C, 2}).narrow(1, 0, config_.future);
}

Tensor TransformerNetImpl::logits_from(const Tensor& memory) {
  return conf2_->forward(torch::relu(conf1_->forward(memory.mean(1))));
}

Tensor TransformerNetImpl::constant_velocity(const Batch& b) {
  // The velocity at t (agent frame, m/s) carried on: (B, 1, H, 2).
  const std::int64_t B = b.size(), T = b.history.size(1), H = config_.future;
  const Tensor v = b.history.select(1, T - 1).narrow(1, 2, 2);                           // (B, 2)
  const Tensor t = torch::arange(1, H + 1, torch::kFloat32).mul_(config_.dt).view({1, H, 1});  // (1, H, 1)
  return (v.view({B, 1, 2}) * t).view({B, 1, H, 2});
}

NetOutput TransformerNetImpl::forward_queries(const Batch& b) {
  const std::int64_t B = b.size(), K = mode_emb_.size(0), T = config_.tokens(), H = config_.future;
  const Tensor memory = encode(b);
  // Queries: the mode embeddings plus the encoding of the present state, decoded together.
  Tensor x = mode_emb_.unsqueeze(0) + memory.select(1, T - 1).unsqueeze(1);  // (B, K, D)
  x = apply_dropout(x, config_.dropout, is_training());
  for (DecoderLayer& layer : dec_) {
    auto [mk, mv] = layer->cross()->keys_values(memory, E_);
    x = layer->forward(x, {}, mk, mv);
  }
  const Tensor offsets = head_->forward(x).view({B, K, H, 2});
  const Tensor logits = conf2_->forward(torch::relu(conf1_->forward(x))).view({B, K});
  return NetOutput{constant_velocity(b) + offsets, logits};
}

NetOutput TransformerNetImpl::forward_train(const Batch& b) {
  if (queries()) return forward_queries(b);
  const std::int64_t B = b.size(), K = config_.modes, H = config_.future;
  const Tensor memory = encode(b);
  Tensor tokens = teacher_tokens(b).repeat_interleave(K, 0);  // (B*K, J, 4): teacher forcing
  if (config_.decoder_passes > 1) {
    // Parallel scheduled sampling: the teacher-forced pass and each further pass but the last run
    // without gradient; each later pass reads the hypotheses of the one before, so the trained
    // pass sees its own kind of errors in its inputs, as autoregressive inference does.
    const Tensor first = first_displacement(b).repeat_interleave(K, 0);
    torch::NoGradGuard no_grad;
    for (int pass = 1; pass < config_.decoder_passes; ++pass)
      tokens = tokens_from(positions_from(tokens, decode_parallel(memory, tokens)), first);
  }
  const Tensor pos = positions_from(tokens, decode_parallel(memory, tokens));
  return NetOutput{pos.view({B, K, H, 2}), logits_from(memory)};
}

NetOutput TransformerNetImpl::forward_hypotheses(const Batch& b) {
  return queries() ? forward_queries(b) : forward_infer(b);
}

NetOutput TransformerNetImpl::forward_infer(const Batch& b) {
  if (queries()) {
    const NetOutput all = forward_queries(b);
    if (config_.mode_selection == "coverage")
      return select_modes_by_coverage(all, config_.modes, coverage_options(b, config_));
    if (mode_emb_.size(0) == config_.modes) return all;
    return select_modes(all, config_.modes, config_.merge_radius);
  }
  const std::int64_t B = b.size(), K = config_.modes, H = config_.future, BK = B * K;
  const std::int64_t J = config_.decoder_tokens(), C = config_.decoder_chunk;
  const Tensor memory = encode(b);
  DecoderCache cache = decoder_cache(memory, BK, J);
  Tensor anchor = torch::zeros({BK, 2});
  Tensor disp = first_displacement(b).repeat_interleave(K, 0);
  Tensor out = torch::empty({BK, J * C, 2});
  for (std::int64_t j = 0; j < J; ++j) {
    const Tensor token = torch::cat({anchor * 0.1, disp}, 1).unsqueeze(1);  // (BK, 1, 4)
    const Tensor x = decode_step(cache, embed(token, j, B), j);
    const Tensor p = anchor.unsqueeze(1) + head_->forward(x).view({BK, C, 2}).cumsum(1);  // (BK, C, 2)
    out.narrow(1, j * C, C).copy_(p);
    const Tensor next = p.select(1, C - 1);
    disp = (next - anchor) / static_cast<double>(C);
    anchor = next;
  }
  return NetOutput{out.narrow(1, 0, H).reshape({B, K, H, 2}), logits_from(memory)};
}

}  // namespace catf::predictor::internal
