// Choosing the K outputs by coverage (coverage.h) and the rank confidences measured for them (forecast.h).
#include <gtest/gtest.h>

#include <cmath>

#include "catf/predictor/config.h"
#include "coverage.h"
#include "forecast.h"
#include "predictor/predictor_test_support.h"

namespace cp = catf::predictor;
namespace ci = catf::predictor::internal;
using torch::Tensor;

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
  EXPECT_EQ(ci::coverage_caps(ci::moving_at_t(b, c), c), (std::vector<double>{2.0, 2.0}));  // by default, merge_radius for all
  c.coverage_cap_moving = 0.0;
  EXPECT_EQ(ci::coverage_caps(ci::moving_at_t(b, c), c), (std::vector<double>{2.0, 0.0}));
  c.stationary_speed = 0.6;
  EXPECT_EQ(ci::coverage_caps(ci::moving_at_t(b, c), c), (std::vector<double>{2.0, 2.0}));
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

TEST(PredictorNetworks, MedianFirstOutputMinimisesTheExpectedDisplacementOfMovingAgents) {
  // Collinear hypotheses ending at 0, 1 and 10 with weights .3, .3, .4: at every step the
  // geometric median is the weighted median, the middle one's point (the mean would be at 4.3).
  auto straight = [](std::int64_t agents, const std::vector<float>& ends) {
    Tensor t = torch::zeros({agents, static_cast<std::int64_t>(ends.size()), 10, 2});
    for (std::int64_t a = 0; a < agents; ++a)
      for (std::size_t m = 0; m < ends.size(); ++m)
        for (int h = 0; h < 10; ++h) t[a][static_cast<std::int64_t>(m)][h][0] = ends[m] * (h + 1) / 10.0f;
    return t;
  };
  const Tensor one = straight(1, {0.0f, 1.0f, 10.0f}).contiguous();
  std::vector<float> median(20);
  ci::weighted_median_trajectory(one.data_ptr<float>(), {0.3, 0.3, 0.4}, 3, 10, median.data());
  for (int h = 0; h < 10; ++h) {
    EXPECT_NEAR(median[static_cast<std::size_t>(2 * h)], (h + 1) / 10.0, 0.02) << h;
    EXPECT_NEAR(median[static_cast<std::size_t>(2 * h + 1)], 0.0, 1e-6);
  }
  // Off the line, three equal weights at the corners of an equilateral triangle: the centre.
  const std::vector<float> corners = {0.0f, 0.0f, 2.0f, 0.0f, 1.0f, std::sqrt(3.0f)};
  std::vector<float> centre(2);
  ci::weighted_median_trajectory(corners.data(), {1.0, 1.0, 1.0}, 3, 1, centre.data());
  EXPECT_NEAR(centre[0], 1.0, 0.01);
  EXPECT_NEAR(centre[1], 1.0 / std::sqrt(3.0), 0.01);
  // Through coverage, hypotheses fanning out to the triangle's corners: the moving agent's first
  // output is the median (towards the centre), the others hypotheses chosen around it; the
  // stopped one keeps a corner, its medoid.
  Tensor fan = torch::zeros({2, 3, 10, 2});
  for (std::int64_t a = 0; a < 2; ++a)
    for (std::int64_t m = 0; m < 3; ++m)
      for (int h = 0; h < 10; ++h)
        for (int k = 0; k < 2; ++k) fan[a][m][h][k] = corners[static_cast<std::size_t>(2 * m + k)] * (h + 1) / 10.0f;
  ci::CoverageOptions o;
  o.caps = {0.0, 0.0};
  o.median = {0, 1};
  const Tensor logits = torch::zeros({2, 3});
  const ci::NetOutput out = ci::select_modes_by_coverage({fan, logits}, 2, o);
  EXPECT_NEAR(out.traj[0][0][9][1].item<double>(), 0.0, 1e-6);  // a corner on the x axis
  EXPECT_NEAR(out.traj[1][0][9][0].item<double>(), 1.0, 0.01);
  EXPECT_NEAR(out.traj[1][0][9][1].item<double>(), 1.0 / std::sqrt(3.0), 0.01);
  const double second_y = out.traj[1][1][9][1].item<double>();
  EXPECT_TRUE(std::abs(second_y) < 1e-6 || std::abs(second_y - std::sqrt(3.0)) < 1e-5) << second_y;
  // The configuration names it; coverage_options flags the agents at stationary_speed or above.
  cp::ModelConfig c;
  EXPECT_EQ(c.first_output, "medoid");
  c.first_output = "mean";
  EXPECT_THROW(cp::validate(c), cp::PredictorError);
  c.first_output = "median";
  c.confidence_adapt = -1.0;  // the online recalibration's prior: 0 (off) or more
  EXPECT_THROW(cp::validate(c), cp::PredictorError);
  c.confidence_adapt = 10.0;
  EXPECT_NO_THROW(cp::validate(c));
  EXPECT_EQ(cp::config_from_text(cp::to_text(c), "test").confidence_adapt, 10.0);
  ci::Batch b;
  b.history = torch::zeros({2, 3, 7});
  b.history[1][2][2] = 0.5f;
  EXPECT_EQ(ci::coverage_options(b, c).median, (std::vector<char>{0, 1}));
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

TEST(PredictorNetworks, CoverageTemperatureMovesTheFirstOutputBetweenTheLikeliestAndTheMedoid) {
  // Ends at x = 0, 0.5 and 40 m with p = .3, .3, .4: as trained, the pair near each other wins.
  Tensor t = torch::zeros({1, 3, 10, 2});
  const float ends[3] = {0.0f, 0.5f, 40.0f};
  for (int m = 0; m < 3; ++m)
    for (int h = 0; h < 10; ++h) t[0][m][h][0] = ends[m] * (h + 1) / 10.0f;
  const Tensor logits = torch::tensor({std::log(0.3), std::log(0.3), std::log(0.4)}).to(torch::kFloat).reshape({1, 3});
  const auto first_end = [&](double temperature) {
    ci::CoverageOptions o;
    o.caps = {0.0};
    o.temperature = temperature;
    return ci::select_modes_by_coverage({t, logits}, 3, o).traj[0][0][9][0].item<double>();
  };
  EXPECT_NEAR(first_end(1.0), 0.5, 1e-6);
  EXPECT_NEAR(first_end(0.1), 40.0, 1e-6);   // sharpened: the likeliest hypothesis
  EXPECT_NEAR(first_end(100.0), 0.5, 1e-6);  // flattened: the medoid of the three
  cp::ModelConfig c = cp::make_config(cp::ModelKind::Catf, "cpu");
  c.coverage_temperature = 0.0;
  EXPECT_THROW(cp::validate(c), cp::PredictorError);
  c.coverage_temperature = 0.5;
  EXPECT_EQ(cp::config_from_text(cp::to_text(c), "test").coverage_temperature, 0.5);
}
