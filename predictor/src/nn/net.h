// The network interface (Batch -> NetOutput: K trajectories and logits) and make_net; internal, libtorch.
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <memory>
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

// The network of configuration c (validated first): a transformer (CATF, CATF_l, TF), MTP, the
// raster CNN, Trajectron, or an ensemble of one of them. Throws PredictorError for the
// constant-velocity baseline, which has none.
std::shared_ptr<NetImpl> make_net(const ModelConfig& config);

}  // namespace catf::predictor::internal
