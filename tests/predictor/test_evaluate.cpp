// predictor::evaluate (the one evaluation of catf eval, calibrate, training and Python) and
// predictor::SampleSource's synthetic towns, on hand-made cases.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "catf/common/json.h"
#include "catf/map/drivable_map.h"
#include "catf/predictor/evaluate.h"
#include "catf/predictor/sample_source.h"

namespace cp = catf::predictor;

namespace {

// `n` agents on a 4 m wide road along x, all named "s"/"a" at frame `frame`: the first `parked`
// stand still at x = 0, the others drive at 10 m/s (1 m a step); 1 step of history, 4 of future.
cp::Features road_samples(int n, int parked, int frame) {
  cp::FeatureSpec spec;
  spec.history = 1;
  spec.future = 4;
  cp::Features f{spec};
  for (int i = 0; i < n; ++i) {
    const float v = i < parked ? 0.0f : 10.0f;
    for (int h = 0; h < 2; ++h) {  // x, y, vx, vy, ... in the agent frame: only vx matters here
      std::vector<float> state(cp::kStateSize, 0.0f);
      state[2] = v;
      f.history.insert(f.history.end(), state.begin(), state.end());
    }
    for (int t = 1; t <= 4; ++t) f.future.insert(f.future.end(), {v * 0.1f * t, 0.0f});
    f.future_avail.insert(f.future_avail.end(), 4, 1);
    f.pose.insert(f.pose.end(), {0.0, 0.0, 0.0});
    f.map_id.push_back(0);
    f.scene_id.push_back("s");
    f.agent_id.push_back("a");
    f.frame_id.push_back(frame);
    ++f.count;
  }
  return f;
}

// Two hypotheses: the confident one `off` metres to the side of the truth, the other on it.
cp::AgentForecast forecast(double speed, double off) {
  cp::AgentForecast a;
  a.scene_id = "s";
  a.agent_id = "a";
  a.steps = 4;
  a.confidences = {0.7, 0.3};
  for (double y : {off, 0.0})
    for (int t = 1; t <= 4; ++t) a.xy.push_back({speed * 0.1 * t, y});
  return a;
}

catf::map::GridIndex road_index() {
  catf::map::DrivableMap map;
  catf::map::Polygon road;
  road.outer = {{-50, -2}, {50, -2}, {50, 2}, {-50, 2}};
  catf::map::add_polygon(map, road);
  return catf::map::GridIndex::build(map);
}

}  // namespace

TEST(PredictorEvaluate, TheFilterReweightsAndBeforeKeepsTheUnfiltered) {
  cp::Features g = road_samples(2, 0, 7);
  g.frame_id[1] = 8;  // two samples of one agent, at frames 7 and 8
  const std::vector<cp::AgentForecast> fc{forecast(10, 5.0), forecast(10, 5.0)};  // confident one off the road
  const catf::map::GridIndex index = road_index();
  const cp::Metrics plain = cp::evaluate(fc, g, {&index}).metrics;
  EXPECT_NEAR(plain.ade(1), 5.0, 1e-9);
  EXPECT_NEAR(plain.offroad(1), 1.0, 1e-12);
  catf::feasibility::FilterOptions filter;  // lambda 10: the off-road one falls behind
  filter.snap = 0.0;                        // 3 m off the road: the default would move it onto it
  cp::EvaluateOptions options;
  options.filter = &filter;
  const cp::Evaluation e = cp::evaluate(fc, g, {&index}, options);
  EXPECT_NEAR(e.metrics.ade(1), 0.0, 1e-9);
  EXPECT_NEAR(e.metrics.offroad(1), 0.0, 1e-12);
  ASSERT_EQ(e.metrics.before.at_k.size(), plain.evaluation.at_k.size());
  EXPECT_DOUBLE_EQ(e.metrics.before.at_k[0].displacement.min_ade, plain.ade(1));
  EXPECT_GT(e.predictions.agents[0].confidences[0], 0.9);  // the kept prediction is the filtered one
  EXPECT_EQ(e.predictions.agents[1].scene_id, "s@8");
  // Snapped (the default, 3 m), it keeps its place on the road's edge, 2 m from the truth.
  const catf::feasibility::FilterOptions snapping;
  options.filter = &snapping;
  const cp::Evaluation s = cp::evaluate(fc, g, {&index}, options);
  EXPECT_NEAR(s.metrics.ade(1), 2.0, 1e-3);
  EXPECT_NEAR(s.metrics.offroad(1), 0.0, 1e-12);
  EXPECT_NEAR(s.predictions.agents[0].confidences[0], 0.7, 1e-12);
  EXPECT_NEAR(s.predictions.waypoints[0].y, 2.0, 1e-3);
}

TEST(PredictorEvaluate, ARepeatedSampleKeepsAName) {
  // A recording listed twice: the same agent at the same frame twice still evaluates, each sample
  // with its own name.
  const cp::Features f = road_samples(2, 0, 7);
  const catf::map::GridIndex index = road_index();
  const cp::Evaluation e = cp::evaluate({forecast(10, 0.0), forecast(10, 0.0)}, f, {&index});
  EXPECT_EQ(e.predictions.agents[0].scene_id, "s@7");
  EXPECT_EQ(e.predictions.agents[1].scene_id, "s@7#1");
  EXPECT_EQ(e.metrics.samples, 2u);
}

TEST(PredictorEvaluate, ReportsByAgentOnlyWhenAsked) {
  const cp::Features f = road_samples(3, 2, 7);  // two parked, one moving
  const catf::map::GridIndex index = road_index();
  const std::vector<cp::AgentForecast> fc{forecast(0, 0.0), forecast(0, 0.0), forecast(10, 0.0)};
  const cp::Metrics m = cp::evaluate(fc, f, {&index}).metrics;
  EXPECT_EQ(m.agents.parked.samples, 2u);
  EXPECT_EQ(m.agents.moving.samples, 1u);
  EXPECT_DOUBLE_EQ(m.agents.parked.stay_rate, 1.0);
  ASSERT_FALSE(m.kinematics.rates.empty());
  catf::json::Writer out;
  out.begin_object();
  m.report_json(out);
  const std::string json = out.end_object().take();
  for (const char* key : {"\"minADE_1\":", "\"parked_samples\":2", "\"moving_minADE_1\":", "\"confidence_ece\":",
                          "\"kinematic_rate_3\":", "\"collision_rate_3\":null"})  // no source: collisions unchecked
    EXPECT_NE(json.find(key), std::string::npos) << key << " in " << json;
  cp::EvaluateOptions quick;
  quick.by_agent = false;
  const cp::Metrics q = cp::evaluate(fc, f, {&index}, quick).metrics;
  EXPECT_EQ(q.agents.parked.samples, 0u);
  EXPECT_TRUE(q.kinematics.rates.empty());
  EXPECT_DOUBLE_EQ(q.ade(1), m.ade(1));
}

TEST(PredictorEvaluate, RefusesAMapIdWithoutAnIndex) {
  cp::Features f = road_samples(1, 0, 7);
  f.map_id[0] = 1;
  const catf::map::GridIndex index = road_index();
  EXPECT_THROW(cp::evaluate({forecast(10, 0.0)}, f, {&index}), cp::PredictorError);
}

TEST(SampleSource, SyntheticTownsBehindTheInterface) {
  catf::dataset::TownOptions town;
  town.seed = 3;
  town.columns = town.rows = 2;
  town.duration_s = 40.0;
  town.vehicles = 8;
  cp::FeatureSpec spec;  // 1 s of history, 5 s of future, no raster
  cp::DataOptions sampling;
  sampling.stride = 20;
  const std::unique_ptr<cp::SampleSource> towns = cp::town_samples(town, 2, spec, sampling);
  EXPECT_EQ(towns->description().rfind("synthetic towns seed 3..4, 2x2, ", 0), 0u) << towns->description();
  EXPECT_EQ(towns->indexes().size(), 2u);
  std::vector<std::size_t> visits{1, 2};
  const cp::Features all = towns->features(catf::dataset::Split::None, 0, &visits);
  EXPECT_GT(all.count, 0u);
  EXPECT_TRUE(visits.empty());
  for (std::uint16_t m : all.map_id) EXPECT_LT(m, 2u);
  EXPECT_EQ(towns->sdfs(false).size(), 2u);
  EXPECT_GT(towns->longest_track(), 0);
  try {
    towns->no_samples("val");
    FAIL() << "no_samples returned";
  } catch (const cp::PredictorError& e) {
    EXPECT_NE(std::string(e.what()).find("the longest track has " + std::to_string(towns->longest_track())),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(cp::town_samples(town, 0, spec, sampling), cp::PredictorError);
}
