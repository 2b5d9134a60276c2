// The training losses (losses.h) on tensors: values by hand and against the feasibility part, gradients.
#include <gtest/gtest.h>

#include <cmath>

#include "catf/feasibility/losses.h"
#include "catf/feasibility/metrics.h"
#include "catf/map/grid_index.h"
#include "losses.h"
#include "nn/batch_builder.h"
#include "nn/net.h"
#include "predictor/nn_test_support.h"
#include "predictor/predictor_test_support.h"

namespace cp = catf::predictor;
namespace ci = catf::predictor::internal;
using torch::Tensor;
using catf::test::make_batch;

namespace {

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
