// Data parallelism inside one training process (internal; libtorch). R copies of a network, each
// run by its own thread (with one intra-op thread) on its share of a batch; their gradients are
// summed into the first copy, the one the optimiser updates, whose weights are then copied back
// to the others. On a small CPU this beats intra-op threads, which scale poorly over the many
// small operations of these networks (measured: bench/train_bench).
#pragma once

#include <torch/torch.h>

#include <cstddef>
#include <memory>
#include <vector>

#include "catf/feasibility/losses.h"
#include "nn/batch_builder.h"
#include "nn/net.h"

namespace catf::predictor::internal {

// The batch means of the loss terms of one step (0 where a term is absent).
struct StepLoss {
  double total = 0.0, nll = 0.0, offroad = 0.0;
};

class Replicas {
 public:
  // `master` is the network the optimiser updates; count - 1 copies are made of it.
  Replicas(std::shared_ptr<NetImpl> master, int count);

  int count() const { return static_cast<int>(nets_.size()); }
  // Forward and backward over rows[0..n) of the features, split between the copies: afterwards
  // the master's gradients are those of the whole batch's mean loss. The caller zeroes the
  // master's gradients before and steps the optimiser after, then calls sync(). Copy r's dropout
  // stream is seeded from (seed, r), so a step repeats exactly for the same seed and count.
  // Distributed, the batch is cut into `total_shares` shares over every process and these copies
  // take shares first_share.. (share g: rows [n g / used, n (g + 1) / used) of the used ones, its
  // streams seeded from (seed, g)); the gradients are then this process's part of the sum.
  StepLoss forward_backward(const Features& features, const std::size_t* rows, std::size_t n,
                            const std::vector<const feasibility::SignedDistanceField*>& sdfs, std::uint64_t seed,
                            std::size_t first_share = 0, std::size_t total_shares = 0);
  // Copies the master's weights and buffers into the other copies.
  void sync();
  void train(bool on);

 private:
  std::vector<std::shared_ptr<NetImpl>> nets_;
  std::vector<BatchBuilder> builders_;
};

}  // namespace catf::predictor::internal
