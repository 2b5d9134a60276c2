// catf dataset stats, catf render and catf generate, run as a user would run them.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "catf/dataset/raster.h"
#include "catf/dataset/readers.h"
#include "test_support.h"

namespace {

using catf::test::CliRun;
using catf::test::run_catf;

#define CATF_CLI_OR_SKIP()                                                          \
  if (!std::filesystem::exists(catf::test::bin_path("catf"))) GTEST_SKIP() << "catf not built"

}  // namespace

TEST(CliDataset, StatsJsonOnTheSharedData) {
  CATF_CLI_OR_SKIP();
  CATF_SHARED_OR_SKIP(csv, "interaction/vehicle_tracks_000.csv");
  const CliRun r = run_catf("dataset stats --tracks " + csv + " --json");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.out.rfind("{\"tracks\":74,\"states\":14118,\"frames\":3007,\"duration_s\":300.600,\"types\":{\"car\":74}", 0), 0u) << r.out;
  CATF_SHARED_OR_SKIP(zarr, "l5kit/single_scene.zarr");
  const CliRun z = run_catf("dataset stats --tracks " + zarr + " --json");
  EXPECT_EQ(z.status, 0) << z.err;
  EXPECT_NE(z.out.find("\"tracks\":1653,\"states\":20802,\"frames\":248,\"duration_s\":24.700"), std::string::npos) << z.out;
  EXPECT_NE(z.out.find("\"types\":{\"car\":329,\"cyclist\":14,\"pedestrian\":26,\"unknown\":1284}"), std::string::npos) << z.out;
  const CliRun text = run_catf("dataset stats --tracks " + zarr);
  EXPECT_NE(text.out.find("1653 tracks, 20802 states"), std::string::npos) << text.out;
}

TEST(CliDataset, GenerateThenStatsThenRender) {
  CATF_CLI_OR_SKIP();
  const auto dir = catf::test::temp_dir("dataset_cli_gen");
  const std::string town = (dir / "town").string();
  const CliRun g = run_catf("generate --seed 3 --duration 60 --out " + town + " --json");
  ASSERT_EQ(g.status, 0) << g.err;
  for (const char* key : {"\"four_way\":", "\"roundabouts\":", "\"vehicles\":", "\"samples\":", "\"mean_speed\":"})
    EXPECT_NE(g.out.find(key), std::string::npos) << key << " in " << g.out;
  ASSERT_TRUE(std::filesystem::exists(dir / "town" / "map.geojson"));
  ASSERT_TRUE(std::filesystem::exists(dir / "town" / "tracks.csv"));
  ASSERT_TRUE(std::filesystem::exists(dir / "town" / "town.json"));
  const CliRun s = run_catf("dataset stats --tracks " + town + "/tracks.csv --json");
  EXPECT_EQ(s.status, 0) << s.err;
  EXPECT_NE(s.out.find("\"frames\":600,"), std::string::npos) << s.out;

  // Render agent 1 at a frame it is present in, then with predictions.
  const catf::dataset::Recording rec = catf::dataset::read_tracks(town + "/tracks.csv").at(0);
  const catf::dataset::Track& t = rec.tracks.at(static_cast<std::size_t>(rec.find_track("1")));
  const std::int64_t frame = rec.first_frame_id + t.first_frame + 20;
  const std::string png = (dir / "a.png").string();
  const std::string base = "render --map " + town + "/map.geojson --tracks " + town + "/tracks.csv --agent 1 --frame " + std::to_string(frame);
  const CliRun r = run_catf(base + " --out " + png);
  ASSERT_EQ(r.status, 0) << r.err;
  const catf::dataset::Image img = catf::dataset::read_png(png);
  EXPECT_EQ(img.width, 800);  // the default: 800 px, a view of 100 m
  EXPECT_EQ(img.height, 800);
  const catf::dataset::AgentState& now = *t.at(frame - rec.first_frame_id);
  std::string pred = "scene_id,agent_id,mode,confidence,step,x,y\n";
  for (int mode = 0; mode < 3; ++mode)
    for (int step = 1; step <= 50; ++step) {
      const double ang = now.heading + 0.3 * (mode - 1) * step / 50.0;
      pred += "tracks,1," + std::to_string(mode) + "," + (mode == 1 ? "0.6" : "0.2") + "," + std::to_string(step) + "," +
              std::to_string(now.x + 0.8 * step * std::cos(ang)) + "," + std::to_string(now.y + 0.8 * step * std::sin(ang)) + "\n";
    }
  catf::test::write_text(dir / "pred.csv", pred);
  const std::string png2 = (dir / "b.png").string();
  const CliRun p = run_catf(base + " --out " + png2 + " --pred " + (dir / "pred.csv").string() + " --size 448 --resolution 0.125");
  ASSERT_EQ(p.status, 0) << p.err;
  EXPECT_EQ(catf::dataset::read_png(png2).width, 448);
  // Several --pred files: one labelled panel each, side by side (4 px apart), each the single
  // picture's size; the panels differ where their hypotheses are drawn.
  std::string straight = "scene_id,agent_id,mode,confidence,step,x,y\n";
  for (int step = 1; step <= 50; ++step)
    straight += "tracks,1,0,1," + std::to_string(step) + "," + std::to_string(now.x + 0.8 * step * std::cos(now.heading)) + "," +
                std::to_string(now.y + 0.8 * step * std::sin(now.heading)) + "\n";
  catf::test::write_text(dir / "straight.csv", straight);
  const std::string png3 = (dir / "c.png").string();
  const std::string two = " --pred " + (dir / "pred.csv").string() + " --pred " + (dir / "straight.csv").string() + " --size 200";
  const CliRun panels = run_catf(base + " --out " + png3 + two + " --label three --label one");
  ASSERT_EQ(panels.status, 0) << panels.err;
  const catf::dataset::Image both = catf::dataset::read_png(png3);
  ASSERT_EQ(both.width, 2 * 200 + 4);
  ASSERT_EQ(both.height, 200);
  std::size_t differing = 0;
  for (int v = 0; v < 200; ++v)
    for (int u = 0; u < 200; ++u) differing += !std::equal(both.pixel(u, v), both.pixel(u, v) + 3, both.pixel(u + 204, v));
  EXPECT_GT(differing, 50u);
  EXPECT_EQ(run_catf(base + " --out " + png3 + two + " --label only-one").status, 2);  // one label per panel

  // Errors: one line, exit 1 for bad input, 2 for bad usage.
  const CliRun absent = run_catf("render --map " + town + "/map.geojson --tracks " + town + "/tracks.csv --agent 1 --frame 999999 --out " + png);
  EXPECT_EQ(absent.status, 1);
  EXPECT_NE(absent.err.find("not present at frame 999999"), std::string::npos) << absent.err;
  const CliRun nobody = run_catf("render --map " + town + "/map.geojson --tracks " + town + "/tracks.csv --agent nobody --frame 1 --out " + png);
  EXPECT_EQ(nobody.status, 1);
  catf::test::write_text(dir / "bad_pred.csv", "scene_id,agent_id,mode,confidence,step,x,y\ntracks,1,0,1,1,nan,0\n");
  const CliRun bad_pred = run_catf(base + " --out " + png + " --pred " + (dir / "bad_pred.csv").string());
  EXPECT_EQ(bad_pred.status, 1);
  EXPECT_NE(bad_pred.err.find("bad_pred.csv: line 2: field x"), std::string::npos) << bad_pred.err;
  EXPECT_EQ(run_catf("render --agent 1 --frame 1").status, 2);  // no --out
  EXPECT_EQ(run_catf("render --map " + town + "/map.geojson --agent 1 --frame 1 --out x.png").status, 2);
  EXPECT_EQ(run_catf("generate --seed 1").status, 2);
  EXPECT_EQ(run_catf("generate --out " + town + " --grid 1x9").status, 2);
  EXPECT_EQ(run_catf("dataset").status, 2);
  std::filesystem::remove_all(dir);
}

TEST(CliDataset, BadTrackFilesExitOne) {
  CATF_CLI_OR_SKIP();
  const auto dir = catf::test::temp_dir("dataset_cli_bad");
  catf::test::write_text(dir / "nan.csv", "track_id,frame_id,x,y\n1,1,0,0\n1,2,nan,0\n");
  catf::test::write_text(dir / "bad.xml", "<commonRoad><dynamicObstacle id='1'>");
  const CliRun a = run_catf("dataset stats --tracks " + (dir / "nan.csv").string());
  EXPECT_EQ(a.status, 1);
  EXPECT_NE(a.err.find("nan.csv:3: field 'x'"), std::string::npos) << a.err;
  EXPECT_EQ(std::count(a.err.begin(), a.err.end(), '\n'), 1);
  const CliRun b = run_catf("dataset stats --tracks " + (dir / "bad.xml").string());
  EXPECT_EQ(b.status, 1);
  EXPECT_NE(b.err.find("bad.xml"), std::string::npos) << b.err;
  const CliRun c = run_catf("dataset stats --tracks " + (dir / "none.csv").string());
  EXPECT_EQ(c.status, 1);
  const CliRun d = run_catf("dataset stats --tracks " + (dir / "nan.csv").string() + " --bogus");
  EXPECT_EQ(d.status, 2);
  std::filesystem::remove_all(dir);
}
