// PredictionsView and GroundTruthView: the metrics and the filter on a caller's arrays (as the
// Python bindings hand over numpy's) equal those on the same predictions read from a file.
#include <gtest/gtest.h>

#include <numeric>

#include "catf/feasibility/filter.h"
#include "catf/feasibility/metrics.h"
#include "feasibility_test_support.h"

namespace {

using namespace catf::feasibility;
using catf::map::Point;

// Two agents, two hypotheses of two steps on the square [0,10]^2; the second agent's first
// hypothesis leaves it.
const char* kPred =
    "scene_id,agent_id,mode,confidence,step,x,y\n"
    "s,0,0,0.7,1,1,1\ns,0,0,0.7,2,2,2\ns,0,1,0.3,1,1,1\ns,0,1,0.3,2,20,2\n"
    "s,1,0,0.6,1,-5,5\ns,1,0,0.6,2,-6,5\ns,1,1,0.4,1,5,5\ns,1,1,0.4,2,6,5\n";
const char* kTruth = "scene_id,agent_id,step,x,y,avail\ns,0,1,1,1.5,1\ns,0,2,2,2,1\ns,1,1,5,5,1\ns,1,2,6,6,0\n";

class Views : public ::testing::Test {
 protected:
  catf::map::GridIndex index = catf::map::GridIndex::build(catf::test::square_map());
  Predictions pred = parse_predictions(kPred, "pred.csv");
  GroundTruth truth = parse_ground_truth(kTruth, "truth.csv");
  // The same waypoints in a caller's buffer (another address), and agents describing it.
  std::vector<Point> buffer = pred.waypoints;
  PredictionsView view{pred.agents, buffer, "buffer"};
  std::vector<Point> truth_buffer = truth.waypoints;
  std::vector<std::uint8_t> avail_buffer = truth.avail;
  GroundTruthView truth_view{truth.agents, truth_buffer, avail_buffer, true, "truth buffer"};
};

TEST_F(Views, OffroadRateAndEvaluationEqualThoseOfTheFile) {
  for (std::size_t k : {1u, 2u}) {
    const OffroadRate a = offroad_rate(index, pred, k), b = offroad_rate(index, view, k);
    EXPECT_EQ(a.offroad_waypoints, b.offroad_waypoints);
    EXPECT_EQ(a.waypoints, b.waypoints);
    EXPECT_EQ(a.rate, b.rate);
  }
  const Evaluation a = evaluate(index, pred, truth), b = evaluate(index, view, truth_view);
  ASSERT_EQ(a.at_k.size(), b.at_k.size());
  for (std::size_t i = 0; i < a.at_k.size(); ++i) {
    EXPECT_EQ(a.at_k[i].displacement.min_ade, b.at_k[i].displacement.min_ade);
    EXPECT_EQ(a.at_k[i].displacement.min_fde, b.at_k[i].displacement.min_fde);
    EXPECT_EQ(a.at_k[i].offroad.rate, b.at_k[i].offroad.rate);
  }
  EXPECT_EQ(a.neg_multi_log_likelihood, b.neg_multi_log_likelihood);
  EXPECT_EQ(view.hypothesis_count(), 4u);
  EXPECT_EQ(view.max_steps(), 2u);
  EXPECT_EQ(view.hypothesis(1, 1), buffer.data() + 6);
}

TEST_F(Views, FilterAgentGivesWhatFilterPredictionsWrites) {
  const std::vector<std::uint8_t> flags = check_waypoints(index, view);
  EXPECT_EQ(flags, check_waypoints(index, pred));
  FilterOptions options;
  options.lambda = 3.0;
  const Predictions filtered = filter_predictions(pred, flags, options);
  FilterReport report;
  AgentFilter out;
  for (std::size_t a = 0; a < pred.agents.size(); ++a) {
    filter_agent(pred.agents[a], flags.data() + pred.agents[a].offset, options, out, report);
    EXPECT_EQ(out.confidences, filtered.agents[a].confidences);
    for (std::size_t i = 0; i < out.order.size(); ++i)
      EXPECT_EQ(filtered.hypothesis(a, i)[1], pred.hypothesis(a, out.order[i])[1]);
  }
  EXPECT_EQ(report.agents_reordered, 1u);  // agent 1: its on-road hypothesis comes first
  EXPECT_EQ(report.hypotheses_out, 4u);
}

}  // namespace
