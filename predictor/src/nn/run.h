// Inference over every agent of a Features set, in batches, split between threads.
#pragma once

#include <cstddef>
#include <vector>

#include "catf/predictor/features.h"
#include "nn/batch_builder.h"
#include "nn/net.h"

namespace catf::predictor::internal {

// Runs the network in inference mode (eval, no autograd) over every agent of `f`, in batches:
// xy (count x K x H x 2, agent frame) and conf (count x K, softmax of the logits). With more
// than one libtorch thread and builder, and at least 128 agents, the agents are split between
// up to min(threads, builders) threads (64 agents or more each) that each run batches on one
// intra-op thread, as the training copies do: these small tensors keep a core busy better than
// intra-op threads do. libtorch's thread count is 1 meanwhile, for the whole process.
void run_network(NetImpl& net, std::vector<BatchBuilder>& builders, const Features& f, std::size_t batch,
                 std::vector<float>& xy, std::vector<float>& conf, const std::vector<std::size_t>* rows = nullptr);

}  // namespace catf::predictor::internal
