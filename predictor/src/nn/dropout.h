// Dropout: inverted dropout (training only) with masks from a per-thread SplitMix64 stream.
#pragma once

#include <torch/torch.h>

#include <cstdint>

namespace catf::predictor::internal {

// Inverted dropout (training only) with masks from a per-thread stream; seed_dropout sets the
// calling thread's stream, so a run that seeds it the same way repeats exactly.
torch::Tensor apply_dropout(const torch::Tensor& x, double p, bool training);
void seed_dropout(std::uint64_t seed);

}  // namespace catf::predictor::internal
