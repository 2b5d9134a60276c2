// Stopped agents: their history speed, the stay hypothesis in the coverage pool, per-agent
// calibrated confidences, the calibration's measurements, manifests that pin a file's split,
// and the metrics by group (moving, parked, parked off the map).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "catf/predictor/agent_metrics.h"
#include "catf/predictor/corpus.h"
#include "coverage.h"
#include "forecast.h"
#include "stationary.h"
#include "test_support.h"

namespace cp = catf::predictor;
namespace ci = catf::predictor::internal;
namespace fs = std::filesystem;
using torch::Tensor;

namespace {

// History states (x, y, vx, vy, sin, cos, observed) of `tokens` frames, t last at the origin.
std::vector<float> states(int tokens, const std::function<void(int, float*)>& at) {
  std::vector<float> s(static_cast<std::size_t>(tokens) * cp::kStateSize, 0.0f);
  for (int k = 0; k < tokens; ++k) {
    float* o = s.data() + k * cp::kStateSize;
    o[5] = 1.0f;
    o[6] = 1.0f;
    at(k, o);
  }
  return s;
}

}  // namespace

TEST(Stationary, HistorySpeedShrugsOffJitterAndAFlippedVelocity) {
  // Parked, seen by onboard perception: 5 cm of jitter, and a velocity of 1 m/s flipped in sign.
  const std::vector<float> parked = states(11, [](int k, float* o) {
    if (k < 10) o[0] = (k % 2 ? 0.05f : -0.05f), o[1] = 0.03f;
    o[2] = k % 2 ? 1.0f : -1.0f;
  });
  EXPECT_LT(ci::history_speed(parked.data(), 11, 0.1), 0.1);
  // Moving at 2 m/s: 2 m behind t a second ago.
  const std::vector<float> moving = states(11, [](int k, float* o) { o[0] = -0.2f * (10 - k), o[2] = 2.0f; });
  EXPECT_NEAR(ci::history_speed(moving.data(), 11, 0.1), 2.0, 1e-5);
  // Seen only at t: its own velocity; a gap in the history: from the oldest state observed.
  std::vector<float> fresh = moving;
  for (int k = 0; k < 10; ++k) std::fill_n(fresh.data() + k * cp::kStateSize, cp::kStateSize, 0.0f);
  fresh[10 * cp::kStateSize + 2] = 0.3f;
  EXPECT_NEAR(ci::history_speed(fresh.data(), 11, 0.1), 0.3, 1e-6);
  std::vector<float> gap = moving;
  std::fill_n(gap.data(), 5 * cp::kStateSize, 0.0f);
  EXPECT_NEAR(ci::history_speed(gap.data(), 11, 0.1), 2.0, 1e-5);
}

TEST(Stationary, StayEntriesByBinAndPlace) {
  EXPECT_EQ(ci::stay_entry(0.0, false), 0);
  EXPECT_EQ(ci::stay_entry(0.07, false), 1);
  EXPECT_EQ(ci::stay_entry(0.49, false), 4);
  EXPECT_EQ(ci::stay_entry(0.5, false), -1);  // moving
  EXPECT_EQ(ci::stay_entry(0.0, true), 5);
  EXPECT_EQ(ci::stay_entry(0.3, true), 8);
  cp::ModelConfig c;
  c.mode_selection = "coverage";
  c.decoder = "queries";
  c.stay_probabilities = {0.5, 0.4, 0.3, 0.2, 0.1, 0.99, 0.9, 0.8, 0.7, 0.6};
  EXPECT_NO_THROW(cp::validate(c));
  c.stay_probabilities.pop_back();
  EXPECT_THROW(cp::validate(c), cp::PredictorError);
}

TEST(Stationary, TheStayHypothesisMakesAStoppedCarsFirstOutputStayAndLeavesMovingOnesAlone) {
  // Both agents' model hypotheses drift 3 to 9 m; agent 0 is stopped (weight 0.9 for staying).
  const std::int64_t H = 10;
  Tensor traj = torch::zeros({2, 3, H, 2});
  for (std::int64_t a = 0; a < 2; ++a)
    for (std::int64_t m = 0; m < 3; ++m)
      for (std::int64_t h = 0; h < H; ++h) traj[a][m][h][0] = static_cast<float>(3 * (m + 1) * (h + 1)) / H;
  const Tensor logits = torch::zeros({2, 3});
  ci::CoverageOptions o;
  o.caps = {2.0, 0.0};
  o.stay = {0.9, 0.0};
  o.rank_confidences = {0.6, 0.4};
  o.confidences = "calibrated";
  for (int c = 0; c < cp::kConfidenceClasses; ++c)  // the stopped class, then the moving ones
    o.top_confidences.insert(o.top_confidences.end(), {0.05, 0.1, 0.15, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, c == 0 ? 0.95 : 0.5});
  o.speed_class = {0, 1};
  const ci::NetOutput out = ci::select_modes_by_coverage({traj, logits}, 2, o);
  EXPECT_EQ(out.traj[0][0].abs().max().item<double>(), 0.0) << "stays where it is";
  EXPECT_GT(out.traj[0][1][H - 1][0].item<double>(), 2.0) << "then a start";
  EXPECT_GT(out.traj[1][0][H - 1][0].item<double>(), 2.0) << "the moving agent has no stay hypothesis";
  // Confidences per agent: the stopped car's first output holds 0.9 + of the mixture (0.95).
  const Tensor conf = out.logits.exp();
  EXPECT_NEAR(conf[0][0].item<double>(), 0.95, 1e-6);
  EXPECT_NEAR(conf[0][1].item<double>(), 0.05, 1e-6);
  EXPECT_LT(conf[1][0].item<double>(), 0.95);
  for (std::int64_t a = 0; a < 2; ++a) {
    EXPECT_NEAR(conf[a].sum().item<double>(), 1.0, 1e-5);
    EXPECT_GE(conf[a][0].item<double>(), conf[a][1].item<double>()) << "the coverage order stays the confidence order";
  }
  // "mass": the shares themselves.
  o.confidences = "mass";
  const Tensor mass = ci::select_modes_by_coverage({traj, logits}, 2, o).logits.exp();
  EXPECT_NEAR(mass[0][0].item<double>(), 0.9 + 0.1 / 3.0, 1e-5);  // the stay and the 3 m hypothesis
}

TEST(Stationary, JitterMovesThePastOnlyAndLeavesUnobservedStatesEmpty) {
  cp::Features f;
  f.spec.history = 10;
  f.spec.future = 0;
  f.count = 400;
  const std::vector<float> s = states(11, [](int k, float* o) { o[6] = k == 0 ? 0.0f : 1.0f; });
  for (std::size_t i = 0; i < f.count; ++i) f.history.insert(f.history.end(), s.begin(), s.end());
  const cp::Features j = ci::with_jitter(f, 0.05, 7);
  double sum2 = 0.0, n = 0.0;
  for (std::size_t i = 0; i < j.count; ++i) {
    const float* h = j.history_of(i);
    EXPECT_EQ(h[0], 0.0f) << "an unobserved state stays empty";
    EXPECT_EQ(h[10 * cp::kStateSize], 0.0f) << "the present is the origin";
    for (int k = 1; k < 10; ++k) sum2 += h[k * cp::kStateSize] * h[k * cp::kStateSize], n += 1.0;
  }
  // Each past state's error less the present's: sqrt(2) x 5 cm per axis.
  EXPECT_NEAR(std::sqrt(sum2 / n), 0.05 * std::sqrt(2.0), 0.006);
  EXPECT_EQ(ci::with_jitter(f, 0.05, 7).history, j.history) << "seeded";
}

TEST(Stationary, CalibrationMeasuresStayProbabilitiesAndTopConfidences) {
  // Five stopped samples (one step of future): three on the road (two stay), two off it (both stay).
  cp::Features f;
  f.spec.history = 1;
  f.spec.future = 1;
  f.count = 5;
  const std::vector<float> s = states(2, [](int, float*) {});
  for (std::size_t i = 0; i < 5; ++i) f.history.insert(f.history.end(), s.begin(), s.end());
  f.future = {0.1f, 0.0f, 0.2f, 0.0f, 5.0f, 0.0f, 0.0f, 0.1f, 0.3f, 0.3f};
  f.future_avail.assign(5, 1);
  f.off_road = {0, 0, 0, 1, 1};
  const std::vector<double> q = ci::measure_stay_probabilities(f, 0.1);
  ASSERT_EQ(q.size(), 10u);
  EXPECT_NEAR(q[0], 3.0 / 5.0, 1e-12);  // (2 + 1) / (3 + 2)
  EXPECT_NEAR(q[5], 3.0 / 4.0, 1e-12);
  EXPECT_NEAR(q[1], 0.5, 1e-12);  // no sample
  // Top confidences: two outputs a sample (the first at the origin, the second at x = 5); the
  // first is the closest for samples 0, 1, 3, 4; masses 0.95 for them and 0.35 for sample 2.
  std::vector<float> xy, mass;
  for (std::size_t i = 0; i < 5; ++i) {
    xy.insert(xy.end(), {0.0f, 0.0f, 5.0f, 0.0f});
    mass.insert(mass.end(), {i == 2 ? 0.35f : 0.95f, i == 2 ? 0.65f : 0.05f});
  }
  const std::vector<double> top = ci::top_confidences(f, xy, mass, 2, 1, 0.1);
  ASSERT_EQ(top.size(), 40u);  // every sample is stopped: the first class; the others say 0.5
  EXPECT_NEAR(top[15], 0.5, 1e-12);
  EXPECT_NEAR(top[9], 5.0 / 6.0, 1e-9);  // (4 + 1) / (4 + 2)
  EXPECT_NEAR(top[3], 1.0 / 3.0, 1e-5);  // (0 + 1) / (1 + 2), pooled with the empty bins below (weight 1e-6 each)
  for (std::size_t b = 1; b < 10; ++b) EXPECT_GE(top[b], top[b - 1]) << "non-decreasing";
}

TEST(Stationary, AManifestPinsAFileToASplitAndLeavesTheOthersDealtAsBefore) {
  const fs::path dir = catf::test::temp_dir("pinned");
  const std::string map = catf::test::source_path("data/maps/demo_town.geojson");
  std::string dealt, pinned;
  for (int k = 0; k < 6; ++k) {
    const std::string name = "rec_" + std::to_string(k) + ".csv";
    catf::test::write_text(dir / name, catf::test::demo_road_tracks(80, 2, k));
    (k < 5 ? dealt : pinned) += map + " " + name + (k < 5 ? "\n" : " split=val\n");
  }
  catf::test::write_text(dir / "dealt.txt", dealt);
  catf::test::write_text(dir / "all.txt", dealt + pinned);
  std::vector<cp::RecordingFile> all = cp::read_manifest((dir / "all.txt").string());
  ASSERT_EQ(all.size(), 6u);
  EXPECT_EQ(all[5].split, catf::dataset::Split::Val);
  cp::FeatureSpec spec;
  spec.future = 20;
  const cp::Corpus with(all, spec, {});
  const cp::Corpus without(cp::read_manifest((dir / "dealt.txt").string()), spec, {});
  for (std::size_t i = 0; i < 5; ++i) EXPECT_EQ(with.file_split(i), without.file_split(i)) << "file " << i;
  EXPECT_EQ(with.file_split(5), catf::dataset::Split::Val);
  catf::test::write_text(dir / "bad.txt", map + " rec_0.csv split=holdout\n");
  catf::test::expect_error<catf::Error>([&] { cp::read_manifest((dir / "bad.txt").string()); },
                                        {"bad.txt: line 1", "split=holdout", "split=val"});
  fs::remove_all(dir);
}

TEST(Stationary, AgentMetricsSplitMovingParkedAndOffMapAndMeasureCalibration) {
  // Two samples of 2 future steps: a moving car (truth at x = 1, 2) and a car parked at (10, 0)
  // off the road (the map is a square around the origin); two hypotheses each.
  catf::map::DrivableMap map;
  map.report.file = "square";
  catf::map::Polygon square;
  square.outer = {{-5, -5}, {5, -5}, {5, 5}, {-5, 5}};
  square.id = "square";
  map.polygons.push_back(square);
  const catf::map::GridIndex index = catf::map::GridIndex::build(map);
  cp::Features f;
  f.spec.history = 1;
  f.spec.future = 2;
  f.count = 2;
  const std::vector<float> go = states(2, [](int k, float* o) { o[0] = k == 0 ? -1.0f : 0.0f, o[2] = 10.0f; });
  const std::vector<float> still = states(2, [](int, float*) {});
  f.history.insert(f.history.end(), go.begin(), go.end());
  f.history.insert(f.history.end(), still.begin(), still.end());
  f.future = {1, 0, 2, 0, 0, 0, 0, 0};
  f.future_avail.assign(4, 1);
  f.pose = {0, 0, 0, 10, 0, 0};
  f.map_id = {0, 0};
  catf::feasibility::Predictions p;
  const auto agent = [&](double c0, double c1, std::vector<catf::map::Point> w) {
    catf::feasibility::AgentPrediction a;
    a.steps = 2;
    a.offset = p.waypoints.size();
    a.confidences = {c0, c1};
    p.waypoints.insert(p.waypoints.end(), w.begin(), w.end());
    p.agents.push_back(a);
  };
  agent(0.7, 0.3, {{1, 0}, {3, 0}, {1, 0}, {2, 0}});       // top: ADE 0.5, FDE 1; the second is exact
  agent(0.9, 0.1, {{10, 0}, {10, 0}, {10, 3}, {10, 4}});   // top stays: drift 0
  const cp::AgentMetrics m = cp::agent_metrics(f, p, {&index});
  EXPECT_EQ(m.moving.samples, 1u);
  EXPECT_NEAR(m.moving.min_ade_1, 0.5, 1e-9);
  EXPECT_NEAR(m.moving.min_fde_1, 1.0, 1e-9);
  EXPECT_NEAR(m.moving.min_ade_6, 0.0, 1e-9);
  EXPECT_EQ(m.parked.samples, 1u);
  EXPECT_EQ(m.parked_off_map.samples, 1u);
  EXPECT_NEAR(m.parked.stay_rate, 1.0, 1e-12);
  EXPECT_NEAR(m.parked.drift_m, 0.0, 1e-12);
  EXPECT_NEAR(m.parked.offroad_rate_3, 1.0, 1e-12);  // every waypoint off the square
  // Reliability: 0.7 was not the closest (bin 7), 0.9 was (bin 9): ECE = (0.7 + 0.1) / 2.
  EXPECT_EQ(m.reliability[7].samples, 1u);
  EXPECT_NEAR(m.reliability[9].closest, 1.0, 1e-12);
  EXPECT_NEAR(m.confidence_ece, 0.4, 1e-9);
  EXPECT_EQ(m.moving_off_map.samples, 0u);  // the moving car is on the square

  // The moving car 20 m further left, off the square (its hypotheses with it): moving off the map.
  f.pose[0] = -20;
  for (std::size_t w = 0; w < 4; ++w) p.waypoints[w].x -= 20;
  const cp::AgentMetrics off = cp::agent_metrics(f, p, {&index});
  EXPECT_EQ(off.moving.samples, 1u);
  EXPECT_EQ(off.moving_off_map.samples, 1u);
  EXPECT_NEAR(off.moving_off_map.min_ade_1, 0.5, 1e-9);

  // A track with a gap: the parked car's last future step missing. It is judged at the last step
  // there is, so it stays parked, and its FDE is that step's.
  f.future_avail[3] = 0;
  const cp::AgentMetrics gap = cp::agent_metrics(f, p, {&index});
  EXPECT_EQ(gap.parked.samples, 1u);
  EXPECT_NEAR(gap.parked.min_fde_1, 0.0, 1e-12);
}
