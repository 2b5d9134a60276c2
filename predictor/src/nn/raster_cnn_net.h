// The raster CNN (l5kit's baseline): a backbone over the raster alone -> one trajectory.
#pragma once

#include <torch/torch.h>

#include "nn/backbone.h"
#include "nn/net.h"

namespace catf::predictor::internal {

class RasterCnnNetImpl : public NetImpl {
 public:
  explicit RasterCnnNetImpl(const ModelConfig& c);
  NetOutput forward_train(const Batch& batch) override { return forward_infer(batch); }
  NetOutput forward_infer(const Batch& batch) override;

 private:
  Backbone backbone_{nullptr};
  torch::nn::Linear fc_{nullptr};
};

}  // namespace catf::predictor::internal
