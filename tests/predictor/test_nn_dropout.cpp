// Dropout (nn/dropout.h): masks from the calling thread's seeded stream, inverted scaling, off in
// evaluation.
#include <gtest/gtest.h>

#include "nn/dropout.h"

namespace ci = catf::predictor::internal;
using torch::Tensor;

TEST(PredictorNetworks, DropoutRepeatsForTheSameSeedAndKeepsTheScale) {
  const Tensor x = torch::ones({1000});
  EXPECT_TRUE(ci::apply_dropout(x, 0.25, false).equal(x));  // evaluation: the input itself
  EXPECT_TRUE(ci::apply_dropout(x, 0.0, true).equal(x));
  ci::seed_dropout(7);
  const Tensor a = ci::apply_dropout(x, 0.25, true);
  const Tensor next = ci::apply_dropout(x, 0.25, true);  // the stream has moved on
  ci::seed_dropout(7);
  EXPECT_TRUE(ci::apply_dropout(x, 0.25, true).equal(a));
  EXPECT_FALSE(next.equal(a));
  // Each element is dropped (0) or kept and scaled by 1 / (1 - p); about p of them dropped.
  EXPECT_TRUE(((a == 0) | ((a - 1.0 / 0.75).abs() < 1e-6)).all().item<bool>());
  EXPECT_NEAR((a == 0).sum().item<double>() / 1000.0, 0.25, 0.05);
  // The gradient is the mask.
  const Tensor y = torch::ones({1000}, torch::requires_grad());
  ci::seed_dropout(7);
  ci::apply_dropout(y, 0.25, true).sum().backward();
  EXPECT_TRUE(y.grad().equal(a));
}
