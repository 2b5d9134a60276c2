// Mode selection by confidence (nn/mode_selection.h), and a model decoding more modes than it outputs.
#include <gtest/gtest.h>

#include <cmath>

#include "nn/batch_builder.h"
#include "nn/mode_selection.h"
#include "nn/net.h"
#include "predictor/nn_test_support.h"
#include "predictor/predictor_test_support.h"

namespace cp = catf::predictor;
namespace ci = catf::predictor::internal;
using torch::Tensor;
using catf::test::make_batch;

TEST(PredictorNetworks, MoreModesInsidePoolTheConfidenceOfNearIdenticalHypotheses) {
  // One agent, five hypotheses of 2 steps; ends (0,0) p .3, (0.5,0) p .25, (10,0) p .35,
  // (10.1,0) p .05, (30,0) p .05. Three outputs with a 1 m radius: (10,0) takes .35 + .05,
  // (0,0) takes .3 + .25, (30,0) keeps .05.
  const std::vector<float> ends = {0.0f, 0.5f, 10.0f, 10.1f, 30.0f};
  const std::vector<double> p = {0.3, 0.25, 0.35, 0.05, 0.05};
  Tensor traj = torch::zeros({1, 5, 2, 2});
  for (int m = 0; m < 5; ++m) traj[0][m][1][0] = ends[m];
  Tensor logits = torch::zeros({1, 5});
  for (int m = 0; m < 5; ++m) logits[0][m] = std::log(p[m]);
  const ci::NetOutput out = ci::select_modes({traj, logits}, 3, 1.0);
  ASSERT_EQ(out.traj.sizes(), (std::vector<std::int64_t>{1, 3, 2, 2}));
  const Tensor conf = out.logits.exp();
  EXPECT_NEAR(out.traj[0][0][1][0].item<double>(), 10.0, 1e-6);
  EXPECT_NEAR(conf[0][0].item<double>(), 0.40, 1e-6);
  EXPECT_NEAR(out.traj[0][1][1][0].item<double>(), 0.0, 1e-6);
  EXPECT_NEAR(conf[0][1].item<double>(), 0.55, 1e-6);
  EXPECT_NEAR(out.traj[0][2][1][0].item<double>(), 30.0, 1e-6);
  EXPECT_NEAR(conf[0][2].item<double>(), 0.05, 1e-6);
  // All within the radius (a parked car): one pooled hypothesis, the others fill in with their own.
  Tensor still = torch::zeros({1, 5, 2, 2});
  const ci::NetOutput parked = ci::select_modes({still, logits}, 3, 1.0);
  const Tensor pc = parked.logits.exp();
  EXPECT_NEAR(pc[0][0].item<double>(), 0.35 + 0.3 + 0.05 + 0.05 + 0.25 - 0.3 - 0.25, 1e-6);
  EXPECT_NEAR(pc.sum().item<double>(), 1.0, 1e-6);
  // A model decoding 12 internally gives 6 in inference and 12 in training.
  cp::ModelConfig c = catf::test::tiny_config(cp::ModelKind::Catf);
  c.modes = 3;
  c.decoder_modes = 6;
  torch::manual_seed(2);
  auto net = ci::make_net(c);
  const cp::Features f = catf::test::arc_features(cp::FeatureSpec::of(c, true), 4, 2);
  ci::BatchBuilder builder;
  net->train();
  EXPECT_EQ(net->forward_train(make_batch(f, builder, 4)).traj.size(1), 6);
  net->eval();
  torch::NoGradGuard no_grad;
  EXPECT_EQ(net->forward_infer(make_batch(f, builder, 4, false)).traj.size(1), 3);
}
