// The hypothesis filter: soft reweighting, hard dropping, top-K, and r_o,3 falling.
#include <gtest/gtest.h>

#include <cmath>

#include "catf/feasibility/filter.h"
#include "catf/feasibility/metrics.h"
#include "catf/feasibility/obstacles.h"
#include "feasibility_test_support.h"

namespace {

using catf::feasibility::FilterOptions;
using catf::feasibility::FilterReport;
using catf::feasibility::filter_predictions;
using catf::feasibility::parse_predictions;
using catf::feasibility::Predictions;

// Square [0,10]^2. Agent a (H=2): h0 c=0.5 on-road; h1 c=0.3 half off; h2 c=0.2 all off.
// Agent b: h0 c=0.6 all off; h1 c=0.4 on-road.
const char* kPred =
    "scene_id,agent_id,mode,confidence,step,x,y\n"
    "s,a,0,0.5,1,1,1\ns,a,0,0.5,2,2,2\n"
    "s,a,1,0.3,1,1,1\ns,a,1,0.3,2,20,2\n"
    "s,a,2,0.2,1,-1,1\ns,a,2,0.2,2,-2,2\n"
    "s,b,0,0.6,1,-5,5\ns,b,0,0.6,2,-6,5\n"
    "s,b,1,0.4,1,5,5\ns,b,1,0.4,2,6,5\n";

class Filter : public ::testing::Test {
 protected:
  catf::map::GridIndex index = catf::map::GridIndex::build(catf::test::square_map());
  Predictions pred = parse_predictions(kPred, "pred.csv");
  std::vector<std::uint8_t> flags = catf::feasibility::check_waypoints(index, pred);
};

TEST_F(Filter, SoftReweightsByExpOfMinusLambdaTimesOffroadFraction) {
  FilterOptions options;
  options.lambda = 2.0;
  FilterReport report;
  const Predictions out = filter_predictions(pred, flags, options, &report);
  ASSERT_EQ(out.agents.size(), 2u);
  const double w0 = 0.5, w1 = 0.3 * std::exp(-1.0), w2 = 0.2 * std::exp(-2.0), sum = w0 + w1 + w2;
  const auto& a = out.agents[0];
  ASSERT_EQ(a.hypotheses(), 3u);
  EXPECT_NEAR(a.confidences[0], w0 / sum, 1e-15);
  EXPECT_NEAR(a.confidences[1], w1 / sum, 1e-15);
  EXPECT_NEAR(a.confidences[2], w2 / sum, 1e-15);
  EXPECT_EQ(a.modes, (std::vector<int>{0, 1, 2}));
  // b: 0.6 e^-2 = 0.081 < 0.4: the on-road hypothesis becomes the first, modes renumbered.
  const auto& b = out.agents[1];
  const double v0 = 0.6 * std::exp(-2.0), v1 = 0.4;
  EXPECT_NEAR(b.confidences[0], v1 / (v0 + v1), 1e-15);
  EXPECT_NEAR(b.confidences[1], v0 / (v0 + v1), 1e-15);
  EXPECT_EQ(out.hypothesis(1, 0)[0], (catf::map::Point{5, 5}));
  EXPECT_EQ(b.modes, (std::vector<int>{0, 1}));
  EXPECT_EQ(report.agents, 2u);
  EXPECT_EQ(report.hypotheses_in, 5u);
  EXPECT_EQ(report.hypotheses_out, 5u);
  EXPECT_EQ(report.infeasible_hypotheses, 3u);
  EXPECT_EQ(report.agents_reordered, 1u);
  EXPECT_EQ(report.agents_all_infeasible, 0u);
  // lambda 0 changes nothing but the order.
  options.lambda = 0.0;
  const Predictions same = filter_predictions(pred, flags, options);
  EXPECT_DOUBLE_EQ(same.agents[1].confidences[0], 0.6);
}

TEST_F(Filter, HardDropsInfeasibleUnlessAllAreAndKeepTopK) {
  FilterOptions options;
  options.hard = true;
  const Predictions out = filter_predictions(pred, flags, options);
  ASSERT_EQ(out.agents[0].hypotheses(), 1u);
  EXPECT_DOUBLE_EQ(out.agents[0].confidences[0], 1.0);
  ASSERT_EQ(out.agents[1].hypotheses(), 1u);
  EXPECT_EQ(out.hypothesis(1, 0)[1], (catf::map::Point{6, 5}));
  EXPECT_DOUBLE_EQ(catf::feasibility::offroad_rate(index, out, 3).rate, 0.0);

  // An agent whose every hypothesis leaves the road keeps them all (reweighted).
  const Predictions all_off = parse_predictions(
      "scene_id,agent_id,mode,confidence,step,x,y\ns,c,0,0.9,1,-1,0\ns,c,0,0.9,2,-1,0\ns,c,1,0.1,1,5,5\ns,c,1,0.1,2,-1,5\n",
      "c.csv");
  FilterReport report;
  const Predictions kept = filter_predictions(all_off, catf::feasibility::check_waypoints(index, all_off), options, &report);
  ASSERT_EQ(kept.agents[0].hypotheses(), 2u);
  EXPECT_EQ(report.agents_all_infeasible, 1u);
  const double w0 = 0.9 * std::exp(-10.0), w1 = 0.1 * std::exp(-5.0);
  EXPECT_NEAR(kept.agents[0].confidences[0], w1 / (w0 + w1), 1e-12);  // the half-feasible one leads

  // Feasible hypotheses of confidence 0 share the mass equally.
  const Predictions zero = parse_predictions(
      "scene_id,agent_id,mode,confidence,step,x,y\ns,z,0,1,1,-1,0\ns,z,1,0,1,5,5\ns,z,2,0,1,6,6\n", "z.csv");
  const Predictions shared = filter_predictions(zero, catf::feasibility::check_waypoints(index, zero), options);
  ASSERT_EQ(shared.agents[0].hypotheses(), 2u);
  EXPECT_DOUBLE_EQ(shared.agents[0].confidences[0], 0.5);

  FilterOptions top1;
  top1.keep = 1;
  const Predictions one = filter_predictions(pred, flags, top1);
  ASSERT_EQ(one.agents[0].hypotheses(), 1u);
  EXPECT_DOUBLE_EQ(one.agents[0].confidences[0], 1.0);  // renormalised after keeping
  EXPECT_EQ(one.hypothesis(1, 0)[0], (catf::map::Point{5, 5}));
  // The output reads back: confidences sum to 1.
  EXPECT_NO_THROW(parse_predictions(catf::feasibility::format_predictions(one), "one.csv"));
}

TEST_F(Filter, OffroadRateAtThreeFallsOnMixedPredictions) {
  // Six hypotheses per agent: the three most confident leave the road, the other three do not.
  std::string text = "scene_id,agent_id,mode,confidence,step,x,y\n";
  const double conf[] = {0.3, 0.25, 0.2, 0.1, 0.1, 0.05};
  for (int agent = 0; agent < 20; ++agent)
    for (int k = 0; k < 6; ++k)
      for (int t = 1; t <= 10; ++t) {
        const double x = k < 3 ? 5.0 + 1.0 * t : 5.0 + 0.4 * (t % 5);  // 10 m/s out of the square vs staying in
        text += "s," + std::to_string(agent) + "," + std::to_string(k) + "," + std::to_string(conf[k]) + "," +
                std::to_string(t) + "," + std::to_string(x) + ",5\n";
      }
  const Predictions mixed = parse_predictions(text, "mixed.csv");
  const auto f = catf::feasibility::check_waypoints(index, mixed);
  const double before = catf::feasibility::offroad_rate(mixed, f, 3).rate;
  // By default the first hypothesis, half of it off the road (under protect_first), keeps its
  // place: the other two of the top three are replaced by ones that stay.
  const Predictions soft = filter_predictions(mixed, f, FilterOptions{});
  const double after = catf::feasibility::offroad_rate(index, soft, 3).rate;
  EXPECT_GT(before, 0.4);
  EXPECT_NEAR(after, 0.5 / 3.0, 1e-12);
  EXPECT_EQ(soft.hypothesis_count(), mixed.hypothesis_count());
  FilterOptions judged;  // the first judged as the others: none of the three leaves the road
  judged.protect_first = 0.0;
  EXPECT_EQ(catf::feasibility::offroad_rate(index, filter_predictions(mixed, f, judged), 3).rate, 0.0);
}

TEST_F(Filter, WritesTheFormatItRead) {
  std::string header = "timestamp,track_id,conf_0,conf_1,conf_2";
  for (int k = 0; k < 3; ++k) header += ",coord_x" + std::to_string(k) + "0,coord_y" + std::to_string(k) + "0";
  // Offsets from (5,5): k0 leaves the square, k1 stays, k2 is padding.
  const std::string text = header + "\n1,9,0.7,0.3,0,10,0,1,0,0,0\n";
  catf::feasibility::ReadOptions options;
  options.positions = catf::feasibility::parse_agent_positions("timestamp,track_id,x,y\n1,9,5,5\n", "ag.csv");
  const Predictions l5 = parse_predictions(text, "l5.csv", options);
  FilterOptions hard;
  hard.hard = true;
  const Predictions out = filter_predictions(l5, catf::feasibility::check_waypoints(index, l5), hard);
  EXPECT_EQ(out.format, catf::feasibility::PredictionFormat::L5kit);
  const std::string written = catf::feasibility::format_predictions(out);
  EXPECT_EQ(written, header + "\n1,9,1,0,0,1,0,0,0,0,0\n");
  const Predictions back = parse_predictions(written, "back.csv", options);
  ASSERT_EQ(back.agents[0].hypotheses(), 1u);
  EXPECT_EQ(back.hypothesis(0, 0)[0], (catf::map::Point{6, 5}));
}

TEST_F(Filter, AProtectedFirstHypothesisKeepsItsPlaceUntilEnoughOfItIsOff) {
  // b's first hypothesis (0.6) is all off the road; a's second (0.3) half off. Protected below
  // a fraction of 1.0 nothing of b's is demoted; a's others are reweighted as before.
  FilterOptions options;
  options.lambda = 2.0;
  options.protect_first = 1.0;
  FilterReport report;
  Predictions out = filter_predictions(pred, flags, options, &report);
  const double v0 = 0.6 * std::exp(-2.0), v1 = 0.4;
  EXPECT_NEAR(out.agents[1].confidences[1], v0 / (v0 + v1), 1e-15);  // all off: 1.0 is not below 1.0
  EXPECT_EQ(report.agents_reordered, 1u);
  options.protect_first = 1.5;  // above 1: never demoted for the road
  out = filter_predictions(pred, flags, options, &report);
  EXPECT_NEAR(out.agents[1].confidences[0], 0.6, 1e-15);
  EXPECT_EQ(out.hypothesis(1, 0)[0], (catf::map::Point{-5, 5}));
  const double w0 = 0.5, w1 = 0.3 * std::exp(-1.0), w2 = 0.2 * std::exp(-2.0), sum = w0 + w1 + w2;
  EXPECT_NEAR(out.agents[0].confidences[1], w1 / sum, 1e-15);  // the others as without protection
  // Hard: a protected first hypothesis is kept with the feasible ones, an unprotected one dropped.
  options.hard = true;
  out = filter_predictions(pred, flags, options, &report);
  EXPECT_EQ(out.agents[1].hypotheses(), 2u);
  options.protect_first = 0.0;
  out = filter_predictions(pred, flags, options, &report);
  EXPECT_EQ(out.agents[1].hypotheses(), 1u);
  options.protect_first = -1.0;
  EXPECT_THROW(filter_predictions(pred, flags, options, &report), catf::feasibility::FeasibilityError);
}

TEST_F(Filter, RejectsBadArguments) {
  FilterOptions bad;
  bad.lambda = -1.0;
  catf::test::expect_error([&] { filter_predictions(pred, flags, bad); }, {"lambda"});
  catf::test::expect_error([&] { filter_predictions(pred, std::vector<std::uint8_t>(3), FilterOptions{}); },
                           {"3 flags"});
}

}  // namespace

// filter_with_checks on the square [0,10]^2: a car parked in a lot beside it at (15, 5).
TEST(FilterWithChecks, ACarInAParkingLotThatStaysPassesTheFilter) {
  namespace cf = catf::feasibility;
  const catf::map::GridIndex index = catf::map::GridIndex::build(catf::test::square_map());
  // h0 (0.6) stays at (15, 5); h1 (0.4) drives onto the road at x = 5.
  const Predictions p = parse_predictions(
      "scene_id,agent_id,mode,confidence,step,x,y\n"
      "s,p,0,0.6,1,15,5\ns,p,0,0.6,2,15.02,5\n"
      "s,p,1,0.4,1,9,5\ns,p,1,0.4,2,5,5\n",
      "lot.csv");
  const std::vector<std::uint8_t> flags = cf::check_waypoints(index, p);
  FilterOptions o;
  o.tolerance = 0.0;
  o.kinematic = 0.0;  // h1 leaps 6 m in 0.1 s from rest: the road alone here
  // The road alone demotes the stay.
  EXPECT_EQ(filter_predictions(p, flags, o).waypoints[0].x, 9.0);
  cf::FilterContext context;
  context.maps = {&index};
  cf::AgentAtT a;
  a.known = true;
  a.start = {{15.0, 5.0}, 0.0, 0.0, true};
  a.own_place = {{{15.0, 5.0}, 0.0, 4.5, 1.8}};
  context.agents = {a};
  const Predictions kept = cf::filter_with_checks(p, flags, context, o);
  EXPECT_EQ(kept.waypoints[0].x, 15.0) << "its own place is drivable for it";
  EXPECT_NEAR(kept.agents[0].confidences[0], 0.6, 1e-12);
  // An agent off the road at t is not judged by the road: the same order.
  context.agents[0].own_place.clear();
  context.agents[0].off_road = true;
  EXPECT_EQ(cf::filter_with_checks(p, flags, context, o).waypoints[0].x, 15.0);
}

TEST(FilterWithChecks, WaypointsNearTheRoadAndKinematicWeights) {
  namespace cf = catf::feasibility;
  const catf::map::GridIndex index = catf::map::GridIndex::build(catf::test::square_map());
  // 1 m outside the square's edge, and 3 m outside.
  const Predictions p = parse_predictions(
      "scene_id,agent_id,mode,confidence,step,x,y\ns,a,0,1,1,11,5\ns,b,0,1,1,13,5\n", "edge.csv");
  std::vector<std::uint8_t> flags = cf::check_waypoints(index, p);
  ASSERT_TRUE(flags[0] & cf::kOffRoad);
  cf::FilterContext context;
  context.maps = {&index};
  EXPECT_EQ(cf::clear_near_road(context, p, 1.5, flags), 1u);
  EXPECT_EQ(flags[0], 0);
  EXPECT_TRUE(flags[1] & cf::kOffRoad);
  // A hypothesis that breaks a kinematic limit loses exp(-kinematic) of its weight.
  std::string text = "scene_id,agent_id,mode,confidence,step,x,y\n";
  for (int t = 1; t <= 20; ++t) {
    text += "s,a,0,0.6," + std::to_string(t) + "," + std::to_string(t < 2 ? 5.0 : 9.0) + ",5\n";  // leaps 8 m, stops
    text += "s,a,1,0.4," + std::to_string(t) + "," + std::to_string(1.0 + 0.2 * t) + ",5\n";      // goes on at 2 m/s
  }
  const Predictions q = parse_predictions(text, "leap.csv");
  cf::AgentAtT a;
  a.known = true;
  a.start = {{1.0, 5.0}, 2.0, 0.0, true};  // at 2 m/s: the leap breaks the acceleration limit
  context.agents = {a};
  FilterOptions o;
  o.kinematic = 0.0;
  const std::vector<std::uint8_t> road = cf::check_waypoints(index, q);
  EXPECT_NEAR(cf::filter_with_checks(q, road, context, o).agents[0].confidences[0], 0.6, 1e-12);
  o.kinematic = 3.0;
  const Predictions f = cf::filter_with_checks(q, road, context, o);
  EXPECT_NEAR(f.waypoints[0].x, 1.2, 1e-12) << "the one that goes on is first";
  EXPECT_NEAR(f.agents[0].confidences[0], 0.4 / (0.4 + 0.6 * std::exp(-3.0)), 1e-12);
}

TEST(FilterWithChecks, SnapMovesWaypointsNearTheRoadOntoIt) {
  namespace cf = catf::feasibility;
  const catf::map::GridIndex index = catf::map::GridIndex::build(catf::test::square_map());
  // Agent a drifts out over the square's top edge (y = 10) to 10.5 m; agent p stands in a lot
  // beside the square, at (15, 5).
  std::string text = "scene_id,agent_id,mode,confidence,step,x,y\n";
  for (int t = 1; t <= 20; ++t)
    text += "s,a,0,1," + std::to_string(t) + "," + std::to_string(5.0 + 0.2 * t) + "," + std::to_string(9.5 + 0.05 * t) + "\n";
  for (int t = 1; t <= 20; ++t) text += "s,p,0,1," + std::to_string(t) + ",15,5\n";
  const Predictions p = parse_predictions(text, "drift.csv");
  const std::vector<std::uint8_t> flags = cf::check_waypoints(index, p);
  cf::FilterContext context;
  context.maps = {&index};
  FilterOptions o;
  o.snap = 0.2;
  Predictions near = p;
  std::vector<std::uint8_t> near_flags = flags;
  EXPECT_EQ(cf::snap_to_road(context, near, o.snap, near_flags, near.waypoints.data()), 4u) << "y 10.05 to 10.2: steps 11 to 14";
  o.snap = 1.0;
  const Predictions f = cf::filter_with_checks(p, flags, context, o);
  for (int t = 1; t <= 20; ++t) {
    const catf::map::Point& w = f.waypoints[static_cast<std::size_t>(t - 1)];
    EXPECT_DOUBLE_EQ(w.x, p.waypoints[static_cast<std::size_t>(t - 1)].x) << t;
    if (t <= 10) EXPECT_DOUBLE_EQ(w.y, p.waypoints[static_cast<std::size_t>(t - 1)].y) << t;
    else EXPECT_NEAR(w.y, 10.0, 1e-3) << t;
    EXPECT_TRUE(index.drivable(w.x, w.y)) << t;
  }
  for (std::size_t i = 20; i < 40; ++i) EXPECT_EQ(f.waypoints[i].x, 15.0) << "the parked car stays off the road";
  o.snap = 0.0;
  EXPECT_DOUBLE_EQ(cf::filter_with_checks(p, flags, context, o).waypoints[19].y, 10.5);
  o.snap = -1.0;
  catf::test::expect_error([&] { cf::filter_with_checks(p, flags, context, o); }, {"snap"});
}

TEST(FilterWithChecks, SnapKeepsAHypothesisThatItWouldMakeBreakALimit) {
  namespace cf = catf::feasibility;
  const catf::map::GridIndex index = catf::map::GridIndex::build(catf::test::square_map());
  // At 10 m/s along y = 5 out over the edge at x = 10: snapped within 3 m, it would stand at the
  // edge for 0.3 s, then leap 4 m on.
  std::string text = "scene_id,agent_id,mode,confidence,step,x,y\n";
  for (int t = 1; t <= 20; ++t) text += "s,a,0,1," + std::to_string(t) + "," + std::to_string(1.0 + t) + ",5\n";
  const Predictions p = parse_predictions(text, "out.csv");
  const std::vector<std::uint8_t> flags = cf::check_waypoints(index, p);
  cf::FilterContext context;
  context.maps = {&index};
  cf::AgentAtT a;
  a.known = true;
  a.start = {{1.0, 5.0}, 10.0, 0.0, true};
  context.agents = {a};
  Predictions snapped = p;
  std::vector<std::uint8_t> snapped_flags = flags;
  ASSERT_EQ(cf::snap_to_road(context, snapped, 3.0, snapped_flags, snapped.waypoints.data()), 3u);
  ASSERT_FALSE(cf::check_hypotheses(p, flags, context.agents, context.scenes, context.checks)[0] & cf::kHypothesisKinematic);
  ASSERT_TRUE(cf::check_hypotheses(snapped, snapped_flags, context.agents, context.scenes, context.checks)[0] &
              cf::kHypothesisKinematic)
      << "the stop and the leap break a limit";
  FilterOptions o;
  o.snap = 3.0;
  EXPECT_DOUBLE_EQ(cf::filter_with_checks(p, flags, context, o).waypoints[11].x, 13.0) << "its own waypoints";
  o.kinematic = o.collision = 0.0;  // no checks weighed: nothing to compare, so snapped
  EXPECT_NEAR(cf::filter_with_checks(p, flags, context, o).waypoints[11].x, 10.0, 1e-3);
  o.kinematic = 3.0;
  // Known to stand off the road at t: never snapped, whatever its first waypoint.
  context.agents[0].off_road = true;
  context.agents[0].start.vx = 0.0;
  EXPECT_DOUBLE_EQ(cf::filter_with_checks(p, flags, context, o).waypoints[11].x, 13.0);
}

TEST(FilterWithChecks, SnapKeepsAHypothesisThatItWouldPutOntoAnObstacle) {
  namespace cf = catf::feasibility;
  const catf::map::GridIndex index = catf::map::GridIndex::build(catf::test::square_map());
  // A block on the road at its right edge, x 9.5..10, y 4..6 (0.1 m voxels at 1 m height).
  std::vector<cf::Point3> block;
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 20; ++j) block.push_back({9.55 + 0.1 * i, 4.05 + 0.1 * j, 1.05});
  const std::filesystem::path dir = catf::test::temp_dir("snap_obstacle");
  const std::string bt = (dir / "block.bt").string();
  cf::write_point_octree(block, 0.1, bt);
  const cf::ObstacleLayer layer = cf::ObstacleLayer::load(bt);
  // Agent a leaves the square at y = 5, into the block's side once snapped; b at y = 8, clear.
  const Predictions p = parse_predictions(
      "scene_id,agent_id,mode,confidence,step,x,y\n"
      "s,a,0,1,1,9,5\ns,a,0,1,2,10.5,5\ns,a,0,1,3,11,5\n"
      "s,b,0,1,1,9,8\ns,b,0,1,2,10.5,8\ns,b,0,1,3,11,8\n",
      "block.csv");
  cf::FilterContext context;
  context.maps = {&index};
  context.checks.road.obstacles = &layer;
  const std::vector<std::uint8_t> flags = cf::check_waypoints(index, p, context.checks.road);
  ASSERT_TRUE((flags[1] & cf::kOffRoad) && !(flags[1] & cf::kObstacle));
  const Predictions f = cf::filter_with_checks(p, flags, context, FilterOptions{});
  EXPECT_DOUBLE_EQ(f.waypoints[2].x, 11.0) << "a keeps its own waypoints";
  EXPECT_NEAR(f.waypoints[5].x, 10.0, 1e-3) << "b's move onto the road stands";
  context.checks.road.obstacles = nullptr;
  EXPECT_NEAR(cf::filter_with_checks(p, flags, context, FilterOptions{}).waypoints[2].x, 10.0, 1e-3);
  std::filesystem::remove_all(dir);
}
