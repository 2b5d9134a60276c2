// Module I/O (nn/module_io.h): seeded weights, exact save and load, forged or mismatched weights
// refused; the optimiser's state round trip.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>

#include "losses.h"
#include "nn/batch_builder.h"
#include "nn/module_io.h"
#include "nn/net.h"
#include "nn/run.h"
#include "predictor/nn_test_support.h"
#include "predictor/predictor_test_support.h"
#include "test_support.h"

namespace cp = catf::predictor;
namespace ci = catf::predictor::internal;
using torch::Tensor;

namespace {

// The bytes of a's weights with its first parameter replaced by `forged` (same shape).
std::string forged_weights(const cp::ModelConfig& c, const std::function<torch::Tensor(const torch::Tensor&)>& forge) {
  auto net = ci::make_net(c);
  torch::NoGradGuard no_grad;
  torch::Tensor p = net->parameters()[0];
  p.set_(forge(p.detach().clone()));
  return ci::save_module(*net);
}

}  // namespace

TEST(PredictorNetworks, SeededInitialisationIsDeterministicAndSaveLoadIsExact) {
  const cp::ModelConfig c = catf::test::tiny_config(cp::ModelKind::CatfLinear);
  torch::manual_seed(11);
  auto a = ci::make_net(c);
  torch::manual_seed(11);
  auto b = ci::make_net(c);
  EXPECT_EQ(ci::save_module(*a), ci::save_module(*b));
  const cp::Features f = catf::test::arc_features(cp::FeatureSpec::of(c, true), 6, 5);
  std::vector<ci::BatchBuilder> builder(1);
  std::vector<float> xa, ca, xb, cb;
  ci::run_network(*a, builder, f, 4, xa, ca);
  // A fresh network (other seed) loaded from a's bytes predicts exactly what a predicts.
  torch::manual_seed(99);
  auto c2 = ci::make_net(c);
  ci::load_module(*c2, ci::save_module(*a), "bytes");
  ci::run_network(*c2, builder, f, 4, xb, cb);
  EXPECT_EQ(xa, xb);
  EXPECT_EQ(ca, cb);
  // Weights of another configuration are refused with a message.
  cp::ModelConfig other = c;
  other.d_model = 32;
  auto d = ci::make_net(other);
  EXPECT_THROW(ci::load_module(*d, ci::save_module(*a), "bytes"), cp::PredictorError);
}

TEST(PredictorNetworks, ForgedWeightsAreRefusedWithTheTensorsName) {
  const cp::ModelConfig c = catf::test::tiny_config(cp::ModelKind::Catf);
  auto net = ci::make_net(c);
  const std::string first = net->named_parameters()[0].key();
  int forgery = 0;
  const auto refused = [&](const std::string& bytes, const std::string& what) {
    SCOPED_TRACE("forgery " + std::to_string(++forgery));
    auto fresh = ci::make_net(c);
    catf::test::expect_error<cp::PredictorError>([&] { ci::load_module(*fresh, bytes, "m.catf"); },
                                                  {"m.catf", first, what});
  };
  refused(forged_weights(c, [](const torch::Tensor& t) { return t.fill_(std::nan("")); }), "NaN or an infinity");
  refused(forged_weights(c, [](const torch::Tensor& t) { return t.fill_(INFINITY); }), "NaN or an infinity");
  // Every element the same memory (stride 0): libtorch cannot train it in place.
  refused(forged_weights(c, [](const torch::Tensor& t) { return t.flatten()[0].expand(t.sizes()); }), "not a dense array");
  // The model's own weights load.
  auto fresh = ci::make_net(c);
  ci::load_module(*fresh, ci::save_module(*net), "m.catf");
}
TEST(PredictorNetworks, OptimiserStateRoundTripsAndUnreadableBytesAreRefusedByName) {
  const cp::ModelConfig c = catf::test::tiny_config(cp::ModelKind::Tf);
  torch::manual_seed(3);
  auto net = ci::make_net(c);
  const cp::Features f = catf::test::arc_features(cp::FeatureSpec::of(c, true), 4, 1);
  ci::BatchBuilder builder;
  torch::optim::Adam opt(net->parameters(), torch::optim::AdamOptions(1e-3));
  for (int step = 0; step < 2; ++step) {
    opt.zero_grad();
    ci::compute_loss(*net, catf::test::make_batch(f, builder, 4), {}).total.backward();
    opt.step();
  }
  ASSERT_FALSE(opt.state().empty());
  torch::optim::Adam fresh(net->parameters(), torch::optim::AdamOptions(1e-3));
  ci::load_optimizer(fresh, ci::save_optimizer(opt), "m.catf.resume");
  ASSERT_EQ(fresh.state().size(), opt.state().size());
  for (const auto& [key, state] : opt.state()) {
    ASSERT_EQ(fresh.state().count(key), 1u) << key;
    const auto& a = static_cast<const torch::optim::AdamParamState&>(*state);
    const auto& b = static_cast<const torch::optim::AdamParamState&>(*fresh.state().at(key));
    EXPECT_EQ(a.step(), b.step());
    EXPECT_TRUE(a.exp_avg().equal(b.exp_avg()));
    EXPECT_TRUE(a.exp_avg_sq().equal(b.exp_avg_sq()));
  }
  catf::test::expect_error<cp::PredictorError>([&] { ci::load_optimizer(fresh, "not an archive", "m.catf.resume"); },
                                                {"m.catf.resume", "cannot restore the optimiser"});
}
