// Multi-head attention (nn/attention.h): CATF_l's projection of keys and values along the sequence.
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "nn/attention.h"

namespace ci = catf::predictor::internal;
using torch::Tensor;

TEST(PredictorNetworks, AttentionProjectsKeysAndValuesAlongTheSequence) {
  // D 16 in 2 heads over 11 tokens, projected to p = 4 by E (p x T).
  const int d = 16, heads = 2;
  torch::manual_seed(1);
  ci::Attention attn(d, heads, 0.0);
  const Tensor E = torch::randn({4, 11});
  const Tensor x = torch::randn({5, 11, d});
  // Keys and values are projected to p along the sequence; queries keep the sequence length.
  auto [k, v] = attn->keys_values(x, E);
  EXPECT_EQ(k.sizes(), (std::vector<std::int64_t>{5, heads, 4, d / heads}));
  EXPECT_EQ(v.sizes(), k.sizes());
  EXPECT_EQ(attn->forward(x, x, {}, E).sizes(), x.sizes());
  // Without the projection: the full length.
  EXPECT_EQ(attn->keys_values(x, {}).first.size(2), 11);
}
