// Every network (nn/net.h's make_net): shapes and confidences of each kind, and each learns a tiny batch.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "losses.h"
#include "nn/batch_builder.h"
#include "nn/net.h"
#include "nn/run.h"
#include "predictor/nn_test_support.h"
#include "predictor/predictor_test_support.h"

namespace cp = catf::predictor;
namespace ci = catf::predictor::internal;
using torch::Tensor;
using catf::test::make_batch;

TEST(PredictorNetworks, EveryKindMapsABatchToConfidentHypotheses) {
  for (cp::ModelKind kind : catf::test::kAllModelKinds) {
    if (kind == cp::ModelKind::ConstantVelocity) continue;  // no network
    const cp::ModelConfig c = catf::test::tiny_config(kind);
    torch::manual_seed(2);
    auto net = ci::make_net(c);
    const cp::Features f = catf::test::arc_features(cp::FeatureSpec::of(c, true), 5, 3);
    std::vector<ci::BatchBuilder> builder(1);
    std::vector<float> xy, conf;
    ci::run_network(*net, builder, f, 2, xy, conf);  // batches of 2, 2, 1
    const std::size_t K = c.hypotheses();
    ASSERT_EQ(xy.size(), 5u * K * c.future * 2) << cp::kind_name(kind);
    for (std::size_t i = 0; i < 5; ++i) {
      double sum = 0.0;
      for (std::size_t k = 0; k < K; ++k) sum += conf[i * K + k];
      EXPECT_NEAR(sum, 1.0, 1e-5) << cp::kind_name(kind);
    }
    for (float v : xy) ASSERT_TRUE(std::isfinite(v)) << cp::kind_name(kind);
    // The training pass has the same shapes.
    net->train();
    const ci::NetOutput out = net->forward_train(make_batch(f, builder[0], 5));
    EXPECT_EQ(out.traj.sizes(), (std::vector<std::int64_t>{5, static_cast<std::int64_t>(K), c.future, 2}));
  }
}

TEST(PredictorNetworks, ATinyBatchOverfits) {
  for (cp::ModelKind kind : catf::test::kAllModelKinds) {
    if (kind == cp::ModelKind::ConstantVelocity) continue;  // no network
    cp::ModelConfig c = catf::test::tiny_config(kind);
    c.dropout = 0.0;
    torch::manual_seed(7);
    auto net = ci::make_net(c);
    const cp::Features f = catf::test::arc_features(cp::FeatureSpec::of(c, true), 8, 4);
    ci::BatchBuilder builder;
    const ci::Batch b = make_batch(f, builder, 8);
    torch::optim::Adam opt(net->parameters(), torch::optim::AdamOptions(3e-3));
    net->train();
    double first = 0.0, last = 0.0;
    for (int step = 0; step < 300; ++step) {
      opt.zero_grad();
      const ci::LossTerms t = ci::compute_loss(*net, b, {});
      t.total.backward();
      opt.step();
      if (step == 0) first = t.nll.item<double>();
      last = t.nll.item<double>();
    }
    EXPECT_LT(last, 0.1 * first) << cp::kind_name(kind) << ": " << first << " -> " << last;
    // And the autoregressive decoding of the training samples is close to their truth (eval mode).
    std::vector<float> xy, conf;
    std::vector<ci::BatchBuilder> builders(1);
    ci::run_network(*net, builders, f, 8, xy, conf);
    const std::size_t K = c.hypotheses(), H = c.future;
    double ade = 0.0;
    for (std::size_t i = 0; i < 8; ++i) {
      double best = 1e9;
      for (std::size_t k = 0; k < K; ++k) {
        double e = 0.0;
        for (std::size_t t = 0; t < H; ++t)
          e += std::hypot(xy[((i * K + k) * H + t) * 2] - f.future_of(i)[2 * t],
                          xy[((i * K + k) * H + t) * 2 + 1] - f.future_of(i)[2 * t + 1]);
        best = std::min(best, e / H);
      }
      ade += best / 8;
    }
    EXPECT_LT(ade, 0.5) << cp::kind_name(kind);
  }
}
