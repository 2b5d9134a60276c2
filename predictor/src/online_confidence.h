// catf eval's online recalibration of the confidences through each recording (the public
// catf/predictor/online_confidence.h has the rule's parts and the same for a prediction loop;
// docs/experiments/online_confidence.md). No libtorch.
#pragma once

#include <cstddef>

#include "catf/feasibility/predictions.h"
#include "catf/predictor/features.h"

namespace catf::predictor::internal {

// An agent's most confident hypothesis (the first of equals) and the logit of its share of the
// confidences, as the model gave them.
struct Top {
  std::size_t index = 0;
  double logit = 0.0;
};

// For each sample i of `f` (predictions p in the same order, map frame), the samples of the same
// recording whose whole future lies at or before i's t (frame_j + future <= frame_i) and of the
// same class (stopped or moving, kConfidenceSpeedEnds[0] by the history speed) are its resolved
// outcomes. The logit of the confidence of i's most confident hypothesis (the first output)
// moves by the b that maximises their likelihood (was their most confident hypothesis the
// closest, as catf eval's confidence_ece asks?) plus a Gaussian prior on b of strength `prior`
// (about prior x 5 outcomes outweigh it; the latest OutcomeShift::kWindow count); the others'
// confidences scale to keep the sum, and the most confident stays the most confident. Samples without resolved outcomes (a
// recording's first seconds, a benchmark case) keep their confidences. prior <= 0: no change.
void adapt_confidences(const Features& f, feasibility::Predictions& p, double prior);

}  // namespace catf::predictor::internal
