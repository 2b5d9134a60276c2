// Inference over a Features set (nn/run.h): split over threads, the same answers.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "nn/batch_builder.h"
#include "nn/net.h"
#include "nn/run.h"
#include "predictor/predictor_test_support.h"

namespace cp = catf::predictor;
namespace ci = catf::predictor::internal;
using torch::Tensor;

TEST(PredictorNetworks, InferenceSplitOverThreadsGivesTheSameAnswers) {
  // 300 agents: one thread with batches of 64, then two threads of 150 agents each.
  cp::ModelConfig c = catf::test::tiny_config(cp::ModelKind::Catf);
  torch::manual_seed(5);
  auto net = ci::make_net(c);
  const cp::Features f = catf::test::arc_features(cp::FeatureSpec::of(c, true), 300, 9);
  const int threads = torch::get_num_threads();
  std::vector<ci::BatchBuilder> one(1), two(2);
  std::vector<float> xa, ca, xb, cb;
  torch::set_num_threads(1);
  ci::run_network(*net, one, f, 64, xa, ca);
  torch::set_num_threads(2);
  ci::run_network(*net, two, f, 64, xb, cb);
  EXPECT_EQ(torch::get_num_threads(), 2);  // restored
  torch::set_num_threads(threads);
  ASSERT_EQ(xa.size(), xb.size());
  double worst = 0.0;
  for (std::size_t i = 0; i < xa.size(); ++i) worst = std::max(worst, static_cast<double>(std::abs(xa[i] - xb[i])));
  for (std::size_t i = 0; i < ca.size(); ++i) worst = std::max(worst, static_cast<double>(std::abs(ca[i] - cb[i])));
  EXPECT_LT(worst, 1e-4);
}
