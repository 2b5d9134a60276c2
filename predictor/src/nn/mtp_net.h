// MTP (Cui et al. 2019): a CNN over the raster and the history -> K trajectories and K logits.
#pragma once

#include <torch/torch.h>

#include "nn/backbone.h"
#include "nn/net.h"

namespace catf::predictor::internal {

class MtpNetImpl : public NetImpl {
 public:
  explicit MtpNetImpl(const ModelConfig& c);
  NetOutput forward_train(const Batch& batch) override { return forward_infer(batch); }
  NetOutput forward_infer(const Batch& batch) override;

 private:
  Backbone backbone_{nullptr};
  torch::nn::Linear fc1_{nullptr}, fc2_{nullptr};
};

}  // namespace catf::predictor::internal
