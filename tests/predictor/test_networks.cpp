// The networks and losses directly (libtorch): loss values by hand, the causal mask, incremental
// decoding, CATF_l's projection, overfitting a tiny batch, determinism, save and load.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numeric>

#include "catf/feasibility/losses.h"
#include "catf/feasibility/metrics.h"
#include "catf/map/grid_index.h"
#include "catf/predictor/predictor.h"
#include "checkpoint.h"
#include "forecast.h"
#include "losses.h"
#include "nn.h"
#include "coverage.h"
#include "predictor/predictor_test_support.h"
#include "test_support.h"

namespace cp = catf::predictor;
namespace ci = catf::predictor::internal;
using torch::Tensor;

namespace {

ci::Batch make_batch(const cp::Features& f, ci::BatchBuilder& builder, std::size_t n, bool future = true) {
  std::vector<std::size_t> rows(n);
  for (std::size_t i = 0; i < n; ++i) rows[i] = i;
  return builder.build(f, rows.data(), n, future);
}

double max_abs_diff(const Tensor& a, const Tensor& b) { return (a - b).abs().max().item<double>(); }

// A transformer of configuration c, initialised from `seed`, in evaluation mode (null if c is
// not a transformer).
std::shared_ptr<ci::NetImpl> eval_transformer(const cp::ModelConfig& c, std::uint64_t seed, ci::TransformerNetImpl*& net) {
  torch::manual_seed(seed);
  auto base = ci::make_net(c);
  net = dynamic_cast<ci::TransformerNetImpl*>(base.get());
  if (net) net->eval();
  return base;
}

}  // namespace

TEST(PredictorLosses, NllMatchesHandComputationAndL5kit) {
  // K = 2, H = 2. Hypothesis 0 is exact, hypothesis 1 is 1 m off at both steps; confidences 0.7 / 0.3.
  const Tensor gt = torch::tensor({0.0f, 0.0f, 1.0f, 0.0f}).view({1, 2, 2});
  const Tensor traj = torch::tensor({0.0f, 0.0f, 1.0f, 0.0f, 1.0f, 0.0f, 1.0f, 1.0f}).view({1, 2, 2, 2});
  const Tensor logits = torch::log(torch::tensor({0.7f, 0.3f})).view({1, 2});
  const Tensor avail = torch::ones({1, 2});
  const double hand = -std::log(0.7 * std::exp(0.0) + 0.3 * std::exp(-0.5 * 2.0));  // 0.210275...
  EXPECT_NEAR(ci::nll_loss(traj, logits, gt, avail).item<double>(), hand, 1e-6);
  EXPECT_NEAR(hand, 0.2102720, 1e-6);
  // The feasibility part's l5kit neg_multi_log_likelihood on the same inputs.
  const catf::map::Point hyp[4] = {{0, 0}, {1, 0}, {1, 0}, {1, 1}}, truth[2] = {{0, 0}, {1, 0}};
  const double conf[2] = {0.7, 0.3};
  EXPECT_NEAR(catf::feasibility::neg_multi_log_likelihood(hyp, conf, 2, truth, nullptr, 2), hand, 1e-12);
  // An unavailable step counts for nothing: only step 0 (where hypothesis 1 is 1 m off in x).
  const Tensor half = torch::tensor({1.0f, 0.0f}).view({1, 2});
  EXPECT_NEAR(ci::nll_loss(traj, logits, gt, half).item<double>(), -std::log(0.7 + 0.3 * std::exp(-0.5)), 1e-6);
  // Far-off hypotheses do not underflow (log-sum-exp with the best mode).
  const Tensor far = traj + 40.0f;  // each hypothesis off by ~40 m per axis
  const double v = ci::nll_loss(far, logits, gt, avail).item<double>();
  EXPECT_TRUE(std::isfinite(v));
  const double e0 = 4 * 40.0 * 40.0;                      // hypothesis 0: 40 m off in x and y at both steps
  const double e1 = 2 * (41.0 * 41.0 + 40.0 * 40.0);     // hypothesis 1: (41, 40) and (40, 41) off
  const double m = std::max(std::log(0.7) - 0.5 * e0, std::log(0.3) - 0.5 * e1);
  const double ref = -(m + std::log(std::exp(std::log(0.7) - 0.5 * e0 - m) + std::exp(std::log(0.3) - 0.5 * e1 - m)));
  EXPECT_NEAR(v, ref, 1e-3 * ref);
}

// The drivable square [0, 10]^2, its index and its signed distance field at 5 cm.
struct SquareField {
  catf::map::GridIndex index;
  catf::feasibility::SignedDistanceField sdf;
  std::vector<const catf::feasibility::SignedDistanceField*> sdfs() const { return {&sdf}; }
};

SquareField square_field() {
  catf::map::DrivableMap map;
  catf::map::Polygon sq;
  sq.outer = {{0, 0}, {10, 0}, {10, 10}, {0, 10}};
  catf::map::add_polygon(map, sq);
  catf::map::GridIndex index = catf::map::GridIndex::build(map);
  catf::feasibility::SdfOptions so;
  so.resolution = 0.05;
  auto sdf = catf::feasibility::SignedDistanceField::build(index, so);
  return {std::move(index), std::move(sdf)};
}

TEST(PredictorLosses, OffroadSurrogateValuesAndGradient) {
  // Drivable: the square [0, 10]^2. A hypothesis point 2 m right of it, in map frame, through an
  // agent at (5, 5) heading +90 degrees: agent-frame (0, -7) is map (12, 5).
  const SquareField square = square_field();
  const catf::map::GridIndex& index = square.index;
  const std::vector<const catf::feasibility::SignedDistanceField*> sdfs = square.sdfs();
  Tensor traj = torch::tensor({0.0f, -7.0f, 0.0f, 0.0f}).view({1, 1, 2, 2}).set_requires_grad(true);
  const Tensor pose = torch::tensor({5.0f, 5.0f, float(M_PI / 2)}).view({1, 3});
  const Tensor map_pts = ci::to_map_frame(traj, pose);
  EXPECT_NEAR(map_pts[0][0][0].item<double>(), 12.0, 1e-4);
  EXPECT_NEAR(map_pts[0][0][1].item<double>(), 5.0, 1e-4);
  const std::vector<std::uint16_t> ids{0};
  const Tensor lo = ci::offroad_surrogate(traj, pose, ids, sdfs, 0.5);
  // Mean of relu(2 + 0.5) and relu(-5 + 0.5) = 1.25.
  EXPECT_NEAR(lo.item<double>(), 1.25, 0.06);
  lo.sum().backward();
  const Tensor g = traj.grad();
  // d/d(agent y) of the hinge at map (12, 5): map x = 5 - agent y, so the gradient is -(1/2) * (+1) in y.
  EXPECT_NEAR(g[0][0][0][0].item<double>(), 0.0, 0.05);
  EXPECT_NEAR(g[0][0][0][1].item<double>(), -0.5, 0.05);
  EXPECT_NEAR(g[0][0][1][0].item<double>(), 0.0, 1e-9);  // inside, beyond the margin: no gradient
  EXPECT_NEAR(g[0][0][1][1].item<double>(), 0.0, 1e-9);
  // The exact L_o of eq. 7 for the same two waypoints: one is off-road.
  const catf::map::Point w[2] = {{12, 5}, {5, 5}};
  EXPECT_NEAR(catf::feasibility::offroad_loss_exact(index, w, 2), std::exp(1.0), 1e-12);
}

TEST(PredictorLosses, OffroadSurrogateLeavesTheAgentsOwnPlaceAlone) {
  // The square [0, 10]^2 is drivable; an agent at (5, 5) heading +90 degrees, so agent-frame
  // (0, -7) is map (12, 5), 2 m off the road, and (0, -9) is map (14, 5), 4 m off.
  const SquareField square = square_field();
  const std::vector<const catf::feasibility::SignedDistanceField*> sdfs = square.sdfs();
  Tensor traj = torch::tensor({0.0f, -7.0f, 0.0f, -9.0f}).view({1, 1, 2, 2}).set_requires_grad(true);
  const Tensor pose = torch::tensor({5.0f, 5.0f, float(M_PI / 2)}).view({1, 3});
  const std::vector<std::uint16_t> ids{0};
  // Two history states: an observed one at agent (0, -6.5), half a metre from the first waypoint,
  // and an unobserved one at (0, -9), on the second.
  Tensor history = torch::zeros({1, 2, cp::kStateSize});
  history[0][0][1] = -6.5f;
  history[0][0][cp::kStateSize - 1] = 1.0f;
  history[0][1][1] = -9.0f;
  const double paper = ci::offroad_surrogate(traj, pose, ids, sdfs, 0.5).item<double>();
  EXPECT_NEAR(paper, (2.5 + 4.5) / 2, 0.06);
  EXPECT_NEAR(ci::offroad_surrogate(traj, pose, ids, sdfs, 0.5, history, 0.0).item<double>(), paper, 1e-9);
  // Radius 1 m: the first waypoint is the agent's own place; the second still counts, since the
  // state on it was not observed.
  const Tensor own = ci::offroad_surrogate(traj, pose, ids, sdfs, 0.5, history, 1.0);
  EXPECT_NEAR(own.item<double>(), 4.5 / 2, 0.06);
  own.sum().backward();
  const Tensor g = traj.grad();
  EXPECT_NEAR(g[0][0][0][1].item<double>(), 0.0, 1e-9);   // no pull from the own place
  EXPECT_NEAR(g[0][0][1][1].item<double>(), -0.5, 0.05);  // the other still pulled towards the road
  // Observed, the second state clears its waypoint too.
  history[0][1][cp::kStateSize - 1] = 1.0f;
  EXPECT_NEAR(ci::offroad_surrogate(traj, pose, ids, sdfs, 0.5, history, 1.0).item<double>(), 0.0, 1e-9);
}

TEST(PredictorLosses, MtpPicksTheClosestModeAndEq9Weights) {
  const Tensor gt = torch::tensor({1.0f, 0.0f, 2.0f, 0.0f}).view({1, 2, 2});
  // Mode 1 is the closest (0.1 m off), mode 0 is 3 m off.
  const Tensor traj = torch::tensor({1.0f, 3.0f, 2.0f, 3.0f, 1.0f, 0.1f, 2.0f, 0.1f}).view({1, 2, 2, 2});
  const Tensor logits = torch::zeros({1, 2});
  const Tensor avail = torch::ones({1, 2});
  // smooth L1 of 0.1 is 0.5 * 0.01 = 0.005 per step (y only), mean over steps 0.005; CE of a uniform pair log 2.
  EXPECT_NEAR(ci::mtp_loss(traj, logits, gt, avail).item<double>(), 0.005 + std::log(2.0), 1e-6);
  EXPECT_NEAR(ci::mse_loss(traj.narrow(1, 1, 1), gt, avail).item<double>(), 0.01 / 2, 1e-7);

  // Eq. 9 with sigma = 1: L_c + log 2 (no off-road term).
  cp::ModelConfig c = catf::test::tiny_config(cp::ModelKind::Tf);
  torch::manual_seed(3);
  auto net = ci::make_net(c);
  const cp::Features f = catf::test::arc_features(cp::FeatureSpec::of(c, true), 4, 1);
  ci::BatchBuilder builder;
  const ci::Batch b = make_batch(f, builder, 4);
  const ci::LossTerms t = ci::compute_loss(*net, b, {});
  EXPECT_NEAR(t.total.item<double>(), t.nll.item<double>() + std::log(2.0), 1e-4);
  EXPECT_FALSE(t.offroad.defined());
}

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

TEST(PredictorNetworks, CoverageChoosesTheBestSingleGuessFirstAndKeepsParkedCarsInPlace) {
  // Straight hypotheses of 10 steps ending at x = ends[m] (mean displacement between two of them
  // = 0.55 x the difference of their ends). Two near each other (.3, .3) beat the likeliest one
  // far away (.4) as the first output: the mixture's expected distance to them is smaller.
  auto straight = [](const std::vector<float>& ends) {
    Tensor t = torch::zeros({1, static_cast<std::int64_t>(ends.size()), 10, 2});
    for (std::size_t m = 0; m < ends.size(); ++m)
      for (int h = 0; h < 10; ++h) t[0][static_cast<std::int64_t>(m)][h][0] = ends[m] * (h + 1) / 10.0f;
    return t;
  };
  auto logits_of = [](const std::vector<double>& p) {
    Tensor l = torch::zeros({1, static_cast<std::int64_t>(p.size())});
    for (std::size_t m = 0; m < p.size(); ++m) l[0][static_cast<std::int64_t>(m)] = std::log(p[m]);
    return l;
  };
  const std::vector<double> q = {0.5, 0.3, 0.2};
  const ci::NetOutput out = ci::select_modes_by_coverage({straight({0.0f, 0.5f, 40.0f}), logits_of({0.3, 0.3, 0.4})}, 3, 0.0, q);
  ASSERT_EQ(out.traj.sizes(), (std::vector<std::int64_t>{1, 3, 10, 2}));
  // Expected distances: 8.88 from 0, 8.77 from 0.5 (nearer 40), 13.1 from 40.
  EXPECT_NEAR(out.traj[0][0][9][0].item<double>(), 0.5, 1e-6);
  EXPECT_NEAR(out.traj[0][1][9][0].item<double>(), 40.0, 1e-6);  // then the far one, then the rest
  EXPECT_NEAR(out.traj[0][2][9][0].item<double>(), 0.0, 1e-6);
  for (int t = 0; t < 3; ++t) EXPECT_NEAR(out.logits[0][t].exp().item<double>(), q[static_cast<std::size_t>(t)], 1e-6);
  // A stopped car: staying (.45) or starting at three speeds (.2, .2, .15). Uncapped, the first
  // output is a compromise that starts; capped at 2 m it stays, the dense group winning.
  const Tensor stop = straight({0.0f, 6.0f, 8.0f, 10.0f});
  const Tensor stop_logits = logits_of({0.45, 0.2, 0.2, 0.15});
  EXPECT_NEAR(ci::select_modes_by_coverage({stop, stop_logits}, 2, 0.0, {}).traj[0][0][9][0].item<double>(), 6.0, 1e-6);
  const ci::NetOutput capped = ci::select_modes_by_coverage({stop, stop_logits}, 2, 2.0, {});
  EXPECT_NEAR(capped.traj[0][0][9][0].item<double>(), 0.0, 1e-6);
  // Without rank confidences: linear in the rank, summing to 1.
  EXPECT_NEAR(capped.logits[0][0].exp().item<double>(), 2.0 / 3.0, 1e-6);
  EXPECT_NEAR(capped.logits[0][1].exp().item<double>(), 1.0 / 3.0, 1e-6);
  EXPECT_THROW(ci::select_modes_by_coverage({stop, stop_logits}, 5, 2.0, {}), cp::PredictorError);
}

TEST(PredictorNetworks, CoverageCapsOnlyTheStoppedAgentsWhenAskedTo) {
  // Two agents with the same hypotheses: one stopped at t (0.3 m/s), one moving (0.5 m/s, the
  // threshold itself). Each history state: x, y, vx, vy, sin, cos, avail.
  ci::Batch b;
  b.history = torch::zeros({2, 3, 7});
  b.history[0][2][2] = 0.3f;
  b.history[1][2][3] = 0.5f;
  cp::ModelConfig c;
  EXPECT_EQ(ci::coverage_caps(b, c), (std::vector<double>{2.0, 2.0}));  // by default, merge_radius for all
  c.coverage_cap_moving = 0.0;
  EXPECT_EQ(ci::coverage_caps(b, c), (std::vector<double>{2.0, 0.0}));
  c.stationary_speed = 0.6;
  EXPECT_EQ(ci::coverage_caps(b, c), (std::vector<double>{2.0, 2.0}));
  // With those caps the stopped agent stays and the moving one takes the compromise.
  auto straight = [](const std::vector<float>& ends) {
    Tensor t = torch::zeros({2, static_cast<std::int64_t>(ends.size()), 10, 2});
    for (std::int64_t a = 0; a < 2; ++a)
      for (std::size_t m = 0; m < ends.size(); ++m)
        for (int h = 0; h < 10; ++h) t[a][static_cast<std::int64_t>(m)][h][0] = ends[m] * (h + 1) / 10.0f;
    return t;
  };
  const Tensor logits = torch::log(torch::tensor({0.45, 0.2, 0.2, 0.15}, torch::kFloat)).repeat({2, 1});
  const ci::NetOutput out = ci::select_modes_by_coverage({straight({0.0f, 6.0f, 8.0f, 10.0f}), logits}, 2, {2.0, 0.0}, {});
  EXPECT_NEAR(out.traj[0][0][9][0].item<double>(), 0.0, 1e-6);
  EXPECT_NEAR(out.traj[1][0][9][0].item<double>(), 6.0, 1e-6);
  EXPECT_THROW(ci::select_modes_by_coverage({straight({0.0f, 6.0f}), logits.narrow(1, 0, 2)}, 1, std::vector<double>{2.0}, {}),
               cp::PredictorError);
  c.coverage_cap_moving = -0.5;
  EXPECT_THROW(cp::validate(c), cp::PredictorError);
}

TEST(PredictorNetworks, RankConfidencesCountTheClosestRankSmoothedAndNonIncreasing) {
  // Three ranks, eight samples of 2-step futures at the origin; the hypotheses of rank r sit at
  // distance 1 + r, except where a sample makes another rank the closest.
  cp::FeatureSpec spec;
  spec.future = 2;
  cp::Features f;
  f.spec = spec;
  f.count = 8;
  f.future.assign(8 * 2 * 2, 0.0f);
  f.future_avail.assign(8 * 2, 1);
  std::vector<float> xy(8 * 3 * 2 * 2, 0.0f);
  const std::vector<int> closest = {0, 0, 0, 2, 2, 1, 0, 0};  // rank 2 wins twice, rank 1 once
  for (std::size_t i = 0; i < 8; ++i)
    for (std::size_t r = 0; r < 3; ++r)
      for (std::size_t t = 0; t < 2; ++t)
        xy[((i * 3 + r) * 2 + t) * 2] = static_cast<int>(r) == closest[i] ? 0.5f : 1.0f + static_cast<float>(r);
  const std::vector<double> q = ci::rank_confidences(f, xy, 3, 2);
  // (1 + wins) / (8 + 3): 6/11, 2/11, 3/11 -> ranks 1 and 2 pooled to 2.5/11 each.
  ASSERT_EQ(q.size(), 3u);
  EXPECT_NEAR(q[0], 6.0 / 11.0, 1e-12);
  EXPECT_NEAR(q[1], 2.5 / 11.0, 1e-12);
  EXPECT_NEAR(q[2], 2.5 / 11.0, 1e-12);
  // A missing step does not count; no step at all is an error.
  f.future_avail.assign(8 * 2, 0);
  EXPECT_THROW(ci::rank_confidences(f, xy, 3, 2), cp::PredictorError);
  // Rank confidences in a configuration: round trip, and refused when they rise or miscount.
  cp::ModelConfig c = catf::test::tiny_config(cp::ModelKind::Catf);
  c.decoder = "queries";
  c.mode_selection = "coverage";
  c.modes = 3;
  c.rank_confidences = q;
  const cp::ModelConfig back = cp::config_from_text(cp::to_text(c), "test");
  EXPECT_EQ(back.mode_selection, "coverage");
  ASSERT_EQ(back.rank_confidences.size(), 3u);
  for (std::size_t t = 0; t < 3; ++t) EXPECT_DOUBLE_EQ(back.rank_confidences[t], q[t]);
  EXPECT_NE(cp::to_json(c).find("\"rank_confidences\":[0.54"), std::string::npos);
  c.rank_confidences = {0.2, 0.5, 0.3};
  EXPECT_THROW(cp::validate(c), cp::PredictorError);
  c.rank_confidences = {0.5, 0.5};
  EXPECT_THROW(cp::validate(c), cp::PredictorError);
  c.rank_confidences = {};
  c.decoder = "autoregressive";
  EXPECT_THROW(cp::validate(c), cp::PredictorError);
}

TEST(PredictorConfig, CalibrationSettingsAreOneKeyALine) {
  const cp::ModelConfig c = catf::test::tiny_config(cp::ModelKind::Catf);
  EXPECT_DOUBLE_EQ(cp::with_selection(c, {"merge_radius=3.5"}).merge_radius, 3.5);
  EXPECT_THROW(cp::with_selection(c, {"dropout=0.5"}), cp::PredictorError);
  // A line break would carry another key past the list of what calibration may set.
  EXPECT_THROW(cp::with_selection(c, {"merge_radius=2\ndropout=0.5"}), cp::PredictorError);
  EXPECT_THROW(cp::with_selection(c, {"merge_radius=2\rdropout=0.5"}), cp::PredictorError);
}

TEST(PredictorNetworks, ResNet50IsTheL5kitBaselinesBackbone) {
  // He et al.'s ResNet-50 without its classifier: torchvision's 25,557,032 parameters less the
  // 2048 x 1000 + 1000 of the fully connected layer; 2048 features.
  ci::Backbone b("resnet50");
  std::int64_t n = 0;
  for (const Tensor& p : b->parameters()) n += p.numel();
  EXPECT_EQ(n, 23508032);
  EXPECT_EQ(b->features(), 2048);
  b->eval();
  torch::NoGradGuard no_grad;
  EXPECT_EQ(b->forward(torch::zeros({2, 3, 64, 64})).sizes(), (std::vector<std::int64_t>{2, 2048}));
  // `--kind resnet50` is the raster CNN; the paper preset's backbone is ResNet-50.
  EXPECT_EQ(cp::parse_kind("resnet50"), cp::ModelKind::RasterCnn);
  EXPECT_EQ(cp::make_config(cp::ModelKind::RasterCnn, "paper").backbone, "resnet50");
  EXPECT_EQ(cp::make_config(cp::ModelKind::RasterCnn, "cpu").backbone, "resnet_tiny");
}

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

TEST(PredictorNetworks, CutHistoriesBlankTheOldestStatesOnly) {
  cp::ModelConfig c = catf::test::tiny_config(cp::ModelKind::Tf);  // history 4: 5 states
  const cp::Features f = catf::test::arc_features(cp::FeatureSpec::of(c, true), 64, 2);
  ci::BatchBuilder builder;
  std::vector<std::size_t> rows(64);
  std::iota(rows.begin(), rows.end(), std::size_t{0});
  const ci::Batch b = builder.build(f, rows.data(), 64, true);
  const Tensor before = b.history.clone();
  builder.cut_histories(0.5, 7, 64);
  int cut = 0;
  for (std::int64_t i = 0; i < 64; ++i) {
    const Tensor observed = b.history[i].select(1, 6);  // the observed flags, oldest first
    const std::int64_t blank = (observed == 0).sum().item<std::int64_t>();
    EXPECT_LT(blank, 5) << "row " << i << ": the present state is never cut";
    if (blank == 0) {
      EXPECT_EQ(max_abs_diff(b.history[i], before[i]), 0.0);
      continue;
    }
    ++cut;
    EXPECT_EQ(b.history[i].narrow(0, 0, blank).abs().sum().item<double>(), 0.0);     // the oldest ones, zeros
    EXPECT_EQ(max_abs_diff(b.history[i].narrow(0, blank, 5 - blank), before[i].narrow(0, blank, 5 - blank)), 0.0);
  }
  EXPECT_GT(cut, 16);  // about half of 64
  EXPECT_LT(cut, 48);
  // The same seed cuts the same rows.
  const Tensor once = b.history.clone();
  builder.build(f, rows.data(), 64, true);
  builder.cut_histories(0.5, 7, 64);
  EXPECT_EQ(max_abs_diff(b.history, once), 0.0);
}

// Map crops paint everything outside a rectangle around the agent as beyond the map, in about
// the asked share of rows, the same for the same seed, leaving agents' boxes alone.
TEST(PredictorNetworks, CropMapsPaintTheOutsideOfARectangleButNotAgents) {
  const cp::ModelConfig c = catf::test::tiny_config(cp::ModelKind::Catf);  // a 32 x 32 raster
  cp::Features f = catf::test::arc_features(cp::FeatureSpec::of(c, true), 64, 3);
  const int S = c.raster_size;
  const auto set = [&](std::size_t row, int u, int v, catf::dataset::Rgb col) {
    std::uint8_t* px = f.raster.data() + row * f.raster_bytes() + 3 * static_cast<std::size_t>(v * S + u);
    px[0] = col.r, px[1] = col.g, px[2] = col.b;
  };
  for (std::size_t i = 0; i < f.count; ++i) {
    for (int v = 0; v < S; ++v)
      for (int u = 0; u < S; ++u) set(i, u, v, {70, 70, 70});  // the road's grey everywhere
    set(i, 8, 16, {0, 230, 0});                                   // the agent
    set(i, 31, 0, {40, 120, 255});                                // another car, far ahead and left
  }
  ci::BatchBuilder builder;
  const ci::Batch b = make_batch(f, builder, 64);
  const Tensor before = b.raster.clone();
  builder.crop_maps(0.0, 7, 64, c.raster_resolution);
  EXPECT_EQ(max_abs_diff(b.raster, before), 0.0);
  builder.crop_maps(0.5, 7, 64, c.raster_resolution);
  const Tensor purple = torch::tensor({80.0f, 0.0f, 80.0f}).div(255.0f).view({3, 1});
  int cropped = 0;
  for (std::int64_t i = 0; i < 64; ++i) {
    const Tensor now = b.raster[i].reshape({3, -1}), was = before[i].reshape({3, -1});
    const Tensor changed = (now - was).abs().sum(0) > 0;  // (S*S)
    const std::int64_t n = changed.sum().item<std::int64_t>();
    if (n == 0) continue;
    ++cropped;
    // Every changed pixel is now the unmapped colour; the two agents' pixels are unchanged.
    EXPECT_LT((now.index({torch::indexing::Slice(), changed}) - purple).abs().max().item<float>(), 1e-6f);
    EXPECT_FALSE(changed[16 * S + 8].item<bool>());
    EXPECT_FALSE(changed[0 * S + 31].item<bool>());
  }
  EXPECT_GT(cropped, 16);
  EXPECT_LT(cropped, 48);
  const Tensor once = b.raster.clone();
  make_batch(f, builder, 64);
  builder.crop_maps(0.5, 7, 64, c.raster_resolution);
  EXPECT_EQ(max_abs_diff(b.raster, once), 0.0);
  // The option needs the unmapped colour.
  cp::ModelConfig bad = c;
  bad.map_crop = 0.3;
  EXPECT_THROW(cp::validate(bad), cp::PredictorError);
  bad.unknown_outside_map = true;
  EXPECT_NO_THROW(cp::validate(bad));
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
  // Keys and values are projected to p along the sequence; queries keep the sequence length.
  ci::Attention attn(c.d_model, c.heads, 0.0);
  const Tensor x = torch::randn({5, 11, c.d_model});
  auto [k, v] = attn->keys_values(x, net->projection());
  EXPECT_EQ(k.sizes(), (std::vector<std::int64_t>{5, c.heads, 4, c.d_model / c.heads}));
  EXPECT_EQ(v.sizes(), k.sizes());
  EXPECT_EQ(attn->forward(x, x, {}, net->projection()).sizes(), x.sizes());
  // Without the projection: the full length.
  EXPECT_EQ(attn->keys_values(x, {}).first.size(2), 11);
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

TEST(PredictorNetworks, EveryKindMapsABatchToConfidentHypotheses) {
  for (cp::ModelKind kind : {cp::ModelKind::Catf, cp::ModelKind::CatfLinear, cp::ModelKind::Tf, cp::ModelKind::Mtp,
                             cp::ModelKind::RasterCnn, cp::ModelKind::Trajectron}) {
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
  for (cp::ModelKind kind : {cp::ModelKind::Catf, cp::ModelKind::Tf, cp::ModelKind::Mtp, cp::ModelKind::RasterCnn,
                             cp::ModelKind::Trajectron}) {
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

// The bytes of a's weights with its first parameter replaced by `forged` (same shape).
std::string forged_weights(const cp::ModelConfig& c, const std::function<torch::Tensor(const torch::Tensor&)>& forge) {
  auto net = ci::make_net(c);
  torch::NoGradGuard no_grad;
  torch::Tensor p = net->parameters()[0];
  p.set_(forge(p.detach().clone()));
  return ci::save_module(*net);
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

TEST(PredictorConfig, AFilesConfigurationIsCheckedBeforeANetworkIsBuilt) {
  cp::ModelConfig c = catf::test::tiny_config(cp::ModelKind::Catf);
  std::string text = cp::to_text(c);
  const auto with = [&](const std::string& key, const std::string& value) {
    std::string t = text;
    const std::size_t at = t.find("\n" + key + "=") + 1;
    t.replace(at, t.find('\n', at) - at, key + "=" + value);
    return t;
  };
  catf::test::expect_error<cp::PredictorError>([&] { cp::config_from_text(with("history", "4294967306"), "m.catf"); },
                                                {"m.catf", "history '4294967306' is out of range"});
  // 48 layers of d_model 4096 and ffn 65536: 2.9 x 10^10 weights, refused before any is allocated.
  c.layers = 48;
  c.d_model = 4096;
  c.heads = 8;
  c.ffn = 65536;
  catf::test::expect_error<cp::PredictorError>([&] { ci::make_net(c); }, {"at most 2^30 weights"});
  c = catf::test::tiny_config(cp::ModelKind::Mtp);
  c.mtp_hidden = 2000000000;
  catf::test::expect_error<cp::PredictorError>([&] { ci::make_net(c); }, {"mtp_hidden must be at most 65536"});
  c = catf::test::tiny_config(cp::ModelKind::Mtp);
  c.activation = "a\"b";
  catf::test::expect_error<cp::PredictorError>([&] { cp::validate(c); }, {"is not a name"});
  c.activation = "relu";
  EXPECT_NO_THROW(cp::validate(c));
  const std::string json = cp::to_json(c);
  EXPECT_NE(json.find("\"activation\":\"relu\""), std::string::npos) << json;
}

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

// Predictor::untrained seeds its own initialisation and hands libtorch's global generator back
// as it found it (it once deadlocked on the generator's lock).
TEST(PredictorNetworks, UntrainedIsSeededAndLeavesTheGlobalGeneratorAlone) {
  const cp::ModelConfig c = catf::test::tiny_config(cp::ModelKind::Catf);
  const cp::Features f = catf::test::arc_features(cp::FeatureSpec::of(c, false), 6, 5);
  const auto predict = [&](const cp::Predictor& p) {
    std::vector<float> xy, conf;
    p.predict_agent_frame(f, xy, conf, 4);
    return xy;
  };
  torch::manual_seed(5);
  const float expected = torch::rand({1}).item<float>();
  torch::manual_seed(5);
  const cp::Predictor a = cp::Predictor::untrained(c, 3);
  EXPECT_EQ(torch::rand({1}).item<float>(), expected);
  const cp::Predictor b = cp::Predictor::untrained(c, 3);
  const cp::Predictor other = cp::Predictor::untrained(c, 4);
  EXPECT_EQ(predict(a), predict(b));
  EXPECT_NE(predict(a), predict(other));
  // Rasters drawn with the other colours beyond the map are refused, not predicted from.
  cp::FeatureSpec unmapped = cp::FeatureSpec::of(c, false);
  unmapped.unknown_outside_map = true;
  const cp::Features g = catf::test::arc_features(unmapped, 6, 5);
  catf::test::expect_error<cp::PredictorError>([&] { a.predict(g); }, {"unmapped colour"});
}
