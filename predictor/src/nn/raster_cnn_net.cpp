#include "nn/raster_cnn_net.h"

#include "catf/predictor/error.h"

namespace catf::predictor::internal {

namespace nn = torch::nn;
using torch::Tensor;

RasterCnnNetImpl::RasterCnnNetImpl(const ModelConfig& c) : NetImpl(c) {
  backbone_ = register_module("backbone", Backbone(c.backbone));
  fc_ = register_module("fc", nn::Linear(backbone_->features(), 2 * c.future));
}

NetOutput RasterCnnNetImpl::forward_infer(const Batch& b) {
  const std::int64_t B = b.size(), H = config_.future;
  if (!b.raster.defined()) throw PredictorError("this model needs rasters");
  const Tensor traj = fc_->forward(backbone_->forward(b.raster)).view({B, 1, H, 2}).cumsum(2);
  return NetOutput{traj, torch::zeros({B, 1})};
}

}  // namespace catf::predictor::internal
