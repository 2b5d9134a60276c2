// Module I/O: a network's weights or an optimiser's state as torch archive bytes, read back checked.
#pragma once

#include <torch/torch.h>

#include <string>

namespace catf::predictor::internal {

std::string save_module(torch::nn::Module& module);
// Throws PredictorError naming `name` (the file) and the tensor when the bytes do not fit the
// module's configuration or hold NaNs, infinities or tensors outside their storage.
void load_module(torch::nn::Module& module, const std::string& bytes, const std::string& name);

std::string save_optimizer(const torch::optim::Optimizer& optimizer);
// Throws PredictorError naming `name` when libtorch cannot read the bytes (the moments' shapes
// are the caller's to check).
void load_optimizer(torch::optim::Optimizer& optimizer, const std::string& bytes, const std::string& name);

}  // namespace catf::predictor::internal
