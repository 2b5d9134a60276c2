// Helpers for the tests of the networks (predictor/src/nn, libtorch): batches of the first rows,
// tensor differences, a seeded transformer.
#pragma once

#include <torch/torch.h>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "catf/predictor/config.h"
#include "catf/predictor/features.h"
#include "nn/batch_builder.h"
#include "nn/net.h"
#include "nn/transformer_net.h"

namespace catf::test {

// Rows 0..n-1 of f as a batch (with their futures when `future`).
inline predictor::internal::Batch make_batch(const predictor::Features& f, predictor::internal::BatchBuilder& builder,
                                             std::size_t n, bool future = true) {
  std::vector<std::size_t> rows(n);
  for (std::size_t i = 0; i < n; ++i) rows[i] = i;
  return builder.build(f, rows.data(), n, future);
}

inline double max_abs_diff(const torch::Tensor& a, const torch::Tensor& b) { return (a - b).abs().max().item<double>(); }

// A transformer of configuration c, initialised from `seed`, in evaluation mode (null if c is
// not a transformer).
inline std::shared_ptr<predictor::internal::NetImpl> eval_transformer(const predictor::ModelConfig& c, std::uint64_t seed,
                                                                       predictor::internal::TransformerNetImpl*& net) {
  torch::manual_seed(seed);
  auto base = predictor::internal::make_net(c);
  net = dynamic_cast<predictor::internal::TransformerNetImpl*>(base.get());
  if (net) net->eval();
  return base;
}

}  // namespace catf::test
