// One rank of a data-parallel training group (internal; libtorch's c10d): rendezvous through a
// TCPStore served by rank 0, collectives through the Gloo process group. Every failure (a peer
// not reached or lost, a timeout) becomes a PredictorError naming this rank and what it waited
// for, so a rank exits instead of hanging.
#pragma once

#include <torch/torch.h>

#include <memory>
#include <string>
#include <vector>

#include "catf/predictor/train.h"

namespace catf::predictor::internal {

class Group {
 public:
  // Connects rank options.rank of options.world_size (> 1) within options.timeout_s.
  explicit Group(const DistributedOptions& options);
  ~Group();

  int rank() const { return rank_; }
  int world() const { return world_; }

  // Sums the (float) tensors in place over the ranks, as one flat buffer.
  void all_reduce_sum(std::vector<torch::Tensor>& tensors);
  // Rank 0's values into every rank's tensors (in place), one flat buffer per dtype.
  void broadcast(std::vector<torch::Tensor>& tensors);
  // Rank 0's `bytes` to every rank (others pass anything), through the store.
  std::string share(const std::string& key, const std::string& bytes);
  // Whether any rank passed true.
  bool any(bool flag);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int rank_ = 0, world_ = 1;
  std::string where() const;  // "rank R of W"
};

// The gradients of `params` summed over the ranks (a parameter keeps no gradient only where no
// rank had one), with `scalars` (loss sums, flags; as floats) summed in the same buffer.
// `buffer` is kept by the caller from step to step: one flat float tensor, reused (a fresh one
// per step would fault in its pages every step).
void all_reduce_gradients(Group& group, const std::vector<torch::Tensor>& params, std::vector<double>& scalars,
                          torch::Tensor& buffer);

}  // namespace catf::predictor::internal
