// The training losses on tensors (internal; libtorch). Exposed for the tests.
#pragma once

#include <torch/torch.h>

#include <vector>

#include "catf/feasibility/losses.h"
#include "nn/net.h"

namespace catf::predictor::internal {

// Eq. 6: per sample -log sum_k softmax(logits)_k exp(-1/2 sum_t avail_t |traj_kt - gt_t|^2),
// l5kit's neg_multi_log_likelihood. traj (B, K, H, 2), logits (B, K), gt (B, H, 2), avail (B, H).
torch::Tensor nll_loss(const torch::Tensor& traj, const torch::Tensor& logits, const torch::Tensor& gt,
                       const torch::Tensor& avail);
// Agent-frame (B, K, H, 2) -> map-frame (B, K*H, 2) with pose (B, 3) = x, y, heading.
torch::Tensor to_map_frame(const torch::Tensor& traj, const torch::Tensor& pose);
// L_o's surrogate per sample: the mean over its K x H map-frame waypoints of relu(d + margin).
// With `history` (B, T, 7) and own_radius > 0, waypoints within own_radius of an observed
// history position count 0 (ModelConfig::offroad_own_radius).
torch::Tensor offroad_surrogate(const torch::Tensor& traj, const torch::Tensor& pose,
                                const std::vector<std::uint16_t>& map_id,
                                const std::vector<const feasibility::SignedDistanceField*>& sdfs, double margin,
                                const torch::Tensor& history = {}, double own_radius = 0.0);
torch::Tensor mtp_loss(const torch::Tensor& traj, const torch::Tensor& logits, const torch::Tensor& gt,
                       const torch::Tensor& avail);
torch::Tensor mse_loss(const torch::Tensor& traj, const torch::Tensor& gt, const torch::Tensor& avail);

struct LossTerms {
  torch::Tensor total, nll, offroad;  // offroad undefined without the off-road loss
};
// One training forward pass and its loss (eq. 9 for the transformers, the ELBO for Trajectron).
LossTerms compute_loss(NetImpl& net, const Batch& batch, const std::vector<const feasibility::SignedDistanceField*>& sdfs);

}  // namespace catf::predictor::internal
