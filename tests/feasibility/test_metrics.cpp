// r_o,K, minADE_K / minFDE_K and the NLL against values computed by hand.
#include <gtest/gtest.h>

#include <cmath>

#include "catf/feasibility/metrics.h"
#include "feasibility_test_support.h"

namespace {

using catf::feasibility::parse_ground_truth;
using catf::feasibility::parse_predictions;
using catf::feasibility::Predictions;
using catf::map::Point;

// On the square [0,10]^2:
//  agent A (H=3): h0 c=0.7 (1,1) (10,5) (11,2): 1 off (the edge point (10,5) is drivable)
//                 h1 c=0.3 (1,1) (12,1) (13,1): 2 off
//  agent B (H=2): h0 c=0.2 (5,5) (5,5): 0 off; h1 c=0.5 (-1,5) (5,5): 1 off; h2 c=0.3 (-1,-1) (-2,-2): 2 off
const char* kPred =
    "scene_id,agent_id,mode,confidence,step,x,y\n"
    "s,A,0,0.7,1,1,1\ns,A,0,0.7,2,10,5\ns,A,0,0.7,3,11,2\n"
    "s,A,1,0.3,1,1,1\ns,A,1,0.3,2,12,1\ns,A,1,0.3,3,13,1\n"
    "s,B,0,0.2,1,5,5\ns,B,0,0.2,2,5,5\n"
    "s,B,1,0.5,1,-1,5\ns,B,1,0.5,2,5,5\n"
    "s,B,2,0.3,1,-1,-1\ns,B,2,0.3,2,-2,-2\n";
// Truth: A (1,1) (10,5) (3,2) all available; B (5,5) (6,5) with step 2 unavailable.
const char* kTruth =
    "scene_id,agent_id,step,x,y,avail\n"
    "s,B,1,5,5,1\ns,B,2,6,5,0\n"
    "s,A,1,1,1,1\ns,A,2,10,5,1\ns,A,3,3,2,1\n";

class HandComputed : public ::testing::Test {
 protected:
  catf::map::GridIndex index = catf::map::GridIndex::build(catf::test::square_map());
  Predictions pred = parse_predictions(kPred, "pred.csv");
  catf::feasibility::GroundTruth truth = parse_ground_truth(kTruth, "truth.csv");
};

TEST_F(HandComputed, OffroadRateIsEquation12) {
  const auto r1 = catf::feasibility::offroad_rate(index, pred, 1);
  EXPECT_EQ(r1.agents, 2u);
  EXPECT_EQ(r1.hypotheses, 2u);
  EXPECT_EQ(r1.waypoints, 5u);  // A h0 (3) + B h1 (2)
  EXPECT_EQ(r1.offroad_waypoints, 2u);
  EXPECT_DOUBLE_EQ(r1.rate, 2.0 / 5.0);
  const auto r2 = catf::feasibility::offroad_rate(index, pred, 2);
  EXPECT_EQ(r2.waypoints, 10u);  // A h0 h1, B h1 h2
  EXPECT_EQ(r2.offroad_waypoints, 6u);
  EXPECT_DOUBLE_EQ(r2.rate, 0.6);
  const auto r3 = catf::feasibility::offroad_rate(index, pred, 3);  // A capped at 2
  EXPECT_EQ(r3.hypotheses, 5u);
  EXPECT_EQ(r3.waypoints, 12u);
  EXPECT_EQ(r3.offroad_waypoints, 6u);
  EXPECT_DOUBLE_EQ(r3.rate, 0.5);
  EXPECT_EQ(catf::feasibility::offroad_rate(index, pred, 100).waypoints, 12u);
  // Per agent and per step (K = 3).
  ASSERT_EQ(r3.per_agent.size(), 2u);
  EXPECT_EQ(r3.per_agent[0].hypotheses, 2u);
  EXPECT_EQ(r3.per_agent[0].waypoints, 6u);
  EXPECT_EQ(r3.per_agent[0].offroad, 3u);
  EXPECT_EQ(r3.per_agent[1].offroad, 3u);
  EXPECT_EQ(r3.step_waypoints, (std::vector<std::size_t>{5, 5, 2}));
  EXPECT_EQ(r3.step_offroad, (std::vector<std::size_t>{2, 2, 2}));
  EXPECT_EQ(r3.obstacle_waypoints, 0u);
  // Threads give the same answer.
  catf::feasibility::CheckOptions two;
  two.threads = 2;
  EXPECT_EQ(catf::feasibility::offroad_rate(index, pred, 3, two).offroad_waypoints, 6u);
}

TEST_F(HandComputed, MostConfidentIsStableOnTies) {
  const Predictions tie = parse_predictions(
      "scene_id,agent_id,mode,confidence,step,x,y\ns,a,0,0.25,1,0,0\ns,a,1,0.5,1,0,0\ns,a,2,0.25,1,0,0\n", "t.csv");
  std::vector<std::size_t> top;
  catf::feasibility::most_confident(tie.agents[0], 3, top);
  EXPECT_EQ(top, (std::vector<std::size_t>{1, 0, 2}));
  catf::feasibility::most_confident(tie.agents[0], 2, top);
  EXPECT_EQ(top, (std::vector<std::size_t>{1, 0}));
}

TEST_F(HandComputed, MinAdeFdeWithL5kitAvailability) {
  const auto match = catf::feasibility::match_truth(pred, truth);
  EXPECT_EQ(match, (std::vector<std::size_t>{1, 0}));
  // A: h0 ADE 8/3, FDE 8; h1 ADE (sqrt(20) + sqrt(101))/3, FDE sqrt(101).
  // B (step 2 unavailable: its error is 0 and still counts in the mean; FDE at step 1, where the
  // truth ends): h0 0/0, h1 3/6, h2 sqrt(72)/2 / sqrt(72).
  const auto m1 = catf::feasibility::displacement_metrics(pred, truth, match, 1);  // A h0, B h1
  EXPECT_DOUBLE_EQ(m1.min_ade, (8.0 / 3.0 + 3.0) / 2.0);
  EXPECT_DOUBLE_EQ(m1.min_fde, (8.0 + 6.0) / 2.0);
  const auto m2 = catf::feasibility::displacement_metrics(pred, truth, match, 2);  // B: h1, h2
  EXPECT_DOUBLE_EQ(m2.min_ade, (8.0 / 3.0 + 3.0) / 2.0);
  const auto m3 = catf::feasibility::displacement_metrics(pred, truth, match, 3);  // B h0
  EXPECT_DOUBLE_EQ(m3.min_ade, (8.0 / 3.0 + 0.0) / 2.0);
  EXPECT_DOUBLE_EQ(m3.min_fde, 4.0);
  EXPECT_EQ(m3.agents, 2u);

  const Point h[] = {{0, 0}, {3, 4}}, g[] = {{0, 0}, {0, 0}};
  EXPECT_DOUBLE_EQ(catf::feasibility::displacement_error_mean(h, g, nullptr, 2), 2.5);
  EXPECT_DOUBLE_EQ(catf::feasibility::displacement_error_final(h, g, nullptr, 2), 5.0);
  // The truth ends early: FDE where it ends (step 1: 0 m here; l5kit would say 0 for step 2).
  const Point h3[] = {{1, 0}, {3, 4}};
  const std::uint8_t last_missing[] = {1, 0}, none[] = {0, 0};
  EXPECT_DOUBLE_EQ(catf::feasibility::displacement_error_final(h3, g, last_missing, 2), 1.0);
  EXPECT_DOUBLE_EQ(catf::feasibility::displacement_error_final(h3, g, none, 2), 0.0);
}

TEST_F(HandComputed, NegMultiLogLikelihoodMatchesTheDirectFormula) {
  const auto match = catf::feasibility::match_truth(pred, truth);
  // Direct: -log sum_k c_k exp(-1/2 sum_t avail_t |d|^2), no log-sum-exp.
  const double a = -std::log(0.7 * std::exp(-0.5 * 64.0) + 0.3 * std::exp(-0.5 * (20.0 + 101.0)));
  const double b = -std::log(0.2 * std::exp(0.0) + 0.5 * std::exp(-0.5 * 36.0) + 0.3 * std::exp(-0.5 * 72.0));
  EXPECT_NEAR(catf::feasibility::mean_neg_multi_log_likelihood(pred, truth, match), (a + b) / 2.0, 1e-12);

  // Where the direct formula underflows, log-sum-exp does not: sq errors 2000 and 2002.
  const Point g[] = {{0, 0}};
  const Point hyps[] = {{std::sqrt(2000.0), 0}, {std::sqrt(2002.0), 0}};
  const double c[] = {0.5, 0.5};
  EXPECT_NEAR(catf::feasibility::neg_multi_log_likelihood(hyps, c, 2, g, nullptr, 1),
              1000.0 - std::log(0.5 + 0.5 * std::exp(-1.0)), 1e-9);
  // A hypothesis of confidence 0 contributes nothing, however close it is.
  const Point near_far[] = {{0, 0}, {3, 0}};
  const double c01[] = {0.0, 1.0};
  EXPECT_NEAR(catf::feasibility::neg_multi_log_likelihood(near_far, c01, 2, g, nullptr, 1), 4.5, 1e-12);
  // Unavailable steps do not count.
  const Point g2[] = {{0, 0}, {100, 100}};
  const Point h2[] = {{1, 0}, {0, 0}};
  const double one[] = {1.0};
  const std::uint8_t avail[] = {1, 0};
  EXPECT_NEAR(catf::feasibility::neg_multi_log_likelihood(h2, one, 1, g2, avail, 2), 0.5, 1e-12);
}

TEST_F(HandComputed, EvaluateGivesEverythingForK136) {
  const auto e = catf::feasibility::evaluate(index, pred, truth);
  ASSERT_EQ(e.at_k.size(), 3u);
  EXPECT_EQ(e.agents, 2u);
  EXPECT_EQ(e.hypotheses, 5u);
  EXPECT_DOUBLE_EQ(e.at_k[0].offroad.rate, 0.4);
  EXPECT_DOUBLE_EQ(e.at_k[1].offroad.rate, 0.5);
  EXPECT_DOUBLE_EQ(e.at_k[2].offroad.rate, 0.5);
  EXPECT_DOUBLE_EQ(e.at_k[2].displacement.min_ade, 4.0 / 3.0);
  EXPECT_GT(e.neg_multi_log_likelihood, 0.0);
}

TEST_F(HandComputed, MatchingErrorsNameBothFiles) {
  using catf::test::expect_error;
  const auto missing = parse_ground_truth("scene_id,agent_id,step,x,y\ns,A,1,0,0\ns,A,2,0,0\ns,A,3,0,0\n", "gt.csv");
  expect_error([&] { catf::feasibility::match_truth(pred, missing); }, {"pred.csv: line 8", "'B'", "gt.csv"});
  const auto short_h = parse_ground_truth("scene_id,agent_id,step,x,y\ns,A,1,0,0\ns,B,1,0,0\ns,B,2,0,0\n", "gt.csv");
  expect_error([&] { catf::feasibility::match_truth(pred, short_h); }, {"pred.csv: line 2", "3 steps", "1 in gt.csv"});
  const auto extra = parse_ground_truth(std::string(kTruth) + "s,C,1,0,0,1\n", "gt.csv");
  expect_error([&] { catf::feasibility::match_truth(pred, extra); }, {"gt.csv: line 7", "'C'", "no prediction"});
}

}  // namespace
