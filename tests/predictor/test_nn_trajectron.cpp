// Trajectron (nn/trajectron_net.h): its information term, and that it reads its neighbours.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "losses.h"
#include "nn/batch_builder.h"
#include "nn/net.h"
#include "nn/run.h"
#include "nn/trajectron_net.h"
#include "predictor/nn_test_support.h"
#include "predictor/predictor_test_support.h"

namespace cp = catf::predictor;
namespace ci = catf::predictor::internal;
using torch::Tensor;
using catf::test::make_batch;

TEST(PredictorNetworks, TrajectronsInformationTermIsTheBatchsMutualInformation) {
  cp::ModelConfig plain = catf::test::tiny_config(cp::ModelKind::Trajectron);
  plain.information_weight = 0.0;
  cp::ModelConfig with = plain;
  with.information_weight = 2.0;
  torch::manual_seed(4);
  auto a = ci::make_net(plain);
  torch::manual_seed(4);
  auto b = ci::make_net(with);
  const cp::Features f = catf::test::arc_features(cp::FeatureSpec::of(plain, true), 6, 8);
  ci::BatchBuilder builder;
  const ci::Batch batch = make_batch(f, builder, 6);
  torch::NoGradGuard no_grad;
  // A confident prior that differs between the agents (a fresh one is nearly uniform).
  for (auto* net : {&a, &b})
    for (auto& kv : (*net)->named_parameters())
      if (kv.key() == "prior.weight") kv.value().mul_(10.0);
  auto& ta = dynamic_cast<ci::TrajectronNetImpl&>(*a);
  auto& tb = dynamic_cast<ci::TrajectronNetImpl&>(*b);
  const double gap = (ta.elbo_loss(batch) - tb.elbo_loss(batch)).mean().item<double>();
  // I(x; z) = H(mean p) - mean H(p), from the prior's confidences.
  const Tensor p = torch::softmax(ta.forward_infer(batch).logits, 1), m = p.mean(0);
  const double information = (-(m * m.log()).sum() + (p * p.log()).sum(1).mean()).item<double>();
  EXPECT_GT(information, 1e-3) << "too small to tell the term from none" << p;
  EXPECT_LE(information, std::log(3.0) + 1e-6);
  EXPECT_NEAR(gap, 2.0 * information, 1e-4);
}

TEST(PredictorNetworks, TrajectronReadsItsNeighbours) {
  // Sixteen agents with the same history (straight on at 8 m/s); for the odd ones a car stands
  // 6 m ahead and they brake to a stop, the even ones drive on. Only the neighbours tell them
  // apart, so a model blind to them cannot put its top hypothesis near both futures.
  cp::ModelConfig c = catf::test::tiny_config(cp::ModelKind::Trajectron);
  c.dropout = 0.0;
  cp::Features f = catf::test::arc_features(cp::FeatureSpec::of(c, true), 16, 5);
  const int T = c.tokens(), H = c.future;
  for (std::size_t i = 0; i < f.count; ++i) {
    const bool blocked = i % 2 == 1;
    for (int j = 0; j < T; ++j) {
      float* h = f.history.data() + (i * T + j) * cp::kStateSize;
      const float state[cp::kStateSize] = {0.8f * (j - (T - 1)), 0.0f, 8.0f, 0.0f, 0.0f, 1.0f, 1.0f};
      std::copy_n(state, cp::kStateSize, h);
      float* n = f.neighbours.data() + (i * T + j) * cp::kStateSize;
      const float car[cp::kStateSize] = {6.0f - 0.8f * (j - (T - 1)), 0.0f, -8.0f, 0.0f, 0.0f, 1.0f, 1.0f};
      if (blocked) std::copy_n(car, cp::kStateSize, n);
    }
    for (int t = 0; t < H; ++t) {
      const double s = 0.1 * (t + 1), x = blocked ? 8.0 * s - 4.0 * s * s : 8.0 * s;  // brakes at 8 m/s^2
      f.future[(i * H + t) * 2] = static_cast<float>(x);
      f.future[(i * H + t) * 2 + 1] = 0.0f;
    }
  }
  torch::manual_seed(3);
  auto net = ci::make_net(c);
  ci::BatchBuilder builder;
  const ci::Batch b = make_batch(f, builder, f.count);
  torch::optim::Adam opt(net->parameters(), torch::optim::AdamOptions(3e-3));
  net->train();
  for (int step = 0; step < 300; ++step) {
    opt.zero_grad();
    ci::compute_loss(*net, b, {}).total.backward();
    opt.step();
  }
  std::vector<float> xy, conf;
  std::vector<ci::BatchBuilder> builders(1);
  ci::run_network(*net, builders, f, f.count, xy, conf);
  const std::size_t K = c.hypotheses();
  for (std::size_t i = 0; i < f.count; ++i) {
    const std::size_t top = static_cast<std::size_t>(std::max_element(conf.begin() + i * K, conf.begin() + (i + 1) * K) -
                                                     (conf.begin() + i * K));
    double ade = 0.0;
    for (int t = 0; t < H; ++t)
      ade += std::hypot(xy[((i * K + top) * H + t) * 2] - f.future_of(i)[2 * t],
                        xy[((i * K + top) * H + t) * 2 + 1] - f.future_of(i)[2 * t + 1]) / H;
    EXPECT_LT(ade, 0.25) << "agent " << i << (i % 2 ? " (blocked)" : " (free)");  // blind, the best common guess is 0.77 m off
  }
}
