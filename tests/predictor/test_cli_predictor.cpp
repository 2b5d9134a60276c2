// catf train and catf predict, run as a user runs them, on a hand-made road and a small town.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <sys/wait.h>

#include "catf/dataset/readers.h"
#include "catf/feasibility/predictions.h"
#include "predictor/predictor_test_support.h"
#include "test_support.h"

namespace fs = std::filesystem;

namespace {

using catf::test::CliRun;

CliRun run(const std::string& args, const fs::path&) { return catf::test::run_catf(args); }

using catf::test::json_value;

const char* kRoadGeojson =
    "{\"type\":\"FeatureCollection\",\"features\":["
    "{\"type\":\"Feature\",\"properties\":{},\"geometry\":{\"type\":\"Polygon\",\"coordinates\":"
    "[[[-200,-6],[400,-6],[400,6],[-200,6],[-200,-6]]]}},"
    "{\"type\":\"Feature\",\"properties\":{},\"geometry\":{\"type\":\"Polygon\",\"coordinates\":"
    "[[[100,6],[108,6],[108,200],[100,200],[100,6]]]}}]}";

class PredictorCli : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(fs::exists(catf::test::bin_path("catf"))) << "build the catf target first";
    dir = catf::test::temp_dir("pred_cli");
    map = (dir / "road.geojson").string();
    tracks = (dir / "road.csv").string();
    catf::test::write_text(map, kRoadGeojson);
    catf::dataset::write_interaction_csv(tracks, catf::test::road_recording(60, 90, 4));
  }
  void TearDown() override { fs::remove_all(dir); }
  fs::path dir;
  std::string map, tracks;
};

}  // namespace

TEST_F(PredictorCli, TrainOneEpochThenPredictEveryAgentAtAFrame) {
  const std::string model = (dir / "m.catf").string();
  CliRun r = run("train --map " + map + " --tracks " + tracks + " --kind catf --epochs 1 --batch 16 --out " + model +
                  " --json --quiet",
              dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_GT(json_value(r.out, "train_samples"), 16) << r.out;
  EXPECT_EQ(json_value(r.out, "epochs_run"), 1) << r.out;
  EXPECT_TRUE(fs::exists(model));
  EXPECT_TRUE(fs::exists(model + ".resume"));
  EXPECT_TRUE(fs::exists(model + ".png"));

  const std::string pred = (dir / "pred.csv").string();
  r = run("predict --model " + model + " --map " + map + " --tracks " + tracks + " --frame 100 --out " + pred + " --json",
          dir);
  ASSERT_EQ(r.status, 0) << r.err;
  // The cpu preset trains on cut histories, so it predicts every agent present at frame 100, its
  // history as long as it is: started at 0..100 and still there: 4 k <= 100, 4 k + 89 >= 100.
  int expected = 0;
  for (int k = 0; k < 60; ++k) expected += (4 * k <= 100 && 4 * k + 89 >= 100);
  EXPECT_EQ(json_value(r.out, "agents"), expected) << r.out;
  EXPECT_EQ(json_value(r.out, "hypotheses"), 6);
  const catf::feasibility::Predictions p = catf::feasibility::read_predictions(pred);
  ASSERT_EQ(p.agents.size(), static_cast<std::size_t>(expected));
  for (const auto& a : p.agents) {
    EXPECT_EQ(a.scene_id, "road");
    EXPECT_EQ(a.hypotheses(), 6u);
    EXPECT_EQ(a.steps, 50u);
    double sum = 0;
    for (double c : a.confidences) sum += c;
    EXPECT_NEAR(sum, 1.0, 1e-6);
  }
  // The filter keeps the format and the agents.
  const std::string filtered = (dir / "filtered.csv").string();
  r = run("predict --model " + model + " --map " + map + " --tracks " + tracks + " --frame 100 --out " + filtered +
              " --filter --keep 3",
          dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("filtered"), std::string::npos) << r.err;
  const catf::feasibility::Predictions q = catf::feasibility::read_predictions(filtered);
  ASSERT_EQ(q.agents.size(), p.agents.size());
  EXPECT_EQ(q.agents[0].hypotheses(), 3u);

  // Resume: one more epoch from the saved state.
  r = run("train --map " + map + " --tracks " + tracks + " --epochs 2 --batch 16 --out " + model + " --resume --json --quiet",
          dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("\"resumed\":true"), std::string::npos) << r.out;
  EXPECT_EQ(json_value(r.out, "epochs_run"), 1);
  EXPECT_EQ(json_value(r.out, "last_epoch"), 2);

  // Fine-tuning from the model: its architecture, a new run; architecture flags are refused.
  const std::string tuned = (dir / "tuned.catf").string();
  r = run("train --map " + map + " --tracks " + tracks + " --init " + model + " --epochs 1 --batch 16 --no-offroad-loss --out " +
              tuned + " --json --quiet",
          dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("\"kind\":\"catf\""), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"resumed\":false"), std::string::npos) << r.out;
  r = run("train --map " + map + " --tracks " + tracks + " --init " + model + " --kind tf --out " + tuned, dir);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("--kind cannot change an --init model"), std::string::npos) << r.err;
  r = run("train --map " + map + " --tracks " + tracks + " --init " + model + " --resume --out " + tuned, dir);
  EXPECT_EQ(r.status, 2) << r.err;
}

TEST_F(PredictorCli, ConstantVelocityNeedsNoModelFileAndIsExactOnTheRoad) {
  const std::string pred = (dir / "cv.csv").string();
  CliRun r = run("predict --model cv --map " + map + " --tracks " + tracks + " --out " + pred + " --json", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(json_value(r.out, "hypotheses"), 1);
  const catf::feasibility::Predictions p = catf::feasibility::read_predictions(pred);
  ASSERT_FALSE(p.agents.empty());
  // Vehicles drive straight at constant speed: the prediction is their future exactly.
  const catf::dataset::Recording rec = catf::dataset::read_interaction_csv(tracks).front();
  const std::string frame_list = r.out.substr(r.out.find("\"frames\":[") + 10);
  const long frame = std::strtol(frame_list.c_str(), nullptr, 10);
  const auto& a = p.agents[0];
  const catf::dataset::Track& t = rec.tracks[static_cast<std::size_t>(rec.find_track(a.agent_id))];
  for (std::size_t s = 0; s < a.steps; ++s) {
    const catf::dataset::AgentState* st = t.at(frame - rec.first_frame_id + 1 + static_cast<long>(s));
    if (!st) break;
    EXPECT_NEAR(p.waypoints[a.offset + s].x, st->x, 1e-3);
    EXPECT_NEAR(p.waypoints[a.offset + s].y, st->y, 1e-3);
  }
  // One hypothesis: said in the singular, r_o,1 once, with the filter too.
  r = run("predict --model cv --map " + map + " --tracks " + tracks + " --out " + pred + " --filter", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find(" 1 hypothesis of 50 steps"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("r_o,1", r.err.find("r_o,1") + 1), std::string::npos) << "r_o,1 said twice: " << r.err;
  EXPECT_NE(r.err.find(" filtered ("), std::string::npos) << r.err;
}

TEST_F(PredictorCli, TrajectronTrainsAndPredicts) {
  const std::string model = (dir / "t.catf").string();
  CliRun r = run("train --map " + map + " --tracks " + tracks + " --kind trajectron --epochs 1 --batch 16 --max-samples 64 --out " +
                     model + " --json --quiet",
                 dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("\"kind\":\"trajectron\""), std::string::npos) << r.out;
  const std::string pred = (dir / "t.csv").string();
  r = run("predict --model " + model + " --map " + map + " --tracks " + tracks + " --frame 100 --out " + pred + " --json", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(json_value(r.out, "hypotheses"), 6);
  const catf::feasibility::Predictions p = catf::feasibility::read_predictions(pred);
  ASSERT_FALSE(p.agents.empty());
  for (const auto& a : p.agents) EXPECT_EQ(a.hypotheses(), 6u);
  r = run("model-info " + model + " --json", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("\"kind\":\"trajectron\""), std::string::npos) << r.out;
}

TEST_F(PredictorCli, SyntheticTownByDefault) {
  const std::string model = (dir / "town.catf").string();
  const CliRun r = run("train --kind tf --town-size 3 --town-duration 90 --town-vehicles 20 --epochs 1 --max-samples 96 "
                    "--batch 32 --out " + model + " --json --quiet",
                    dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(json_value(r.out, "train_samples"), 96) << r.out;
  EXPECT_GT(json_value(r.out, "val_samples"), 0) << r.out;
  EXPECT_NE(r.out.find("\"kind\":\"tf\""), std::string::npos);
}

TEST_F(PredictorCli, BadUsageAndBadFiles) {
  const std::string pred = (dir / "p.csv").string();
  CliRun r = run("predict --model cv --map " + map + " --tracks " + tracks, dir);  // no --out
  EXPECT_EQ(r.status, 2) << r.err;
  r = run("predict --model cv --map " + map + " --tracks " + tracks + " --out " + pred + " --bogus", dir);
  EXPECT_EQ(r.status, 2);
  r = run("train --kind lstm --out " + (dir / "x.catf").string(), dir);
  EXPECT_EQ(r.status, 2) << r.err;
  r = run("train --map " + map, dir);  // --map without --tracks
  EXPECT_EQ(r.status, 2);
  const std::string broken = (dir / "broken.catf").string();
  catf::test::write_text(broken, "CATFMODL but not really");
  r = run("predict --model " + broken + " --map " + map + " --tracks " + tracks + " --out " + pred, dir);
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("broken.catf"), std::string::npos) << r.err;
  r = run("predict --model cv --map " + map + " --tracks " + tracks + " --frame 3 --out " + pred, dir);  // no history yet
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("history"), std::string::npos) << r.err;
  // A frame past the recording names where it runs; without --frame the busiest frame is said.
  r = run("predict --model cv --map " + map + " --tracks " + tracks + " --frame 500000 --out " + pred, dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--frame 500000 is outside " + tracks + ", whose frames run "), std::string::npos) << r.err;
  r = run("predict --model cv --map " + map + " --tracks " + tracks + " --out " + pred, dir);
  EXPECT_NE(r.err.find("(the busiest with whole histories; --frame chooses)"), std::string::npos) << r.err;
  r = run("train --resume --out " + (dir / "none.catf").string(), dir);
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("none.catf.resume"), std::string::npos) << r.err;
}
