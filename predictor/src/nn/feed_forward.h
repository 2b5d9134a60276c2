// The transformer's position-wise feed-forward layer (sigmoid, relu or gelu; dropout inside).
#pragma once

#include <torch/torch.h>

#include <string>

namespace catf::predictor::internal {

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

}  // namespace catf::predictor::internal
