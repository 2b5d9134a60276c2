// Horizons and histories: eval and predict on the first seconds of a model's horizon, metrics on
// the first steps, and what an empty split says.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <filesystem>

#include "test_support.h"

namespace {

using catf::test::CliRun;
using catf::test::run_catf;

const std::string kDemoMap = catf::test::source_path("data/maps/demo_town.geojson");

TEST(CliHorizons, EvalOnTheFirstSecondsAndAClearEmptySplit) {
  const auto dir = catf::test::temp_dir("cli_horizons");
  const std::string short_file = (dir / "short.csv").string(), long_file = (dir / "long.csv").string();
  catf::test::write_text(short_file, catf::test::demo_road_tracks(50));
  catf::test::write_text(long_file, catf::test::demo_road_tracks(120));
  const std::string base = "eval --model cv --no-cache --json --split all --map " + kDemoMap + " --tracks ";
  CliRun r = run_catf(base + short_file);
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("a sample needs 61 consecutive frames of one agent"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("the longest track has 50"), std::string::npos) << r.err;
  r = run_catf("eval --model cv --no-cache --json --split test --map " + kDemoMap + " --tracks " + short_file);
  EXPECT_NE(r.err.find("--split all takes every sample"), std::string::npos) << r.err;
  // 3 s of future: a sample needs 41 frames, so the 50-frame track has one (t = 10).
  r = run_catf(base + short_file + " --future 3");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["samples"], 1);
  EXPECT_NEAR(j["minADE_1"].get<double>(), 0.0, 1e-9);  // constant velocity on a constant-velocity car
  r = run_catf(base + long_file);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto five = nlohmann::json::parse(r.out);
  r = run_catf(base + long_file + " --future 3");
  const auto three = nlohmann::json::parse(r.out);
  EXPECT_GT(three["samples"].get<int>(), five["samples"].get<int>());
  for (const char* bad : {" --future 7", " --future 0", " --future 2.55", " --history 2"}) {
    r = run_catf(base + long_file + bad);
    EXPECT_EQ(r.status, 2) << bad << ": " << r.err;
  }
  std::filesystem::remove_all(dir);
}

TEST(CliHorizons, MetricsOnTheFirstStepsAndFdeWhereTheTruthEnds) {
  const auto dir = catf::test::temp_dir("cli_steps");
  const std::string pred = (dir / "pred.csv").string(), truth = (dir / "truth.csv").string();
  // Three steps; the truth's third step is unavailable. The hypothesis is 1 m off at step 2, 10 m at step 3.
  catf::test::write_text(pred, "scene_id,agent_id,mode,confidence,step,x,y\ns,a,0,1,1,20,1\ns,a,0,1,2,22,1\ns,a,0,1,3,40,1\n");
  catf::test::write_text(truth, "scene_id,agent_id,step,x,y,avail\ns,a,1,20,1,1\ns,a,2,21,1,1\ns,a,3,30,1,0\n");
  const std::string base = "metrics --map " + kDemoMap + " --pred " + pred + " --truth " + truth + " --json";
  CliRun r = run_catf(base);
  ASSERT_EQ(r.status, 0) << r.err;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_DOUBLE_EQ(j["minFDE_1"].get<double>(), 1.0);  // at step 2, where the truth ends
  r = run_catf(base + " --steps 1");
  ASSERT_EQ(r.status, 0) << r.err;
  j = nlohmann::json::parse(r.out);
  EXPECT_DOUBLE_EQ(j["minFDE_1"].get<double>(), 0.0);
  EXPECT_DOUBLE_EQ(j["minADE_1"].get<double>(), 0.0);
  EXPECT_EQ(run_catf(base + " --steps 0").status, 2);
  r = run_catf(base + " --steps 4");  // longer than the files: refused, not measured on 3 steps
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--steps 4 is longer than the files: " + pred + " has 3 steps (agent a of scene s, line 2), " +
                       truth + " has 3 steps (agent a of scene s, line 2)"),
            std::string::npos)
      << r.err;
  r = run_catf(base + " --steps 3");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_DOUBLE_EQ(nlohmann::json::parse(r.out)["minFDE_1"].get<double>(), 1.0);
  // A ground truth shorter than the predictions and --steps: refused too, naming both lengths.
  const std::string short_truth = (dir / "short_truth.csv").string();
  catf::test::write_text(short_truth, "scene_id,agent_id,step,x,y\ns,a,1,20,1\ns,a,2,21,1\n");
  r = run_catf("metrics --map " + kDemoMap + " --pred " + pred + " --truth " + short_truth + " --steps 3");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find(pred + " has 3 steps (agent a of scene s, line 2), " + short_truth + " has 2 steps"), std::string::npos)
      << r.err;
  std::filesystem::remove_all(dir);
}

}  // namespace
