// The CNN backbones: a raster (B, 3, S, S) -> a pooled feature (B, F), by layout name.
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <string>

namespace catf::predictor::internal {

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

}  // namespace catf::predictor::internal
