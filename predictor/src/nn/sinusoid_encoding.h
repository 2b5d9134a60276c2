// The transformer's sinusoidal positional encoding (eq. 1).
#pragma once

#include <torch/torch.h>

#include <cstdint>

namespace catf::predictor::internal {

torch::Tensor sinusoid_encoding(std::int64_t length, std::int64_t d);  // eq. 1, (length, d)

}  // namespace catf::predictor::internal
