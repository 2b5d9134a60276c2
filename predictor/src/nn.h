// The networks (libtorch; internal: never installed, included by the torch translation units and
// the tests only). Every kind maps a Batch to K trajectories in the agent frame and K logits.
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "catf/predictor/config.h"
#include "catf/predictor/features.h"

namespace catf::predictor::internal {

struct Batch {
  torch::Tensor history;       // (B, T, 7) float, agent frame, physical units
  torch::Tensor neighbours;    // (B, T, 7) float, the neighbours' summed states (features.h), or undefined
  torch::Tensor raster;        // (B, 3, S, S) float in [0, 1], or undefined
  torch::Tensor future;        // (B, H, 2) float, or undefined
  torch::Tensor future_avail;  // (B, H) float 0/1, or undefined
  torch::Tensor pose;          // (B, 3) float: x, y, heading (map frame), or undefined
  std::vector<std::uint16_t> map_id;
  std::vector<std::uint8_t> off_road;  // Features::off_road of each row (0 where unknown)
  std::int64_t size() const { return history.size(0); }
};

// Copies rows of Features into reused buffers and wraps them as a Batch (no allocation once the
// buffers have grown to the largest batch).
class BatchBuilder {
 public:
  Batch build(const Features& f, const std::size_t* rows, std::size_t n, bool with_future);
  // Training augmentation: in about `fraction` of the rows, the oldest 1..history states are
  // blanked (zeros, observed 0), as for an agent seen for a shorter time, and their neighbours
  // with them; drawn from `seed`.
  void cut_histories(double fraction, std::uint64_t seed, std::int64_t rows);
  // Training augmentation: in about `fraction` of the rows' rasters, everything outside a random
  // rectangle around the agent (4-60 m half-sides, any orientation: as a small map's extent
  // looks) is painted kUnmappedColour, agents excepted, so that a model learns that the map's
  // end is not the road's. Drawn from `seed`; `resolution` in metres per pixel.
  void crop_maps(double fraction, std::uint64_t seed, std::int64_t rows, double resolution);

 private:
  std::vector<float> history_, neighbours_, future_, avail_, pose_;
  torch::Tensor raster_u8_, raster_f_;
};

struct NetOutput {
  torch::Tensor traj;    // (B, K, H, 2), metres, agent frame
  torch::Tensor logits;  // (B, K); softmax gives the confidences
};

class NetImpl : public torch::nn::Module {
 public:
  explicit NetImpl(const ModelConfig& config);
  virtual NetOutput forward_train(const Batch& batch) = 0;  // teacher forcing where it applies
  virtual NetOutput forward_infer(const Batch& batch) = 0;  // autoregressive where it applies
  // Every hypothesis before the K outputs are chosen (inference): what an ensemble pools.
  virtual NetOutput forward_hypotheses(const Batch& batch) { return forward_infer(batch); }
  const ModelConfig& config() const { return config_; }
  // Calibration after training (ModelConfig::rank_confidences); validated like the rest.
  void set_rank_confidences(const std::vector<double>& q);
  std::size_t parameter_count() const;

  torch::Tensor log_sigma;  // (2): eq. 9's log sigma_1 (L_c) and log sigma_2 (L_o)

 protected:
  ModelConfig config_;
  torch::Tensor state_scale_;  // (7): scales the state into units of about 1
};

std::shared_ptr<NetImpl> make_net(const ModelConfig& config);

// ---- pieces, exposed for the tests ----

// The K outputs of M > K hypotheses: by confidence, greedily, each chosen one absorbing the
// confidence of the later ones whose end point lies within `radius` of its own; when fewer than
// K lie apart, the most confident absorbed ones fill the rest with their own confidence.
// Returns (B, K, H, 2) and log-confidences (B, K) that sum to 1 per agent.
NetOutput select_modes(const NetOutput& all, std::int64_t k, double radius);

// Inverted dropout (training only) with masks from a per-thread stream; seed_dropout sets the
// calling thread's stream, so a run that seeds it the same way repeats exactly.
torch::Tensor apply_dropout(const torch::Tensor& x, double p, bool training);
void seed_dropout(std::uint64_t seed);

torch::Tensor sinusoid_encoding(std::int64_t length, std::int64_t d);  // eq. 1, (length, d)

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

class FeedForwardImpl : public torch::nn::Module {
 public:
  FeedForwardImpl(int d, int hidden, const std::string& activation, double dropout);
  torch::Tensor forward(const torch::Tensor& x);

 private:
  torch::nn::Linear a_{nullptr}, b_{nullptr};
  int activation_;
  double dropout_;
};
TORCH_MODULE(FeedForward);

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

// The CNN backbones: a raster (B, 3, S, S) -> a feature (B, F) after global average pooling.
class BackboneImpl : public torch::nn::Module {
 public:
  explicit BackboneImpl(const std::string& layout);
  torch::Tensor forward(const torch::Tensor& x);
  std::int64_t features() const { return features_; }

 private:
  torch::nn::Sequential body_{nullptr};
  std::int64_t features_ = 0;
};
TORCH_MODULE(Backbone);

// CATF, CATF_l and TF.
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

class MtpNetImpl : public NetImpl {
 public:
  explicit MtpNetImpl(const ModelConfig& c);
  NetOutput forward_train(const Batch& batch) override { return forward_infer(batch); }
  NetOutput forward_infer(const Batch& batch) override;

 private:
  Backbone backbone_{nullptr};
  torch::nn::Linear fc1_{nullptr}, fc2_{nullptr};
};

class RasterCnnNetImpl : public NetImpl {
 public:
  explicit RasterCnnNetImpl(const ModelConfig& c);
  NetOutput forward_train(const Batch& batch) override { return forward_infer(batch); }
  NetOutput forward_infer(const Batch& batch) override;

 private:
  Backbone backbone_{nullptr};
  torch::nn::Linear fc_{nullptr};
};

// Trajectron (Ivanovic & Pavone 2019), its CVAE with a discrete latent z of `modes` values:
// x = an LSTM over the history and an edge LSTM over the history with the neighbours' mean
// relative state and count at each step; p(z|x) from x; in training q(z|x,y) from x and a
// bidirectional LSTM over the true future. A GRU decodes each z into per-step Gaussian
// displacements (each step's mean is the previous one plus a change, so a zero change is
// constant velocity), summed into positions whose variances add. Training maximises the ELBO
// with z summed out exactly (there are only `modes` values); inference decodes every z's mean
// trajectory, its confidence p(z|x).
class TrajectronNetImpl : public NetImpl {
 public:
  explicit TrajectronNetImpl(const ModelConfig& c);
  NetOutput forward_train(const Batch& batch) override { return forward_infer(batch); }
  NetOutput forward_infer(const Batch& batch) override;
  // Per agent (B): -ELBO = -sum_z q(z|x,y) log p(y|x,z) + KL(q(z|x,y) || p(z|x)), less
  // information_weight x the batch's I(x; z) under p (Trajectron++'s term against collapse).
  torch::Tensor elbo_loss(const Batch& batch);

 private:
  torch::Tensor encode(const Batch& batch);  // x (B, 2D)
  struct Decoded {
    torch::Tensor mean, var;  // (B, Z, H, 2): positions, agent frame, and their variances
  };
  Decoded decode(const Batch& batch, const torch::Tensor& x);

  torch::nn::LSTM history_{nullptr}, edge_{nullptr}, future_{nullptr};
  torch::nn::Linear prior_{nullptr}, posterior_{nullptr}, init_{nullptr}, out_{nullptr};
  torch::nn::GRUCell gru_{nullptr};
};

// ModelConfig::ensemble members of one configuration; inference pools their hypotheses (each
// member's confidences divided by their number) and chooses K of them by coverage.
class EnsembleNetImpl : public NetImpl {
 public:
  explicit EnsembleNetImpl(const ModelConfig& c);
  NetOutput forward_train(const Batch& batch) override;  // throws: members are trained alone
  NetOutput forward_infer(const Batch& batch) override;
  NetOutput forward_hypotheses(const Batch& batch) override;
  NetImpl& member(std::size_t i) { return *members_.at(i); }

 private:
  std::vector<std::shared_ptr<NetImpl>> members_;
};

// Torch archives of a module or optimiser, as bytes.
std::string save_module(torch::nn::Module& module);
void load_module(torch::nn::Module& module, const std::string& bytes, const std::string& name);

}  // namespace catf::predictor::internal

namespace catf::predictor::internal {

// Runs the network in inference mode (eval, no autograd) over every agent of `f`, in batches:
// xy (count x K x H x 2, agent frame) and conf (count x K, softmax of the logits). With more
// than one libtorch thread and builder, and at least 128 agents, the agents are split between
// up to min(threads, builders) threads (64 agents or more each) that each run batches on one
// intra-op thread, as the training copies do: these small tensors keep a core busy better than
// intra-op threads do. libtorch's thread count is 1 meanwhile, for the whole process.
void run_network(NetImpl& net, std::vector<BatchBuilder>& builders, const Features& f, std::size_t batch,
                 std::vector<float>& xy, std::vector<float>& conf, const std::vector<std::size_t>* rows = nullptr);

}  // namespace catf::predictor::internal
