// The transformer networks (nn/transformer_net.h): the causal decoder, incremental decoding, the queries
// decoder's start, CATF_l's one projection.
#include <gtest/gtest.h>

#include "nn/batch_builder.h"
#include "nn/net.h"
#include "nn/transformer_net.h"
#include "predictor/nn_test_support.h"
#include "predictor/predictor_test_support.h"

namespace cp = catf::predictor;
namespace ci = catf::predictor::internal;
using torch::Tensor;
using catf::test::eval_transformer;
using catf::test::make_batch;
using catf::test::max_abs_diff;

TEST(PredictorNetworks, DecoderIsCausalAndIncrementalMatchesParallel) {
  cp::ModelConfig c = catf::test::tiny_config(cp::ModelKind::Catf);
  c.decoder = "autoregressive";
  c.future = 12;
  c.decoder_chunk = 2;  // J = 6 tokens
  ci::TransformerNetImpl* net = nullptr;
  const auto base = eval_transformer(c, 5, net);
  ASSERT_NE(net, nullptr);
  torch::NoGradGuard no_grad;
  const cp::Features f = catf::test::arc_features(cp::FeatureSpec::of(c, true), 3, 2);
  ci::BatchBuilder builder;
  const ci::Batch b = make_batch(f, builder, 3);
  const Tensor memory = net->encode(b);
  EXPECT_EQ(memory.sizes(), (std::vector<std::int64_t>{3, c.tokens(), c.d_model}));
  const Tensor tokens = net->teacher_tokens(b).repeat_interleave(c.modes, 0);  // (B*K, J, 4)
  ASSERT_EQ(tokens.size(1), 6);
  const Tensor out = net->decode_parallel(memory, tokens);
  EXPECT_EQ(out.sizes(), (std::vector<std::int64_t>{3 * c.modes, 6, 2, 2}));
  for (std::int64_t j = 1; j < 6; ++j) {
    Tensor changed = tokens.clone();
    changed.narrow(1, j, 6 - j).add_(torch::randn({tokens.size(0), 6 - j, 4}) * 3.0);
    const Tensor out2 = net->decode_parallel(memory, changed);
    EXPECT_EQ(max_abs_diff(out.narrow(1, 0, j), out2.narrow(1, 0, j)), 0.0) << "token " << j << " leaked backwards";
    EXPECT_GT(max_abs_diff(out.narrow(1, j, 1), out2.narrow(1, j, 1)), 1e-4) << "token " << j << " had no effect";
  }
  // Decoding one token at a time with cached keys and values gives the same outputs.
  EXPECT_LT(max_abs_diff(out, net->decode_incremental(memory, tokens)), 1e-5);
}

TEST(PredictorNetworks, QueryDecoderStartsFromConstantVelocityAndModesInteract) {
  cp::ModelConfig c = catf::test::tiny_config(cp::ModelKind::Catf);
  ASSERT_EQ(c.decoder, "queries");  // the cpu preset's
  ci::TransformerNetImpl* net = nullptr;
  const auto base = eval_transformer(c, 4, net);
  ASSERT_NE(net, nullptr);
  torch::NoGradGuard no_grad;
  const cp::Features f = catf::test::arc_features(cp::FeatureSpec::of(c, true), 3, 2);
  ci::BatchBuilder builder;
  const ci::Batch b = make_batch(f, builder, 3, false);
  // Constant velocity: the velocity at t (agent frame) times (t + 1) dt.
  const Tensor cv = net->constant_velocity(b);
  const Tensor v = b.history.select(1, c.tokens() - 1).narrow(1, 2, 2);
  EXPECT_LT(max_abs_diff(cv.select(1, 0).select(1, c.future - 1), v * (c.future * c.dt)), 1e-5);
  // With the trajectory head zeroed every mode is exactly that extrapolation.
  for (const auto& p : net->named_parameters())
    if (p.key().rfind("head.", 0) == 0) p.value().zero_();
  const ci::NetOutput out = net->forward_infer(b);
  EXPECT_EQ(out.traj.sizes(), (std::vector<std::int64_t>{3, c.modes, c.future, 2}));
  EXPECT_EQ(max_abs_diff(out.traj, cv.expand_as(out.traj)), 0.0);
  // The modes' logits differ (each query has its own embedding and sees the others).
  EXPECT_GT((out.logits.amax(1) - out.logits.amin(1)).min().item<double>(), 0.0);
  // Training and inference are the same computation (no teacher forcing) in eval mode.
  EXPECT_EQ(max_abs_diff(net->forward_train(make_batch(f, builder, 3)).traj, out.traj), 0.0);
}

TEST(PredictorNetworks, LinearAttentionProjectionShapes) {
  cp::ModelConfig c = catf::test::tiny_config(cp::ModelKind::CatfLinear);
  c.history = 10;  // 11 tokens
  c.linear_p = 4;
  c.layers = 2;
  torch::manual_seed(1);
  auto base = ci::make_net(c);
  auto* net = dynamic_cast<ci::TransformerNetImpl*>(base.get());
  ASSERT_NE(net, nullptr);
  ASSERT_TRUE(net->projection().defined());
  EXPECT_EQ(net->projection().sizes(), (std::vector<std::int64_t>{4, 11}));
  // One projection for every layer, head, key and value.
  int projections = 0;
  for (const auto& p : net->named_parameters()) projections += p.key().find("E") == 0;
  EXPECT_EQ(projections, 1);
  // The model runs end to end; CATF (no projection) has none.
  torch::NoGradGuard no_grad;
  net->eval();
  const cp::Features f = catf::test::arc_features(cp::FeatureSpec::of(c, false), 2, 2);
  ci::BatchBuilder builder;
  const ci::NetOutput out = net->forward_infer(make_batch(f, builder, 2, false));
  EXPECT_EQ(out.traj.sizes(), (std::vector<std::int64_t>{2, c.modes, c.future, 2}));
  cp::ModelConfig plain = c;
  plain.kind = cp::ModelKind::Catf;
  auto other = ci::make_net(plain);
  EXPECT_FALSE(dynamic_cast<ci::TransformerNetImpl*>(other.get())->projection().defined());
}
