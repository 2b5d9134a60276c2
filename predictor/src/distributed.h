// One rank of a data-parallel training group (internal; libtorch's c10d): rendezvous through a
// TCPStore served by rank 0, collectives through the Gloo process group. Every failure (a peer
// not reached or lost, a timeout) becomes a PredictorError naming this rank and what it waited
// for, so a rank exits instead of hanging.
#pragma once

#include <torch/torch.h>

#include <memory>
#include <string>
#include <utility>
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
  // Starts summing one flat float tensor in place over the ranks; wait_sums() waits for every
  // sum started (in the order started, which every rank must share).
  void start_sum(const torch::Tensor& flat);
  void wait_sums();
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

// The gradients of `params` summed over the ranks, bucket by bucket (buckets of about
// `bucket_bytes`, the last parameters first, as they come out of the backward pass), while the
// backward pass still runs, as PyTorch's DDP does: a parameter's hook copies its gradient into
// its bucket, and a bucket is sent once all of its gradients are in and every bucket before it
// has been sent, so every rank issues the same collectives in the same order. A parameter keeps
// no gradient only where no rank had one; `scalars` numbers (loss sums, the stop flag) ride in
// the last bucket, so one bucket is one collective a step. The buffers are kept from step to step
// (fresh ones would fault in their pages).
class GradientReducer {
 public:
  GradientReducer(Group& group, std::vector<torch::Tensor> params, std::size_t bucket_bytes, std::size_t scalars);
  ~GradientReducer();  // removes the hooks
  GradientReducer(const GradientReducer&) = delete;
  GradientReducer& operator=(const GradientReducer&) = delete;

  // Before the backward pass. With `overlap` false the hooks stay idle and finish() sends every
  // bucket (for gradients that are complete only after the backward: copies summed into them).
  void arm(bool overlap);
  // After it: sends what is left, waits for every bucket and writes the sums into the
  // parameters' gradients and into `scalars`.
  void finish(std::vector<double>& scalars);

  std::size_t buckets() const { return buckets_.size(); }
  // Of the gradient buckets sent so far, those sent while their step's backward pass still had
  // gradients to make (the others went with its last gradient, or in finish()).
  std::size_t sent_early() const { return sent_early_; }
  std::size_t sent_total() const { return sent_total_; }

 private:
  void gradient_ready(std::size_t i, const torch::Tensor& grad);
  void send_ready();  // the buckets, in order, up to the first one still waiting for a gradient

  Group& group_;
  std::vector<torch::Tensor> params_;
  std::vector<std::pair<std::size_t, unsigned>> hooks_;  // (parameter, its hook)
  std::vector<torch::Tensor> slices_;     // parameter i's part of its bucket, shaped like it
  std::vector<std::size_t> bucket_of_;    // parameter -> bucket
  std::vector<bool> filled_;              // this step: parameter i's gradient is in its bucket
  std::vector<torch::Tensor> buckets_;    // flat float buffers
  std::vector<std::size_t> size_, left_;  // parameters per bucket; of them, still to come
  std::size_t sent_ = 0;
  std::size_t to_come_ = 0;  // this step's gradients not yet made
  std::size_t sent_early_ = 0, sent_total_ = 0;
  std::size_t scalars_ = 0;
  torch::Tensor tail_;  // in the last bucket: a has-gradient flag per parameter, then the scalars
  bool armed_ = false;
};

}  // namespace catf::predictor::internal
