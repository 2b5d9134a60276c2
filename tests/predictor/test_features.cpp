// Features, the constant-velocity baseline, conversion to predictions, evaluation, configs.
#include <gtest/gtest.h>

#include <cmath>

#include "catf/feasibility/metrics.h"
#include "catf/predictor/config.h"
#include "catf/predictor/data.h"
#include "catf/predictor/evaluate.h"
#include "catf/predictor/features.h"
#include "catf/predictor/predictor.h"
#include "predictor/predictor_test_support.h"

namespace cp = catf::predictor;

TEST(PredictorConfig, PresetsAndTextRoundTrip) {
  const cp::ModelConfig paper = cp::make_config(cp::ModelKind::Catf, "paper");
  EXPECT_EQ(paper.d_model, 512);
  EXPECT_EQ(paper.layers, 6);
  EXPECT_EQ(paper.heads, 8);
  EXPECT_EQ(paper.d_model / paper.heads, 64);  // d_k
  EXPECT_EQ(paper.linear_p, 64);
  EXPECT_EQ(paper.raster_size, 224);
  EXPECT_DOUBLE_EQ(paper.raster_resolution, 0.25);
  EXPECT_EQ(paper.batch, 64);
  EXPECT_EQ(paper.activation, "sigmoid");
  EXPECT_DOUBLE_EQ(paper.dropout, 0.1);
  for (cp::ModelKind k : catf::test::kAllModelKinds)
    for (const char* preset : {"cpu", "paper"}) {
      cp::ModelConfig c = cp::make_config(k, preset);
      EXPECT_NO_THROW(cp::validate(c)) << cp::kind_name(k) << " " << preset;
      c.dropout = 0.25;
      c.history = 30;
      const cp::ModelConfig back = cp::config_from_text(cp::to_text(c), "text");
      EXPECT_EQ(cp::to_text(back), cp::to_text(c));
    }
  EXPECT_EQ(cp::make_config(cp::ModelKind::Tf).raster_size, 0);
  EXPECT_FALSE(cp::make_config(cp::ModelKind::Tf).offroad_loss);
  EXPECT_TRUE(cp::make_config(cp::ModelKind::Catf).offroad_loss);
  EXPECT_THROW(cp::make_config(cp::ModelKind::Catf, "gpu"), cp::PredictorError);
  EXPECT_THROW(cp::parse_kind("lstm"), cp::PredictorError);
  EXPECT_THROW(cp::config_from_text("kind=catf\nfoo=1\n", "x"), cp::PredictorError);
  cp::ModelConfig bad = cp::make_config(cp::ModelKind::Catf);
  bad.heads = 5;  // 64 is not a multiple of 5
  EXPECT_THROW(cp::validate(bad), cp::PredictorError);
}

TEST(PredictorFeatures, HistoryAndFutureInTheAgentFrame) {
  const catf::dataset::Recording rec = catf::test::road_recording(4);
  const std::vector<catf::dataset::Recording> recs{rec};
  const catf::map::DrivableMap map = catf::test::road_map();
  const catf::map::GridIndex index = catf::map::GridIndex::build(map);
  cp::FeatureSpec spec;
  spec.history = 10;
  spec.future = 20;
  const cp::MapContext context(&map, index, spec);
  // Vehicle 1 drives west: its frame turns the world by pi.
  const std::int64_t t = 7 + 40;  // local frame, 40 frames into vehicle 1's life
  const std::vector<catf::dataset::SampleRef> refs{{0, 1, t}};
  cp::Features f{spec};
  cp::append_features(f, recs, refs, context, 0);
  ASSERT_EQ(f.count, 1u);
  const catf::dataset::AgentState& now = rec.tracks[1].states[40];
  const double speed = -now.vx;
  const float* h = f.history_of(0);
  for (int k = 0; k <= 10; ++k) {
    const float* s = h + k * cp::kStateSize;
    EXPECT_NEAR(s[0], -speed * 0.1 * (10 - k), 1e-4) << k;  // behind it
    EXPECT_NEAR(s[1], 0.0, 1e-4);
    EXPECT_NEAR(s[2], speed, 1e-4);                          // forward velocity
    EXPECT_NEAR(s[3], 0.0, 1e-4);
    EXPECT_NEAR(s[4], 0.0, 1e-6);                             // sin of relative heading
    EXPECT_NEAR(s[5], 1.0, 1e-6);
    EXPECT_EQ(s[6], 1.0f);
  }
  for (int k = 0; k < 20; ++k) {
    EXPECT_NEAR(f.future_of(0)[2 * k], speed * 0.1 * (k + 1), 1e-4);
    EXPECT_NEAR(f.future_of(0)[2 * k + 1], 0.0, 1e-4);
    EXPECT_EQ(f.future_avail_of(0)[k], 1);
  }
  EXPECT_DOUBLE_EQ(f.pose[0], now.x);
  EXPECT_DOUBLE_EQ(f.pose[1], now.y);
  EXPECT_DOUBLE_EQ(f.pose[2], now.heading);
  EXPECT_EQ(f.agent_id[0], "101");
  EXPECT_EQ(f.raster.size(), 0u);
}

TEST(PredictorFeatures, NeighboursAreSummedRelativeStatesWithinTheRadius) {
  // A drives north from the origin; B is 5 m away (3 east, 4 north), driving east at 10 m/s,
  // for frames 1..2 only; C is 100 m east, beyond kNeighbourRadius.
  catf::dataset::Recording rec;
  rec.frame_count = 3;
  const auto track = [](const std::string& id, std::int64_t first, int n, double x, double y, double heading,
                        double vx, double vy) {
    catf::dataset::Track t;
    t.id = id;
    t.first_frame = first;
    for (int k = 0; k < n; ++k) {
      catf::dataset::AgentState s;
      s.x = x + vx * 0.1 * k;
      s.y = y + vy * 0.1 * k;
      s.heading = heading;
      s.vx = vx;
      s.vy = vy;
      t.states.push_back(s);
      t.present.push_back(1);
    }
    return t;
  };
  rec.tracks.push_back(track("A", 0, 3, 0.0, 0.0, M_PI / 2, 0.0, 5.0));
  rec.tracks.push_back(track("B", 1, 2, 3.0, 4.5, 0.0, 10.0, 0.0));
  rec.tracks.push_back(track("C", 0, 3, 100.0, 0.0, 0.0, 0.0, 5.0));
  rec.index_frames();
  float n[3 * cp::kStateSize];
  cp::neighbour_features(rec, 0, 2, 2, n);
  for (int j = 0; j < cp::kStateSize; ++j) EXPECT_EQ(n[j], 0.0f) << "frame 0: B absent, C too far";
  // Frame 1: A at (0, 0.5), B at (3, 4.5): 3 east and 4 north of A. A's frame at t: x north, y west.
  const float* s = n + cp::kStateSize;
  EXPECT_NEAR(s[0], 4.0, 1e-5);
  EXPECT_NEAR(s[1], -3.0, 1e-5);
  EXPECT_NEAR(s[2], -5.0, 1e-5);   // relative velocity (10, -5): 5 m/s slower northwards
  EXPECT_NEAR(s[3], -10.0, 1e-5);  // and 10 m/s eastwards, A's right
  EXPECT_NEAR(s[4], -1.0, 1e-6);   // B heads pi/2 to A's right
  EXPECT_NEAR(s[5], 0.0, 1e-6);
  EXPECT_EQ(s[6], 1.0f);
  // Frame 2: B has moved 1 m east, A 0.5 m north.
  EXPECT_NEAR(n[2 * cp::kStateSize + 0], 3.5, 1e-5);
  EXPECT_NEAR(n[2 * cp::kStateSize + 1], -4.0, 1e-5);
  // Through append_features with a spec that asks for them.
  const catf::map::DrivableMap map = catf::test::road_map();
  const catf::map::GridIndex index = catf::map::GridIndex::build(map);
  cp::FeatureSpec spec;
  spec.history = 2;
  spec.future = 0;
  spec.neighbours = true;
  cp::Features f{spec};
  cp::append_features(f, {rec}, {{0, 0, 2}}, cp::MapContext(&map, index, spec), 0);
  ASSERT_EQ(f.neighbours.size(), 3u * cp::kStateSize);
  EXPECT_EQ(std::vector<float>(f.neighbours_of(0), f.neighbours_of(0) + 3 * cp::kStateSize),
            std::vector<float>(n, n + 3 * cp::kStateSize));
  EXPECT_TRUE(cp::FeatureSpec::of(cp::make_config(cp::ModelKind::Trajectron), true).neighbours);
  EXPECT_FALSE(cp::FeatureSpec::of(cp::make_config(cp::ModelKind::Catf), true).neighbours);
}

TEST(PredictorFeatures, AgentsAtFrameNeedTheirHistory) {
  const catf::dataset::Recording rec = catf::test::road_recording(6, 90, 7);
  cp::FeatureSpec spec;
  spec.history = 10;
  spec.future = 0;
  // At frame 12 only vehicle 0 (from 0) has 10 frames of history; vehicle 1 started at 7.
  const auto refs = cp::agents_at_frame(rec, 0, 12, spec);
  ASSERT_EQ(refs.size(), 1u);
  EXPECT_EQ(refs[0].track, 0u);
  spec.partial_history = true;
  EXPECT_EQ(cp::agents_at_frame(rec, 0, 12, spec).size(), 2u);
  EXPECT_TRUE(cp::agents_at_frame(rec, 0, 100000, spec).empty());
}

TEST(PredictorFeatures, GappyTracksAreSamplesOnlyWithPartialFutures) {
  // Vehicle 0 drives frames 0..89; it misses frames 5 (history of t = 10) and 12..15 (its future).
  catf::dataset::Recording rec = catf::test::road_recording(1, 90, 7);
  for (int f : {5, 12, 13, 14, 15}) rec.tracks[0].present[static_cast<std::size_t>(f)] = 0;
  cp::FeatureSpec spec;
  spec.history = 10;
  spec.future = 10;
  const auto at = [&](const cp::FeatureSpec& s, std::int64_t t) {
    return catf::dataset::is_sample(rec, 0, t, cp::sample_options(s));
  };
  EXPECT_FALSE(at(spec, 10));  // gaps in both
  EXPECT_TRUE(at(spec, 30));  // 20..40 whole
  spec.partial_history = spec.partial_future = true;
  EXPECT_TRUE(at(spec, 10));   // 6 of 10 future frames there: at least half
  rec.tracks[0].present[11] = rec.tracks[0].present[16] = 0;
  EXPECT_FALSE(at(spec, 10));  // 4 of 10: too few
  EXPECT_EQ(cp::sample_options(spec).min_future, 5);
  // Evaluation on gaps predicts where the recording has the history window (t >= 10), so not
  // at frame 3, where the car has no past only because recording began ...
  EXPECT_TRUE(cp::sample_options(spec).window_in_recording);
  EXPECT_FALSE(at(spec, 3));
  // ... while a prediction at a frame takes what is there, from the first frame on.
  EXPECT_EQ(cp::agents_at_frame(rec, 0, 3, spec).size(), 1u);
  // Agents at a frame need no future, whatever the spec says of it.
  EXPECT_EQ(cp::agents_at_frame(rec, 0, 10, spec).size(), 1u);
}

TEST(PredictorFeatures, FillHistoryContinuesBackAndInterpolatesHoles) {
  // Five states (t last): 0 and 1 unobserved, 2 observed at x = -2 moving 10 m/s along x, 3 a
  // hole, 4 (t) at the origin with its heading turned 90 degrees (sin 1, cos 0).
  std::vector<float> h(5 * cp::kStateSize, 0.0f);
  const auto set = [&](int k, std::vector<float> v) { std::copy(v.begin(), v.end(), h.begin() + k * cp::kStateSize); };
  set(2, {-2.0f, 0.0f, 10.0f, 0.0f, 0.0f, 1.0f, 1.0f});
  set(4, {0.0f, 0.0f, 10.0f, 2.0f, 1.0f, 0.0f, 1.0f});
  cp::fill_history(h.data(), 5, 0.1);
  const auto at = [&](int k, int c) { return h[static_cast<std::size_t>(k * cp::kStateSize + c)]; };
  EXPECT_NEAR(at(0, 0), -4.0f, 1e-5);  // 0.2 s before state 2 at 10 m/s
  EXPECT_NEAR(at(1, 0), -3.0f, 1e-5);
  EXPECT_NEAR(at(1, 2), 10.0f, 1e-6);
  EXPECT_EQ(at(0, 6), 1.0f);
  EXPECT_NEAR(at(3, 0), -1.0f, 1e-5);   // halfway between -2 and 0
  EXPECT_NEAR(at(3, 3), 1.0f, 1e-5);
  EXPECT_NEAR(at(3, 4), std::sqrt(0.5f), 1e-5);  // the heading halfway, renormalised
  EXPECT_NEAR(at(3, 5), std::sqrt(0.5f), 1e-5);
  EXPECT_EQ(at(3, 6), 1.0f);
  EXPECT_EQ(at(4, 0), 0.0f);  // observed states untouched
  // No observed state at all: nothing to fill from.
  std::vector<float> blank(3 * cp::kStateSize, 0.0f);
  cp::fill_history(blank.data(), 3, 0.1);
  EXPECT_EQ(blank, std::vector<float>(3 * cp::kStateSize, 0.0f));
  // Through the features of a model configured with it: a short history comes out whole.
  cp::ModelConfig c = cp::make_config(cp::ModelKind::Catf);
  c.history_fill = true;
  EXPECT_TRUE(cp::FeatureSpec::of(c, false).fill_history);
  EXPECT_TRUE(cp::config_from_text(cp::to_text(c), "test").history_fill);
}

TEST(PredictorFeatures, TheBusiestFrameIsTheEarliestWithTheMostAgents) {
  // Vehicle v drives frames 7v..7v+89: all six have 10 frames of history from frame 45 to 89.
  const catf::dataset::Recording rec = catf::test::road_recording(6, 90, 7);
  cp::FeatureSpec spec;
  spec.history = 10;
  spec.future = 0;
  EXPECT_EQ(cp::busiest_frame(rec, spec), 45);
  EXPECT_EQ(cp::agents_at_frame(rec, 0, 45, spec).size(), 6u);
  EXPECT_EQ(cp::agents_at_frame(rec, 0, 44, spec).size(), 5u);
  // A model that takes short histories still gets the frame where the agents have theirs whole
  // (all six present from frame 35, with 10 frames of history only from 45).
  spec.partial_history = true;
  EXPECT_EQ(cp::busiest_frame(rec, spec), 45);
  spec.history = 100;  // longer than any track: then the frame with the most agents at all
  EXPECT_EQ(cp::busiest_frame(rec, spec), 35);
  spec.partial_history = false;
  EXPECT_EQ(cp::busiest_frame(rec, spec), -1);
}

namespace {

// 1 s of history, 1 s of future, a 32 x 32 raster at 1 m/px.
cp::FeatureSpec raster_spec() {
  cp::FeatureSpec spec;
  spec.history = 10;
  spec.future = 10;
  spec.raster_size = 32;
  spec.raster_resolution = 1.0;
  return spec;
}

}  // namespace

TEST(PredictorFeatures, RastersAreRenderedOncePerSample) {
  const catf::dataset::Recording rec = catf::test::road_recording(4);
  const std::vector<catf::dataset::Recording> recs{rec};
  const catf::map::DrivableMap map = catf::test::road_map();
  const catf::map::GridIndex index = catf::map::GridIndex::build(map);
  const cp::FeatureSpec spec = raster_spec();
  const cp::MapContext context(&map, index, spec);
  cp::Features f{spec};
  cp::append_features(f, recs, {{0, 0, 20}, {0, 1, 30}}, context, 3, 2);
  ASSERT_EQ(f.raster.size(), 2u * 32 * 32 * 3);
  EXPECT_EQ(f.map_id[1], 3);
  // The agent sits on the road at a quarter from the left, mid height: drivable grey or its box.
  const std::uint8_t* px = f.raster_of(0) + 3 * (16 * 32 + 8);
  EXPECT_GT(int(px[0]) + px[1] + px[2], 0);
  // Far to the side (16 m left of a vehicle on a 12 m road, away from the side street) is background.
  const std::uint8_t* off = f.raster_of(0) + 3 * (0 * 32 + 2);
  EXPECT_EQ(int(off[0]) + off[1] + off[2], 0);
}

// unknown_outside_map: off in the presets and in model files without the key, kept by a model
// file, carried into the feature spec; the raster then paints beyond the map's extent (south of
// the road here) in kUnmappedColour while off-road ground inside the extent stays background.
TEST(PredictorFeatures, BeyondTheMapsExtentHasItsOwnColour) {
  EXPECT_FALSE(cp::make_config(cp::ModelKind::Catf).unknown_outside_map);
  cp::ModelConfig on = cp::make_config(cp::ModelKind::Catf);
  std::string text = cp::to_text(on);
  text.erase(text.find("unknown_outside_map=0\n"), std::string("unknown_outside_map=0\n").size());
  EXPECT_FALSE(cp::config_from_text(text, "old.catf").unknown_outside_map);
  on.unknown_outside_map = true;
  EXPECT_TRUE(cp::config_from_text(cp::to_text(on), "new.catf").unknown_outside_map);
  EXPECT_TRUE(cp::FeatureSpec::of(on, true).unknown_outside_map);

  const catf::dataset::Recording rec = catf::test::road_recording(2);
  const std::vector<catf::dataset::Recording> recs{rec};
  const catf::map::DrivableMap map = catf::test::road_map();  // extent x -200..400, y -6..200
  const catf::map::GridIndex index = catf::map::GridIndex::build(map);
  cp::FeatureSpec spec = raster_spec();
  spec.unknown_outside_map = true;
  cp::Features f{spec};
  cp::append_features(f, recs, {{0, 0, 20}}, cp::MapContext(&map, index, spec), 0, 1);
  const auto px = [&](int u, int v) { return f.raster_of(0) + 3 * (v * 32 + u); };
  // The vehicle drives east along y ~ 0 at pixel (8, 16): row 0 is 16 m to its left (y ~ 16, in
  // the extent, off the road), row 31 is 15 m to its right (y ~ -15, beyond the extent).
  EXPECT_EQ(int(px(2, 0)[0]) + px(2, 0)[1] + px(2, 0)[2], 0);
  const std::uint8_t* beyond = px(2, 31);
  EXPECT_EQ(beyond[0], cp::kUnmappedColour.r);
  EXPECT_EQ(beyond[1], cp::kUnmappedColour.g);
  EXPECT_EQ(beyond[2], cp::kUnmappedColour.b);
  // Features of the two kinds of raster do not mix.
  cp::FeatureSpec plain = spec;
  plain.unknown_outside_map = false;
  cp::Features g{plain};
  EXPECT_THROW(g.append(f, 0), cp::PredictorError);
}

TEST(PredictorConstantVelocity, RepeatsTheLastDisplacementAndScoresZeroOnConstantMotion) {
  const catf::dataset::Recording rec = catf::test::road_recording(8);
  const std::vector<catf::dataset::Recording> recs{rec};
  const catf::map::DrivableMap map = catf::test::road_map();
  const catf::map::GridIndex index = catf::map::GridIndex::build(map);
  const cp::Predictor cv = cp::Predictor::constant_velocity();
  EXPECT_EQ(cv.config().kind, cp::ModelKind::ConstantVelocity);
  cp::FeatureSpec spec = cv.feature_spec();
  spec.future = 50;
  cp::DataOptions options;
  options.stride = 5;
  const cp::Features f = cp::split_features({{"road", &map, &index, &recs}}, spec, catf::dataset::Split::None, options);
  ASSERT_GT(f.count, 3u);
  const std::vector<cp::AgentForecast> fc = cv.predict(f);
  ASSERT_EQ(fc.size(), f.count);
  EXPECT_EQ(fc[0].hypotheses(), 1u);
  EXPECT_EQ(fc[0].steps, 50u);
  EXPECT_DOUBLE_EQ(fc[0].confidences[0], 1.0);
  const cp::Metrics m = cp::evaluate(fc, f, {&index}).metrics;
  EXPECT_EQ(m.samples, f.count);
  EXPECT_LT(m.ade(1), 1e-4);
  EXPECT_LT(m.fde(1), 1e-4);
  EXPECT_EQ(m.offroad(1), 0.0);  // vehicles stay on the road
  EXPECT_NEAR(m.nll, 0.0, 1e-6);
  EXPECT_NEAR(m.offroad_exact, 1.0, 1e-12);  // exp(0)
  // The prediction file's rows are the forecasts' map-frame waypoints.
  const catf::feasibility::Predictions p = cp::to_predictions(fc);
  ASSERT_EQ(p.agents.size(), f.count);
  const catf::feasibility::GroundTruth g = cp::to_ground_truth(f);
  for (std::size_t t = 0; t < 50; ++t) {
    EXPECT_NEAR(p.waypoints[p.agents[0].offset + t].x, g.waypoints[t].x, 1e-4);
    EXPECT_NEAR(p.waypoints[p.agents[0].offset + t].y, g.waypoints[t].y, 1e-4);
  }
}

TEST(PredictorEvaluate, MinOverTheMostConfident) {
  // Two agents, two hypotheses each, by hand: the truth is at x = 1..4.
  cp::FeatureSpec spec;
  spec.history = 1;
  spec.future = 4;
  cp::Features f{spec};
  for (int i = 0; i < 2; ++i) {
    f.history.insert(f.history.end(), 2 * cp::kStateSize, 0.0f);
    for (int t = 1; t <= 4; ++t) f.future.insert(f.future.end(), {float(t), 0.0f});
    f.future_avail.insert(f.future_avail.end(), 4, 1);
    f.pose.insert(f.pose.end(), {0.0, 0.0, 0.0});
    f.map_id.push_back(0);
    f.scene_id.push_back("s");
    f.agent_id.push_back("a");  // the same id at two frames: matched by position, not by id
    f.frame_id.push_back(i);
    ++f.count;
  }
  const auto forecast = [](double c0, double off0, double off1) {
    cp::AgentForecast a;
    a.scene_id = "s";
    a.agent_id = "a";
    a.steps = 4;
    a.confidences = {c0, 1.0 - c0};
    for (double off : {off0, off1})
      for (int t = 1; t <= 4; ++t) a.xy.push_back({t + 0.0, off});
    return a;
  };
  // Agent 0: the confident hypothesis is 1 m off, the other exact. Agent 1: the confident one is exact.
  const std::vector<cp::AgentForecast> fc{forecast(0.8, 1.0, 0.0), forecast(0.7, 0.0, 3.0)};
  catf::map::DrivableMap map;
  catf::map::Polygon box;
  box.outer = {{-10, -2}, {10, -2}, {10, 2}, {-10, 2}};
  catf::map::add_polygon(map, box);
  const catf::map::GridIndex index = catf::map::GridIndex::build(map);
  cp::EvaluateOptions options;
  options.ks = {1, 2};
  const cp::Evaluation e = cp::evaluate(fc, f, {&index}, options);
  const cp::Metrics& m = e.metrics;
  EXPECT_EQ(e.predictions.agents[0].scene_id, "s@0");  // each sample by its frame, as --pred-out names it
  EXPECT_EQ(e.truth.agents[1].scene_id, "s@1");
  EXPECT_EQ(m.samples, 2u);
  EXPECT_NEAR(m.ade(1), 0.5, 1e-12);  // (1 + 0) / 2
  EXPECT_NEAR(m.ade(2), 0.0, 1e-12);
  EXPECT_NEAR(m.fde(1), 0.5, 1e-12);
  EXPECT_NEAR(m.offroad(1), 0.0, 1e-12);
  EXPECT_NEAR(m.offroad(2), 4.0 / 16.0, 1e-12);  // agent 1's second hypothesis is at y = 3
  // NLL by hand: -log(0.8 e^{-2} + 0.2) and -log(0.7 + 0.3 e^{-18}).
  const double nll0 = -std::log(0.8 * std::exp(-0.5 * 4.0) + 0.2), nll1 = -std::log(0.7 + 0.3 * std::exp(-0.5 * 36.0));
  EXPECT_NEAR(m.nll, (nll0 + nll1) / 2, 1e-9);
  EXPECT_NE(m.json().find("\"minADE_2\":"), std::string::npos);
}
