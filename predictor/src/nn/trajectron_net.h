// The Trajectron baseline's network (the only kind that reads the neighbours).
#pragma once

#include <torch/torch.h>

#include "nn/net.h"

namespace catf::predictor::internal {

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

}  // namespace catf::predictor::internal
