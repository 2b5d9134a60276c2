// catf offroad-rate, metrics and filter, run as a user runs them; and the OctoMap example.
#include <gtest/gtest.h>

#include <filesystem>

#include "catf/feasibility/predictions.h"
#include "feasibility_test_support.h"
#include "gzip_support.h"

namespace {

using catf::test::json_value;
using CommandRun = catf::test::CliRun;

const std::string kDemoMap = catf::test::source_path("data/maps/demo_town.geojson");

std::string catf_bin() {
  const std::string bin = catf::test::bin_path("catf");
  EXPECT_TRUE(std::filesystem::exists(bin)) << bin << " is not built (build the catf target)";
  return bin;
}

// Demo town: the east-west road spans y = -7..7 for x in -150..150; (50, 30) is off every road.
const char* kPred =
    "scene_id,agent_id,mode,confidence,step,x,y\n"
    "s,a,0,0.6,1,20,1\ns,a,0,0.6,2,21,1\n"
    "s,a,1,0.4,1,50,30\ns,a,1,0.4,2,51,30\n"
    "s,b,0,1,1,-20,-1\ns,b,0,1,2,-21,-1\n";
const char* kTruth = "scene_id,agent_id,step,x,y\ns,a,1,20,1\ns,a,2,22,1\ns,b,1,-20,-1\ns,b,2,-21,-1\n";

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir = catf::test::temp_dir("feas_cli");
    pred = (dir / "pred.csv").string();
    truth = (dir / "truth.csv").string();
    catf::test::write_text(pred, kPred);
    catf::test::write_text(truth, kTruth);
  }
  void TearDown() override { std::filesystem::remove_all(dir); }
  CommandRun catf(const std::string& args) { return catf::test::run_catf(args); }
  std::filesystem::path dir;
  std::string pred, truth;
};

TEST_F(Cli, OffroadRateJsonAndText) {
  CommandRun r = catf("offroad-rate --map " + kDemoMap + " --pred " + pred + " --json");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NEAR(json_value(r.out, "offroad_rate"), 1.0 / 3.0, 1e-15);  // K=3: a's h1 (2 waypoints) of 6
  for (const char* key : {"offroad_rate", "offroad_waypoints", "waypoints", "agents", "hypotheses"})
    EXPECT_FALSE(std::isnan(json_value(r.out, key))) << key << " missing in " << r.out;
  EXPECT_EQ(json_value(r.out, "waypoints"), 6);
  EXPECT_EQ(json_value(r.out, "offroad_waypoints"), 2);
  EXPECT_EQ(json_value(r.out, "agents"), 2);
  EXPECT_EQ(json_value(r.out, "hypotheses"), 3);
  r = catf("offroad-rate --map " + kDemoMap + " --pred " + pred + " --k 1 --json");
  EXPECT_EQ(json_value(r.out, "offroad_rate"), 0.0);
  EXPECT_EQ(json_value(r.out, "k_used"), 1);
  // More than any agent has: a warning naming both, and the K used.
  r = catf("offroad-rate --map " + kDemoMap + " --pred " + pred + " --k 10 --json");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(json_value(r.out, "k"), 10);
  EXPECT_EQ(json_value(r.out, "k_used"), 2);
  EXPECT_NE(r.err.find("warning: --k 10, but the predictions of " + pred + " have at most 2 hypotheses an agent: r_o,2"),
            std::string::npos) << r.err;
  r = catf("offroad-rate --map " + kDemoMap + " --pred " + pred + " --k 10");
  EXPECT_NE(r.out.find("r_o,2 = "), std::string::npos) << r.out;
  r = catf("offroad-rate --map " + kDemoMap + " --pred " + pred + " --per-agent " + (dir / "agents.csv").string() +
           " --per-step " + (dir / "steps.csv").string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("r_o,2 = 0.333333"), std::string::npos) << r.out;
  EXPECT_EQ(catf::test::read_text(dir / "agents.csv"),
            "scene_id,agent_id,hypotheses,waypoints,offroad_waypoints,offroad_rate\ns,a,2,4,2,0.5\ns,b,1,2,0,0\n");
  EXPECT_EQ(catf::test::read_text(dir / "steps.csv"),
            "step,waypoints,offroad_waypoints,offroad_rate\n1,3,1,0.3333333333333333\n2,3,1,0.3333333333333333\n");
}

TEST_F(Cli, MetricsJsonHasEveryKeyForK136) {
  const CommandRun r = catf("metrics --map " + kDemoMap + " --pred " + pred + " --truth " + truth + " --json");
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* key : {"offroad_rate_1", "offroad_rate_3", "offroad_rate_6", "minADE_1", "minADE_3", "minADE_6",
                          "minFDE_1", "minFDE_3", "minFDE_6", "nll", "agents", "hypotheses"})
    EXPECT_FALSE(std::isnan(json_value(r.out, key))) << key << " missing in " << r.out;
  // a's top hypothesis is 1 m behind at step 2: ADE 0.5, FDE 1; b is exact.
  EXPECT_DOUBLE_EQ(json_value(r.out, "minADE_1"), 0.25);
  EXPECT_DOUBLE_EQ(json_value(r.out, "minFDE_1"), 0.5);
  EXPECT_DOUBLE_EQ(json_value(r.out, "offroad_rate_1"), 0.0);
  const CommandRun text = catf("metrics --map " + kDemoMap + " --pred " + pred + " --truth " + truth);
  EXPECT_EQ(text.status, 0);
  EXPECT_NE(text.out.find("neg_multi_log_likelihood"), std::string::npos);
}

TEST_F(Cli, FilterWritesTheFormatItReadAndLowersTheRate) {
  // Make the off-road hypothesis the most confident one.
  std::string swapped = kPred;
  swapped.replace(swapped.find("0.6,1,20"), 3, "0.3");
  swapped.replace(swapped.find("0.6,2,21"), 3, "0.3");
  swapped.replace(swapped.find("0.4,1,50"), 3, "0.7");
  swapped.replace(swapped.find("0.4,2,51"), 3, "0.7");
  catf::test::write_text(pred, swapped);
  const std::string out = (dir / "filtered.csv").string();
  CommandRun r = catf("filter --map " + kDemoMap + " --pred " + pred + " --out " + out + " --json");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(json_value(r.out, "agents_reordered"), 1);
  // The first hypothesis shows the filter's work; r_o,3 keeps both of a's hypotheses.
  EXPECT_EQ(json_value(r.out, "offroad_rate_1_before"), 0.5);
  EXPECT_EQ(json_value(r.out, "offroad_rate_1_after"), 0.0);
  EXPECT_EQ(json_value(r.out, "offroad_rate_3_before"), json_value(r.out, "offroad_rate_3_after"));
  r = catf("filter --map " + kDemoMap + " --pred " + pred + " --out " + out);
  EXPECT_NE(r.err.find("r_o,1 0.500000 -> 0.000000, r_o,3 0.333333 -> 0.333333"), std::string::npos) << r.err;
  const auto filtered = catf::feasibility::read_predictions(out);
  EXPECT_EQ(filtered.format, catf::feasibility::PredictionFormat::Long);
  EXPECT_EQ(filtered.hypothesis(0, 0)[0], (catf::map::Point{20, 1}));
  r = catf("offroad-rate --map " + kDemoMap + " --pred " + out + " --k 1 --json");
  EXPECT_EQ(json_value(r.out, "offroad_rate"), 0.0);
  r = catf("filter --map " + kDemoMap + " --pred " + pred + " --out " + out + " --hard --keep 1");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("wrote " + out), std::string::npos) << r.err;
  EXPECT_EQ(catf::feasibility::read_predictions(out).hypothesis_count(), 2u);

  // l5kit in, l5kit out.
  const std::string l5 = (dir / "l5.csv").string(), agents = (dir / "ag.csv").string();
  catf::test::write_text(l5, "timestamp,track_id,conf_0,conf_1,coord_x00,coord_y00,coord_x10,coord_y10\n"
                             "1,2,0.9,0.1,30,29,1,0\n");
  catf::test::write_text(agents, "timestamp,track_id,x,y\n1,2,20,1\n");
  r = catf("filter --map " + kDemoMap + " --pred " + l5 + " --agents " + agents + " --out " + out);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(catf::test::read_text(out).substr(0, 9), "timestamp");
  r = catf("offroad-rate --map " + kDemoMap + " --pred " + out + " --agents " + agents + " --k 1 --json");
  EXPECT_EQ(json_value(r.out, "offroad_rate"), 0.0) << r.out << r.err;
}

TEST_F(Cli, GzipPredictionsReadAsPlainOnes) {
  const std::string gz = (dir / "pred.csv.gz").string();
  catf::test::write_text(gz, catf::test::gzip(kPred));
  const CommandRun plain = catf("offroad-rate --map " + kDemoMap + " --pred " + pred + " --k 1 --json");
  const CommandRun zipped = catf("offroad-rate --map " + kDemoMap + " --pred " + gz + " --k 1 --json");
  ASSERT_EQ(zipped.status, 0) << zipped.err;
  EXPECT_EQ(json_value(zipped.out, "offroad_rate"), json_value(plain.out, "offroad_rate"));
  EXPECT_EQ(json_value(zipped.out, "waypoints"), json_value(plain.out, "waypoints"));
  // The library's own detection reads through the same path.
  EXPECT_EQ(catf::feasibility::detect_prediction_format(gz), catf::feasibility::PredictionFormat::Long);
}

TEST_F(Cli, BadUsageAndBadInput) {
  struct Case {
    std::string args, needle;
    int status;
  };
  const std::string l5 = (dir / "l5.csv").string();
  catf::test::write_text(l5, "timestamp,track_id,conf_0,coord_x00,coord_y00\n1,2,1,0,0\n");
  catf::test::write_text(dir / "nan.csv", "scene_id,agent_id,mode,confidence,step,x,y\ns,a,0,1,1,nan,0\n");
  catf::test::write_text(dir / "bad.bt", "nope\n");
  catf::test::write_text(dir / "blank.csv", std::string("\n") + kPred);
  std::filesystem::create_directories(dir / "a_dir");
  const std::vector<Case> cases = {
      {"offroad-rate --map " + kDemoMap, "--pred", 2},
      {"offroad-rate --pred " + pred, "--map", 2},
      {"offroad-rate --map " + kDemoMap + " --pred " + pred + " --k 0", "--k", 2},
      {"offroad-rate --map " + kDemoMap + " --pred " + pred + " --bogus", "--bogus", 2},
      {"offroad-rate --map " + kDemoMap + " --pred " + l5, "--agents", 2},
      {"offroad-rate --map " + kDemoMap + " --pred " + pred + " --absolute", "l5kit", 2},
      {"offroad-rate --map " + kDemoMap + " --pred " + pred + " --footprint 4,2", "--obstacles", 2},
      {"offroad-rate --map " + kDemoMap + " --pred " + (dir / "nan.csv").string(), "line 2: field x", 1},
      {"offroad-rate --map " + kDemoMap + " --pred " + (dir / "missing.csv").string(), "missing.csv", 1},
      {"offroad-rate --map " + kDemoMap + " --pred " + pred + " --obstacles " + (dir / "bad.bt").string(), "bad.bt", 1},
      // One line with no end: refused after 4 KiB, not read into memory whole.
      {"offroad-rate --map " + kDemoMap + " --pred " + pred + " --obstacles /dev/zero", "longer than 4096 bytes", 1},
      {"offroad-rate --map " + kDemoMap + " --pred " + (dir / "a_dir").string(), "is a directory", 1},
      {"offroad-rate --map " + kDemoMap + " --pred " + (dir / "blank.csv").string(), "line 1: blank line", 1},
      {"metrics --map " + kDemoMap + " --pred " + pred, "--truth", 2},
      {"metrics --map " + kDemoMap + " --pred " + pred + " --truth " + pred, "duplicate", 1},
      {"filter --map " + kDemoMap + " --pred " + pred, "--out", 2},
      {"filter --map " + kDemoMap + " --pred " + pred + " --out x.csv --lambda -1", "--lambda", 2},
      {"filter --map " + kDemoMap + " --pred " + pred + " --out x.csv --snap -1", "--snap", 2},
      {"offroad-rate --map " + kDemoMap + " --pred " + pred + " --snap 1", "--snap", 2},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.args);
    const CommandRun r = catf(c.args);
    EXPECT_EQ(r.status, c.status) << r.err;
    EXPECT_NE(r.err.find(c.needle), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
}

TEST(OctomapExample, ObstaclesRaiseTheRateAndFootprintsMore) {
  const std::string bin = catf::test::bin_path("obstacles_octomap");
  ASSERT_TRUE(std::filesystem::exists(bin)) << bin;
  const auto dir = catf::test::temp_dir("feas_example");
  const CommandRun r = catf::test::run_command(bin + " " + kDemoMap + " " + dir.string());
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string json = r.out.substr(r.out.rfind('{'));
  EXPECT_GT(json_value(json, "voxels_in_band"), 0);
  EXPECT_LT(json_value(json, "voxels_in_band"), json_value(json, "leaves"));  // ground and gantry left out
  EXPECT_GT(json_value(json, "offroad_rate_points"), json_value(json, "offroad_rate_map"));
  EXPECT_GT(json_value(json, "offroad_rate_footprint"), json_value(json, "offroad_rate_points"));
  EXPECT_TRUE(std::filesystem::exists(dir / "obstacles.bt"));
  // The same file through the command line.
  const std::string catf = catf::test::bin_path("catf");
  if (std::filesystem::exists(catf)) {
    const auto pred = dir / "p.csv";
    catf::test::write_text(pred, "scene_id,agent_id,mode,confidence,step,x,y\ns,a,0,1,1,38,1.75\ns,a,0,1,2,41,1.75\n");
    CommandRun c = catf::test::run_command(catf + " offroad-rate --map " + kDemoMap + " --pred " + pred.string() + " --obstacles " +
                        (dir / "obstacles.bt").string() + " --footprint 4.5,1.8 --json");
    ASSERT_EQ(c.status, 0) << c.err;
    EXPECT_EQ(json_value(c.out, "offroad_waypoints"), 2) << c.out;
    EXPECT_EQ(json_value(c.out, "obstacle_waypoints"), 2);
    EXPECT_TRUE(c.err.empty()) << c.err;
  }
  std::filesystem::remove_all(dir);
}

}  // namespace

TEST_F(Cli, FeasibilityReportsTheRoadKinematicsAndCollisions) {
  // Agent a drives east at 10 m/s along y = 1; p has stood at (30, 1) since frame 1.
  std::string tracks = "track_id,frame_id,timestamp_ms,agent_type,x,y,vx,vy,psi_rad,length,width\n";
  for (int f = 1; f <= 150; ++f) {
    tracks += "a," + std::to_string(f) + "," + std::to_string(100 * f) + ",car," + std::to_string(-100.0 + (f - 1)) +
              ",1,10,0,0,4.5,1.8\n";
    tracks += "p," + std::to_string(f) + "," + std::to_string(100 * f) + ",car,30,1,0,0,0,4.5,1.8\n";
  }
  const std::string tracks_path = (dir / "rec.csv").string();
  catf::test::write_text(tracks_path, tracks);
  // At frame 120 a is at x = 19: h0 (0.6) drives on through p, h1 (0.4) turns off at 20 m/s sideways.
  std::string p = "scene_id,agent_id,mode,confidence,step,x,y\n";
  for (int t = 1; t <= 30; ++t) {
    p += "rec@120,a,0,0.6," + std::to_string(t) + "," + std::to_string(19.0 + t) + ",1\n";
    p += "rec@120,a,1,0.4," + std::to_string(t) + "," + std::to_string(19.0 + t) + "," + std::to_string(1.0 + 2.0 * t) + "\n";
  }
  const std::string pred_path = (dir / "hyp.csv").string();
  catf::test::write_text(pred_path, p);
  const std::string base = "feasibility --map " + kDemoMap + " --pred " + pred_path;
  CommandRun r = catf(base + " --tracks " + tracks_path + " --json");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(json_value(r.out, "agents"), 1);
  EXPECT_EQ(json_value(r.out, "hypotheses"), 2);
  EXPECT_EQ(json_value(r.out, "agents_with_track"), 1);
  EXPECT_EQ(json_value(r.out, "stationary_agents"), 1);
  EXPECT_EQ(json_value(r.out, "collision_rate_1"), 1.0);
  EXPECT_EQ(json_value(r.out, "kinematic_rate_1"), 0.0);
  EXPECT_EQ(json_value(r.out, "offroad_rate_1"), 0.0);
  EXPECT_EQ(json_value(r.out, "collision_rate_3"), 0.5);
  EXPECT_EQ(json_value(r.out, "kinematic_rate_3"), 0.5);
  EXPECT_GT(json_value(r.out, "offroad_rate_3"), 0.0);
  EXPECT_EQ(json_value(r.out, "k_used_3"), 2);
  for (const char* key : {"offroad_rate_6", "offroad_hypothesis_rate_6", "kinematic_rate_6", "collision_rate_6", "waypoints",
                          "offroad_waypoints", "positions_outside_map"})
    EXPECT_FALSE(std::isnan(json_value(r.out, key))) << key << " missing in " << r.out;
  // catf metrics with --tracks reports the same kinematic and collision rates (truth: h0);
  // without --tracks they are null (no state at t to check against).
  std::string g = "scene_id,agent_id,step,x,y\n";
  for (int t = 1; t <= 30; ++t) g += "rec@120,a," + std::to_string(t) + "," + std::to_string(19.0 + t) + ",1\n";
  const std::string truth_path = (dir / "truth.csv").string();
  catf::test::write_text(truth_path, g);
  const std::string metrics = "metrics --map " + kDemoMap + " --pred " + pred_path + " --truth " + truth_path;
  CommandRun m = catf(metrics + " --tracks " + tracks_path + " --json");
  ASSERT_EQ(m.status, 0) << m.err;
  for (const char* key : {"kinematic_rate_1", "kinematic_rate_3", "collision_rate_1", "collision_rate_3"})
    EXPECT_EQ(json_value(m.out, key), json_value(r.out, key)) << key << ": " << m.out;
  m = catf(metrics + " --json");
  ASSERT_EQ(m.status, 0) << m.err;
  EXPECT_NE(m.out.find("\"kinematic_rate_3\":null"), std::string::npos) << m.out;
  // p stood for only 12 s: at --stationary-for 20 it is no obstacle.
  r = catf(base + " --tracks " + tracks_path + " --stationary-for 20 --json");
  EXPECT_EQ(json_value(r.out, "collision_rate_1"), 0.0);
  // Without tracks only the road is checked.
  r = catf(base + " --json");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(json_value(r.out, "kinematic_rate_3"), 0.0);
  EXPECT_EQ(json_value(r.out, "agents_with_track"), 0);
  // The scene by the recording's id needs the frame; bad limits are usage errors.
  catf::test::write_text(pred_path, "scene_id,agent_id,mode,confidence,step,x,y\nrec,a,0,1,1,20,1\n");
  r = catf(base + " --tracks " + tracks_path);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("--frame"), std::string::npos) << r.err;
  r = catf(base + " --tracks " + tracks_path + " --frame 120 --json");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(json_value(r.out, "agents_with_track"), 1);
  r = catf(base + " --limit car:max_lateral=-2");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("positive"), std::string::npos) << r.err;
  r = catf(base + " --limit tram:max_lateral=2");
  EXPECT_EQ(r.status, 2);
}
