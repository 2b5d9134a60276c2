// The ensemble network (nn/ensemble_net.h) and joining model files into one (catf ensemble).
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "catf/predictor/predictor.h"
#include "checkpoint.h"
#include "nn/batch_builder.h"
#include "nn/module_io.h"
#include "nn/net.h"
#include "predictor/nn_test_support.h"
#include "predictor/predictor_test_support.h"
#include "test_support.h"

namespace cp = catf::predictor;
namespace ci = catf::predictor::internal;
using torch::Tensor;
using catf::test::make_batch;
using catf::test::max_abs_diff;

namespace {

// A coverage-choosing queries model of `seed`, written to `path`.
cp::ModelConfig write_queries_model(const std::string& path, std::uint64_t seed, int d_model = 16) {
  cp::ModelConfig c = catf::test::tiny_config(cp::ModelKind::Catf);
  c.decoder = "queries";
  c.decoder_modes = 6;
  c.mode_selection = "coverage";
  c.d_model = d_model;
  torch::manual_seed(seed);
  auto net = ci::make_net(c);
  ci::CheckpointFile file;
  file.config = cp::to_text(c);
  file.info = "{\"seed\":" + std::to_string(seed) + "}";
  file.weights = ci::save_module(*net);
  ci::write_checkpoint(path, file);
  return c;
}

std::vector<float> predict_xy(const cp::Predictor& model, const cp::Features& f) {
  std::vector<float> xy, conf;
  model.predict_agent_frame(f, xy, conf);
  return xy;
}

}  // namespace

TEST(PredictorNetworks, AnEnsemblePoolsItsMembersHypothesesAndChoosesByCoverage) {
  const std::filesystem::path dir = catf::test::temp_dir("ensemble");
  const std::string a = (dir / "a.catf").string(), b = (dir / "b.catf").string(), e = (dir / "e.catf").string();
  const cp::ModelConfig c = write_queries_model(a, 1);
  write_queries_model(b, 2);
  const cp::Features f = catf::test::arc_features(cp::FeatureSpec::of(c, true), 40, 3);
  const cp::Predictor single = cp::Predictor::load(a);

  // Two copies of one model: every hypothesis twice at half the confidence, so coverage chooses
  // what the model alone chooses.
  cp::join_ensemble({a, a}, e);
  const cp::Predictor twice = cp::Predictor::load(e);
  EXPECT_EQ(twice.config().ensemble, 2);
  EXPECT_EQ(twice.parameters(), 2 * single.parameters() + 2);  // + the container's unused log sigmas
  const std::vector<float> xs = predict_xy(single, f), xt = predict_xy(twice, f);
  ASSERT_EQ(xs.size(), xt.size());
  for (std::size_t i = 0; i < xs.size(); ++i) ASSERT_NEAR(xs[i], xt[i], 1e-4) << i;

  // Two models: the pool is member 0's hypotheses, then member 1's, each half the confidence.
  const cp::ModelConfig joined = cp::join_ensemble({a, b}, e);
  auto net = ci::make_net(joined);
  ci::load_module(*net, ci::read_checkpoint(e).weights, e);
  net->eval();
  auto member = ci::make_net(c);
  ci::load_module(*member, ci::read_checkpoint(b).weights, b);
  member->eval();
  ci::BatchBuilder builder;
  torch::InferenceMode guard;
  const ci::Batch batch = make_batch(f, builder, 8, false);
  const ci::NetOutput pool = net->forward_hypotheses(batch), alone = member->forward_hypotheses(batch);
  ASSERT_EQ(pool.traj.size(1), 12);
  EXPECT_LT(max_abs_diff(pool.traj.narrow(1, 6, 6), alone.traj), 1e-6);
  const Tensor p = torch::softmax(pool.logits, 1);
  EXPECT_LT(max_abs_diff(p.narrow(1, 6, 6) * 2.0, torch::softmax(alone.logits, 1)), 1e-6);
  EXPECT_LT(max_abs_diff(p.narrow(1, 0, 6).sum(1), torch::full({8}, 0.5)), 1e-6);
  // The K outputs are hypotheses of the pool.
  const ci::NetOutput out = net->forward_infer(batch);
  ASSERT_EQ(out.traj.size(1), 3);
  for (int k = 0; k < 3; ++k) {
    const Tensor gap = (pool.traj - out.traj.narrow(1, k, 1)).abs().amax({2, 3}).amin(1);  // (B)
    EXPECT_LT(gap.max().item<double>(), 1e-6) << k;
  }
  EXPECT_THROW(net->forward_train(batch), cp::PredictorError);

  // A member taken out again predicts as it did before it was joined.
  const std::string back = (dir / "back.catf").string();
  EXPECT_EQ(cp::ensemble_member(e, 1, back).ensemble, 1);
  const std::vector<float> xb = predict_xy(cp::Predictor::load(back), f), x1 = predict_xy(cp::Predictor::load(b), f);
  ASSERT_EQ(xb.size(), x1.size());
  for (std::size_t i = 0; i < xb.size(); ++i) ASSERT_NEAR(xb[i], x1[i], 1e-5) << i;
  catf::test::expect_error<cp::PredictorError>([&] { cp::ensemble_member(e, 2, back); }, {"e.catf", "members 0..1, not 2"});
  catf::test::expect_error<cp::PredictorError>([&] { cp::ensemble_member(a, 0, back); }, {"a.catf", "not an ensemble"});

  // What does not join, by name.
  const std::string other = (dir / "other.catf").string();
  write_queries_model(other, 3, 32);
  catf::test::expect_error<cp::PredictorError>([&] { cp::join_ensemble({a, other}, e); }, {"other.catf", "differs"});
  catf::test::expect_error<cp::PredictorError>([&] { cp::join_ensemble({e, a}, e); }, {"e.catf", "ensemble already"});
  EXPECT_THROW(cp::join_ensemble({a}, e), cp::PredictorError);
  cp::ModelConfig bad = c;
  bad.ensemble = 2;
  bad.mode_selection = "confidence";
  EXPECT_THROW(cp::validate(bad), cp::PredictorError);
  std::filesystem::remove_all(dir);
}
