#include "nn/net.h"

#include <string>

#include "catf/predictor/error.h"
#include "nn/ensemble_net.h"
#include "nn/mtp_net.h"
#include "nn/raster_cnn_net.h"
#include "nn/trajectron_net.h"
#include "nn/transformer_net.h"

namespace catf::predictor::internal {

using torch::Tensor;

NetImpl::NetImpl(const ModelConfig& config) : config_(config) {
  log_sigma = register_parameter("log_sigma", torch::zeros({2}));
  state_scale_ = register_buffer("state_scale", torch::tensor({0.1f, 0.1f, 0.1f, 0.1f, 1.0f, 1.0f, 1.0f}));
}

std::size_t NetImpl::parameter_count() const {
  std::size_t n = 0;
  for (const Tensor& p : parameters()) n += static_cast<std::size_t>(p.numel());
  return n;
}

void NetImpl::set_rank_confidences(const std::vector<double>& q) {
  ModelConfig c = config_;
  c.rank_confidences = q;
  validate(c);
  config_ = c;
}

std::shared_ptr<NetImpl> make_net(const ModelConfig& c) {
  validate(c);
  if (c.ensemble > 1) return std::make_shared<EnsembleNetImpl>(c);
  switch (c.kind) {
    case ModelKind::Catf:
    case ModelKind::CatfLinear:
    case ModelKind::Tf: return std::make_shared<TransformerNetImpl>(c);
    case ModelKind::Mtp: return std::make_shared<MtpNetImpl>(c);
    case ModelKind::RasterCnn: return std::make_shared<RasterCnnNetImpl>(c);
    case ModelKind::Trajectron: return std::make_shared<TrajectronNetImpl>(c);
    case ModelKind::ConstantVelocity: break;
  }
  throw PredictorError(std::string("no network for model kind ") + kind_name(c.kind));
}

}  // namespace catf::predictor::internal
