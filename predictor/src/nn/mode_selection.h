// Mode selection by confidence: K outputs of M > K hypotheses, near ones merged (by coverage: coverage.h).
#pragma once

#include <cstdint>

#include "nn/net.h"

namespace catf::predictor::internal {

// The K outputs of M > K hypotheses: by confidence, greedily, each chosen one absorbing the
// confidence of the later ones whose end point lies within `radius` of its own; when fewer than
// K lie apart, the most confident absorbed ones fill the rest with their own confidence.
// Returns (B, K, H, 2) and log-confidences (B, K) that sum to 1 per agent.
NetOutput select_modes(const NetOutput& all, std::int64_t k, double radius);

}  // namespace catf::predictor::internal
