// Inputs as people have them: gzip files, spreadsheet CSVs (byte order mark, upper-case
// headers), directories given for files, maps in degrees, tracks from another map, predictions
// that leave a small map. Every --json answer is parsed as JSON.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "gzip_support.h"
#include "test_support.h"

namespace {

using catf::test::CliRun;
using catf::test::run_catf;
using nlohmann::json;

const std::string kDemoMap = catf::test::source_path("data/maps/demo_town.geojson");

json parse_json(const CliRun& run) {
  try {
    return json::parse(run.out);
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not JSON: " << run.out << " (" << e.what() << ")";
    return json::object();
  }
}

TEST(CliRealInputs, QueryPointsKeepsEveryColumnAndReadsBomUpperCaseAndGzip) {
  const auto dir = catf::test::temp_dir("cli_points_real");
  const std::string text = "\xEF\xBB\xBFtrack_id,frame_id,X,Y\n1,5,0,0\n\"2,b\",6,100,100\n";
  catf::test::write_text(dir / "points.csv", text);
  catf::test::write_text(dir / "points.csv.gz", catf::test::gzip(text));
  for (const char* name : {"points.csv", "points.csv.gz"}) {
    const CliRun run = run_catf("query --map " + kDemoMap + " --points " + (dir / name).string());
    EXPECT_EQ(run.status, 0) << run.err;
    EXPECT_EQ(run.out, "track_id,frame_id,X,Y,drivable\n1,5,0,0,1\n\"2,b\",6,100,100,0\n") << name;
  }
  std::filesystem::remove_all(dir);
}

TEST(CliRealInputs, DirectoryWhereAFileIsExpectedIsAClearError) {
  const auto dir = catf::test::temp_dir("cli_dir_arg");
  CliRun run = run_catf("query --map " + dir.string() + " --xy 0 0");
  EXPECT_EQ(run.status, 1);
  EXPECT_NE(run.err.find(dir.string() + ": is a directory, not a map"), std::string::npos) << run.err;
  run = run_catf("query --map " + kDemoMap + " --points " + dir.string());
  EXPECT_EQ(run.status, 1);
  EXPECT_NE(run.err.find("is a directory, not a points file"), std::string::npos) << run.err;
  std::filesystem::remove_all(dir);
}

TEST(CliRealInputs, GzipTracksGiveTheSameStatsAsThePlainFile) {
  CATF_SHARED_OR_SKIP(plain, "interaction/vehicle_tracks_000.csv");
  const auto dir = catf::test::temp_dir("cli_gz_stats");
  const std::string packed = (dir / "vehicle_tracks_000.csv.gz").string();
  catf::test::write_text(packed, catf::test::gzip(catf::test::read_text(plain)));
  json a = parse_json(run_catf("dataset stats --tracks " + plain + " --json"));
  json b = parse_json(run_catf("dataset stats --tracks " + packed + " --json"));
  EXPECT_EQ(a["tracks"], 74);
  a.erase("source");
  b.erase("source");
  EXPECT_EQ(a, b);
  std::filesystem::remove_all(dir);
}

TEST(CliRealInputs, MapInDegreesWithoutAnOriginWarns) {
  const auto dir = catf::test::temp_dir("cli_degrees");
  const std::string path = (dir / "lonlat.geojson").string();
  catf::test::write_text(path, R"({"type": "Polygon", "coordinates": [[[8.4, 49.0], [8.401, 49.0], [8.401, 49.0002], [8.4, 49.0]]]})");
  CliRun run = run_catf("map-info --map " + path);
  EXPECT_EQ(run.status, 0) << run.err;
  EXPECT_NE(run.err.find("look like longitude/latitude"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("--origin"), std::string::npos) << run.err;
  run = run_catf("map-info --map " + path + " --origin 49.0,8.4");
  EXPECT_EQ(run.status, 0) << run.err;
  EXPECT_EQ(run.err.find("longitude/latitude"), std::string::npos) << run.err;
  run = run_catf("map-info --map " + kDemoMap);  // metres: no warning
  EXPECT_EQ(run.err.find("longitude/latitude"), std::string::npos) << run.err;
  run = run_catf("map-info --map " + path + " --origin 85,8.4");  // beyond UTM: a value the flag does not take
  EXPECT_EQ(run.status, 2) << run.err;
  EXPECT_NE(run.err.find("is not a latitude in [-84, 84]"), std::string::npos) << run.err;
  std::filesystem::remove_all(dir);
}

TEST(CliRealInputs, AMapTheGridCannotHoldIsAnErrorNamingTheFile) {
  const auto dir = catf::test::temp_dir("cli_huge_map");
  const std::string path = (dir / "huge.geojson").string();
  catf::test::write_text(path, R"({"type":"Polygon","coordinates":[[[-1e308,0],[1e308,0],[0,1]]]})");  // hung before
  const CliRun run = run_catf("map-info --map " + path);
  EXPECT_EQ(run.status, 1) << run.err;
  EXPECT_NE(run.err.find(path + ": map coordinates"), std::string::npos) << run.err;
  std::filesystem::remove_all(dir);
}

TEST(CliRealInputs, TracksFromAnotherMapWarnAndLeaveTheMapCounted) {
  const auto dir = catf::test::temp_dir("cli_far_tracks");
  const std::string far = (dir / "far.csv").string(), near = (dir / "near.csv").string();
  catf::test::write_text(far, catf::test::demo_road_tracks(80, 1, 5000.0));
  catf::test::write_text(near, catf::test::demo_road_tracks(80));
  const std::string eval = "eval --model cv --split all --json --map " + kDemoMap + " --tracks ";
  CliRun run = run_catf(eval + far);
  EXPECT_EQ(run.status, 0) << run.err;
  EXPECT_NE(run.err.find("100.0 % of the track positions (80 of 80) lie outside the map's extent"), std::string::npos)
      << run.err;
  json j = parse_json(run);
  EXPECT_EQ(j["offroad_rate_1"], 1.0);
  EXPECT_EQ(j["outside_map_rate"], 1.0);
  // Left out of r_o: nothing is counted, so the rate is 0 of 0.
  j = parse_json(run_catf(eval + far + " --unmapped exclude"));
  EXPECT_EQ(j["offroad_rate_1"], 0.0);
  EXPECT_EQ(j["outside_map_rate"], 1.0);
  run = run_catf(eval + near);
  EXPECT_EQ(run.status, 0) << run.err;
  EXPECT_EQ(run.err.find("outside the map's extent"), std::string::npos) << run.err;
  EXPECT_EQ(parse_json(run)["outside_map_rate"], 0.0);
  std::filesystem::remove_all(dir);
}

TEST(CliRealInputs, PositionsThatDoNotFitTheMapWarnWithTheirNumbersInEveryCommand) {
  const auto dir = catf::test::temp_dir("cli_plausible");
  const std::string far = (dir / "far.csv").string(), near = (dir / "near.csv").string();
  catf::test::write_text(far, catf::test::demo_road_tracks(80, 1, 5000.0));
  catf::test::write_text(near, catf::test::demo_road_tracks(80));
  const std::string pred = (dir / "pred.csv").string(), truth = (dir / "truth.csv").string();
  // predict: the track positions; then offroad-rate and filter: the predicted positions at t;
  // eval: the samples' positions; metrics: the ground truth's.
  CliRun run = run_catf("predict --model cv --map " + kDemoMap + " --tracks " + far + " --frame 30 --json --out " + pred);
  ASSERT_EQ(run.status, 0) << run.err;
  EXPECT_NE(run.err.find("warning: " + far + " on " + kDemoMap + ": 100.0 % of the 80 track positions lie outside"),
            std::string::npos) << run.err;
  EXPECT_EQ(parse_json(run)["positions_outside_map"], 1.0);
  for (const std::string cmd : {"offroad-rate", "filter"}) {
    run = run_catf(cmd + " --map " + kDemoMap + " --pred " + pred + " --json" + (cmd == "filter" ? " --out " + pred + ".f" : ""));
    ASSERT_EQ(run.status, 0) << cmd << ": " << run.err;
    EXPECT_NE(run.err.find("warning: " + pred + " on " + kDemoMap + ": 100.0 % of the 1 predicted positions at t"),
              std::string::npos) << cmd << ": " << run.err;
    EXPECT_EQ(parse_json(run)["positions_outside_map"], 1.0) << cmd;
  }
  run = run_catf("eval --model cv --split all --json --map " + kDemoMap + " --tracks " + far + " --truth-out " + truth);
  EXPECT_NE(run.err.find("positions at t lie outside the map's extent"), std::string::npos) << run.err;
  EXPECT_EQ(parse_json(run)["positions_outside_map"], 1.0);
  run = run_catf("metrics --map " + kDemoMap + " --pred " + pred + " --truth " + truth + " --json");
  EXPECT_NE(run.err.find("warning: " + truth + " on " + kDemoMap), std::string::npos) << run.err;
  // Tracks on their own map: no warning, and the shares in --json.
  run = run_catf("predict --model cv --map " + kDemoMap + " --tracks " + near + " --frame 30 --json --out " + pred);
  ASSERT_EQ(run.status, 0) << run.err;
  EXPECT_EQ(run.err.find("warning"), std::string::npos) << run.err;
  EXPECT_EQ(parse_json(run)["positions_outside_map"], 0.0);
  EXPECT_EQ(parse_json(run)["positions_not_drivable"], 0.0);
  const std::string ep0 = catf::test::shared_data("interaction/DR_USA_Intersection_EP0.osm");
  if (std::filesystem::exists(ep0)) {  // a real recording on its own map: no warning
    run = run_catf("predict --model cv --map " + ep0 + " --tracks " + catf::test::shared_data("interaction/vehicle_tracks_000.csv") +
                   " --json --out " + pred);
    ASSERT_EQ(run.status, 0) << run.err;
    EXPECT_EQ(run.err.find("warning"), std::string::npos) << run.err;
    EXPECT_LT(parse_json(run)["positions_not_drivable"].get<double>(), 0.01);
  }
  std::filesystem::remove_all(dir);
}

TEST(CliRealInputs, OffroadRateCountsWaypointsOutsideTheMapApart) {
  const auto dir = catf::test::temp_dir("cli_outside_rate");
  // Agent a: one hypothesis on the road, one off-road inside the map (50, 30), one far outside
  // the map's extent (1000, 1000); two steps each.
  const std::string pred = (dir / "pred.csv").string();
  catf::test::write_text(pred,
                         "scene_id,agent_id,mode,confidence,step,x,y\n"
                         "s,a,0,0.5,1,20,1\ns,a,0,0.5,2,21,1\n"
                         "s,a,1,0.3,1,50,30\ns,a,1,0.3,2,51,30\n"
                         "s,a,2,0.2,1,1000,1000\ns,a,2,0.2,2,1001,1000\n");
  json count = parse_json(run_catf("offroad-rate --map " + kDemoMap + " --pred " + pred + " --json"));
  EXPECT_DOUBLE_EQ(count["offroad_rate"].get<double>(), 4.0 / 6.0);
  EXPECT_DOUBLE_EQ(count["outside_map_rate"].get<double>(), 2.0 / 6.0);
  EXPECT_EQ(count["outside_waypoints"], 2);
  EXPECT_EQ(count["unmapped"], "count");
  json exclude = parse_json(run_catf("offroad-rate --map " + kDemoMap + " --pred " + pred + " --unmapped exclude --json"));
  EXPECT_DOUBLE_EQ(exclude["offroad_rate"].get<double>(), 2.0 / 4.0);
  EXPECT_EQ(exclude["waypoints"], 4);
  EXPECT_DOUBLE_EQ(exclude["outside_map_rate"].get<double>(), 2.0 / 6.0);
  const CliRun bad = run_catf("offroad-rate --map " + kDemoMap + " --pred " + pred + " --unmapped maybe");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("--unmapped must be count or exclude"), std::string::npos) << bad.err;
  std::filesystem::remove_all(dir);
}

}  // namespace
