// catf query / map-info / index, run as a user would run them.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "test_support.h"

namespace {

using catf::test::CliRun;
using catf::test::run_catf;

const std::string kDemoMap = catf::test::source_path("data/maps/demo_town.geojson");

TEST(CliQuery, XyPrintsCsvRow) {
  const CliRun inside = run_catf("query --map " + kDemoMap + " --xy 0 0");
  EXPECT_EQ(inside.status, 0) << inside.err;
  EXPECT_EQ(inside.out, "x,y,drivable\n0,0,1\n");
  const CliRun outside = run_catf("query --map " + kDemoMap + " --xy 100.5 -100");
  EXPECT_EQ(outside.out, "x,y,drivable\n100.5,-100,0\n");
}

TEST(CliQuery, PointsFileKeepsOrderAndText) {
  const auto dir = catf::test::temp_dir("cli_points");
  const auto points = dir / "points.csv";
  catf::test::write_text(points, "x,y\n0,0\n100,100\n-100,1.5\n7,7\n7.000001,7.000001\n90,60\n90,45\n");
  const CliRun run = run_catf("query --map " + kDemoMap + " --points " + points.string());
  EXPECT_EQ(run.status, 0) << run.err;
  // (7,7) is the crossing box's corner: edges are drivable. (90,60) is in the roundabout's island.
  EXPECT_EQ(run.out, "x,y,drivable\n0,0,1\n100,100,0\n-100,1.5,1\n7,7,1\n7.000001,7.000001,0\n90,60,0\n90,45,1\n");
  const CliRun json = run_catf("query --map " + kDemoMap + " --points " + points.string() + " --json");
  EXPECT_EQ(json.status, 0);
  EXPECT_NE(json.out.find("\"points\":7,\"drivable\":4,\"not_drivable\":3"), std::string::npos) << json.out;
  std::filesystem::remove_all(dir);
}

TEST(CliQuery, BadInputGivesOneLineAndNonZeroExit) {
  const auto dir = catf::test::temp_dir("cli_bad");
  catf::test::write_text(dir / "nan.csv", "x,y\n1,2\nnan,3\n");
  catf::test::write_text(dir / "header.csv", "a,b\n1,2\n");
  catf::test::write_text(dir / "short.csv", "x,y\n1\n");
  catf::test::write_text(dir / "broken.geojson", "{\"type\": \"FeatureCollection\", \"features\": [");
  struct Case {
    std::string args, needle;
    int status;
  };
  const std::vector<Case> cases = {
      {"query --map " + kDemoMap + " --points " + (dir / "nan.csv").string(), "line 3", 1},
      {"query --map " + kDemoMap + " --points " + (dir / "header.csv").string(), "header", 1},
      {"query --map " + kDemoMap + " --points " + (dir / "short.csv").string(), "line 2", 1},
      {"query --map " + (dir / "broken.geojson").string() + " --xy 0 0", "broken.geojson", 1},
      {"query --map " + (dir / "missing.osm").string() + " --xy 0 0", "missing.osm", 1},
      {"query --map " + kDemoMap + " --xy 0 inf", "--xy", 2},
      {"query --map " + kDemoMap, "--points", 2},
      {"query --map " + kDemoMap + " --xy 0 0 --bogus", "--bogus", 2},
      {"query --map " + kDemoMap + " --format shapefile --xy 0 0", "shapefile", 2},  // a flag value: usage
      {"frobnicate", "frobnicate", 2},
  };
  for (const Case& c : cases) {
    const CliRun run = run_catf(c.args);
    EXPECT_EQ(run.status, c.status) << c.args << "\n" << run.err;
    EXPECT_NE(run.err.find(c.needle), std::string::npos) << c.args << "\n" << run.err;
    EXPECT_EQ(std::count(run.err.begin(), run.err.end(), '\n'), 1) << c.args << "\n" << run.err;
    EXPECT_TRUE(run.out.empty()) << c.args;
  }
  std::filesystem::remove_all(dir);
}

TEST(CliQuery, SavedIndexAnswersTheSame) {
  const auto dir = catf::test::temp_dir("cli_index");
  const std::string index = (dir / "town.catfidx").string();
  const CliRun built = run_catf("index --map " + kDemoMap + " --out " + index);
  ASSERT_EQ(built.status, 0) << built.err;
  const CliRun a = run_catf("query --map " + index + " --xy -100 1.5");
  EXPECT_EQ(a.out, "x,y,drivable\n-100,1.5,1\n") << a.err;
  const CliRun info = run_catf("map-info --map " + index + " --json");
  EXPECT_EQ(info.status, 0) << info.err;
  EXPECT_NE(info.out.find("\"format\":\"catf-index\""), std::string::npos) << info.out;
  std::filesystem::remove_all(dir);
}

TEST(CliMapInfo, ReportsCountsAndGrid) {
  const CliRun run = run_catf("map-info --map " + kDemoMap + " --json");
  ASSERT_EQ(run.status, 0) << run.err;
  EXPECT_NE(run.out.find("\"format\":\"geojson\""), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("\"polygons\":116"), std::string::npos) << run.out;
  for (const char* key : {"\"extent\"", "\"grid\"", "\"boundary\"", "\"build_ms\"", "\"index_bytes\""})
    EXPECT_NE(run.out.find(key), std::string::npos) << key;
  const CliRun text = run_catf("map-info --map " + kDemoMap);
  EXPECT_NE(text.out.find("cells"), std::string::npos);
}

TEST(CliMapInfo, SharedEp0Map) {
  CATF_SHARED_OR_SKIP(osm, "interaction/DR_USA_Intersection_EP0.osm");
  const CliRun run = run_catf("map-info --map " + osm + " --json");
  ASSERT_EQ(run.status, 0) << run.err;
  EXPECT_NE(run.out.find("\"format\":\"lanelet2\""), std::string::npos) << run.out;
  const CliRun q = run_catf("query --map " + osm + " --origin 0,0 --xy 965.783 988.577");
  EXPECT_EQ(q.out, "x,y,drivable\n965.783,988.577,1\n") << q.err;  // first state of track 1
}

}  // namespace
