#include "nn/mtp_net.h"

#include "catf/predictor/error.h"
#include "nn/dropout.h"

namespace catf::predictor::internal {

namespace nn = torch::nn;
using torch::Tensor;

MtpNetImpl::MtpNetImpl(const ModelConfig& c) : NetImpl(c) {
  backbone_ = register_module("backbone", Backbone(c.backbone));
  const std::int64_t in = backbone_->features() + static_cast<std::int64_t>(c.tokens()) * kStateSize;
  fc1_ = register_module("fc1", nn::Linear(in, c.mtp_hidden));
  fc2_ = register_module("fc2", nn::Linear(c.mtp_hidden, static_cast<std::int64_t>(c.modes) * (2 * c.future + 1)));
}

NetOutput MtpNetImpl::forward_infer(const Batch& b) {
  const std::int64_t B = b.size(), K = config_.modes, H = config_.future;
  if (!b.raster.defined()) throw PredictorError("this model needs rasters");
  const Tensor state = (b.history * state_scale_).flatten(1);
  Tensor h = torch::relu(fc1_->forward(torch::cat({backbone_->forward(b.raster), state}, 1)));
  h = apply_dropout(h, config_.dropout, is_training());
  const Tensor out = fc2_->forward(h);
  const Tensor traj = out.narrow(1, 0, K * H * 2).view({B, K, H, 2}).cumsum(2);
  return NetOutput{traj, out.narrow(1, K * H * 2, K)};
}

}  // namespace catf::predictor::internal
