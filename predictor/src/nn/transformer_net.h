// The transformer networks: CATF, CATF_l (eq. 4's linear attention) and TF (no raster).
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <utility>
#include <vector>

#include "nn/backbone.h"
#include "nn/net.h"
#include "nn/transformer_layers.h"

namespace catf::predictor::internal {

class TransformerNetImpl : public NetImpl {
 public:
  explicit TransformerNetImpl(const ModelConfig& c);
  NetOutput forward_train(const Batch& batch) override;
  NetOutput forward_infer(const Batch& batch) override;
  NetOutput forward_hypotheses(const Batch& batch) override;

  torch::Tensor encode(const Batch& batch);  // (B, T, D)
  // Decoder tokens (B*K, J, 4): the anchor (the position the token's steps start from, /10)
  // and the mean displacement per step of the chunk before it. Returns the per-step
  // displacements (B*K, J, C, 2). Masked: output j depends on tokens 0..j only.
  torch::Tensor decode_parallel(const torch::Tensor& memory, const torch::Tensor& tokens);
  // The same, one token at a time with cached keys and values, each token made by `next` from
  // the previous outputs: what inference does, here with given tokens (for the tests).
  torch::Tensor decode_incremental(const torch::Tensor& memory, const torch::Tensor& tokens);
  torch::Tensor teacher_tokens(const Batch& batch);  // (B, J, 4) from the ground truth
  const torch::Tensor& projection() const { return E_; }  // CATF_l's (p, T), else undefined
  bool queries() const { return config_.decoder == "queries"; }
  torch::Tensor constant_velocity(const Batch& batch);  // (B, 1, H, 2), agent frame

 private:
  NetOutput forward_queries(const Batch& batch);  // the "queries" decoder, training and inference
  torch::Tensor first_displacement(const Batch& batch);  // (B, 2)
  torch::Tensor embed(const torch::Tensor& tokens, std::int64_t offset, std::int64_t batch);
  torch::Tensor tokens_from(const torch::Tensor& positions, const torch::Tensor& first_disp);  // (N, H, 2) -> (N, J, 4)
  torch::Tensor positions_from(const torch::Tensor& tokens, const torch::Tensor& deltas);      // -> (N, H, 2)
  torch::Tensor logits_from(const torch::Tensor& memory);
  // Incremental decoding's state: per decoder layer the cross-attention's keys and values of the
  // memory, and the self-attention's key and value caches for `rows` sequences of `tokens`.
  struct DecoderCache {
    std::vector<std::pair<torch::Tensor, torch::Tensor>> cross;
    std::vector<torch::Tensor> keys, values;
  };
  DecoderCache decoder_cache(const torch::Tensor& memory, std::int64_t rows, std::int64_t tokens);
  // Token j (embedded, (rows, 1, D)) through every decoder layer, filling the caches at j.
  torch::Tensor decode_step(DecoderCache& cache, torch::Tensor x, std::int64_t j);

  Backbone backbone_{nullptr};
  torch::nn::Linear in_proj_{nullptr}, tok_proj_{nullptr}, head_{nullptr}, conf1_{nullptr}, conf2_{nullptr};
  std::vector<EncoderLayer> enc_;
  std::vector<DecoderLayer> dec_;
  torch::Tensor mode_emb_, E_, pe_, causal_, chunk_index_;
};

}  // namespace catf::predictor::internal
