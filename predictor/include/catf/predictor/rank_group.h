// One rank of a data-parallel training group, for programs that time its all-reduce (no libtorch here).
#pragma once

#include <cstddef>
#include <memory>

#include "catf/predictor/train.h"

namespace catf::predictor {

// Connected as `catf train --world-size N` connects its ranks (c10d's TCPStore served by rank 0,
// the Gloo process group); bench/allreduce_bench times it.
class RankGroup {
 public:
  // Connects rank options.rank of options.world_size (> 1) within options.timeout_s; a peer not
  // reached is a PredictorError naming this rank.
  explicit RankGroup(const DistributedOptions& options);
  ~RankGroup();
  RankGroup(const RankGroup&) = delete;
  RankGroup& operator=(const RankGroup&) = delete;

  // Sums `n` floats in place over the ranks (every rank passes as many), as training sums its
  // gradients.
  void all_reduce_sum(float* data, std::size_t n);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace catf::predictor
