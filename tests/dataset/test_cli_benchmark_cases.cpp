// The INTERACTION prediction benchmark's protocol on cases cut from a shared recording: catf eval
// counts the vehicles seen in all 40 frames and its constant velocity matches an independent
// computation; catf predict --format interpret writes a submission that catf offroad-rate reads.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>

#include "catf/dataset/readers.h"
#include "test_support.h"

namespace {

using catf::test::json_value;
using catf::test::run_catf;

// A number as the cut writes it (3 decimals) and catf reads it back.
double as_written(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.3f", v);
  return std::strtod(b, nullptr);
}

struct Cut {
  std::string path;
  std::size_t full_vehicles = 0;  // seen in all 40 frames of their case
  double cv_ade = 0.0;            // their constant-velocity ADE over frames 11..40, summed
  double cv_misses = 0.0;         // and the benchmark's misses of it at frame 40
};

// Cases of 40 frames starting at each of `starts` (local frames of `rec`), frames renumbered
// 1..40, positions written with 3 decimals. The reference reads the numbers as written and
// continues each car's last displacement (frame 9 to 10), as catf's constant velocity does.
Cut cut_cases(const catf::dataset::Recording& rec, const std::vector<std::int64_t>& starts, const std::string& path) {
  Cut cut{path};
  std::ofstream out(path);
  out << "case_id,track_id,frame_id,timestamp_ms,agent_type,x,y,vx,vy,psi_rad,length,width\n";
  char buf[256];
  for (std::size_t c = 0; c < starts.size(); ++c)
    for (const catf::dataset::Track& t : rec.tracks) {
      std::map<int, std::pair<double, double>> written;
      double yaw = 0.0, speed = 0.0;
      for (int f = 1; f <= 40; ++f) {
        const catf::dataset::AgentState* s = t.at(starts[c] + f - 1);
        if (!s) continue;
        std::snprintf(buf, sizeof buf, "%zu.0,%s,%d,%d,car,%.3f,%.3f,%.3f,%.3f,%.3f,%.2f,%.2f\n", c + 1, t.id.c_str(), f,
                      100 * f, s->x, s->y, s->vx, s->vy, s->heading, s->length, s->width);
        out << buf;
        written[f] = {as_written(s->x), as_written(s->y)};
        if (f == 40) yaw = as_written(s->heading), speed = std::hypot(as_written(s->vx), as_written(s->vy));
      }
      if (written.size() != 40) continue;
      ++cut.full_vehicles;
      const auto [x, y] = written[10];
      const double dx = x - written[9].first, dy = y - written[9].second;
      double sum = 0.0;
      for (int k = 1; k <= 30; ++k) sum += std::hypot(x + dx * k - written[10 + k].first, y + dy * k - written[10 + k].second);
      cut.cv_ade += sum / 30.0;
      // The miss, written out: 1 m across the truth's yaw at frame 40, and along it 1 m below
      // 1.4 m/s, 2 m above 11 m/s, linear between.
      const double ex = x + dx * 30 - written[40].first, ey = y + dy * 30 - written[40].second;
      const double lon = std::cos(yaw) * ex + std::sin(yaw) * ey, lat = -std::sin(yaw) * ex + std::cos(yaw) * ey;
      const double limit = speed < 1.4 ? 1.0 : speed > 11.0 ? 2.0 : 1.0 + (speed - 1.4) / 9.6;
      cut.cv_misses += std::fabs(lat) > 1.0 || std::fabs(lon) > limit ? 1.0 : 0.0;
    }
  return cut;
}

TEST(BenchmarkCases, EvalCountsTheFullVehiclesAndItsConstantVelocityIsExact) {
  const std::string map = catf::test::shared_data("interaction/DR_USA_Intersection_EP0.osm");
  const std::string tracks = catf::test::shared_data("interaction/vehicle_tracks_000.csv");
  if (map.empty() || tracks.empty()) GTEST_SKIP() << "../shared/data/interaction (EP0 map and tracks) not found";
  const auto dir = catf::test::temp_dir("benchmark_cases");
  const catf::dataset::Recording rec = catf::dataset::read_interaction_csv(tracks).at(0);
  const Cut cut = cut_cases(rec, {100, 400, 700}, (dir / "DR_USA_Intersection_EP0_val.csv").string());
  ASSERT_GT(cut.full_vehicles, 3u);

  const std::string data = " --map " + map + " --tracks " + cut.path + " --split all --future 3 --json";
  const catf::test::CliRun cv = run_catf("eval --model cv" + data);
  ASSERT_EQ(cv.status, 0) << cv.err;
  EXPECT_EQ(json_value(cv.out, "samples"), static_cast<double>(cut.full_vehicles)) << cv.out;
  EXPECT_NEAR(json_value(cv.out, "minADE_1"), cut.cv_ade / static_cast<double>(cut.full_vehicles), 1e-5) << cv.out;
  EXPECT_EQ(json_value(cv.out, "benchmark_agents"), static_cast<double>(cut.full_vehicles));
  EXPECT_DOUBLE_EQ(json_value(cv.out, "MR_1"), cut.cv_misses / static_cast<double>(cut.full_vehicles)) << cv.out;
  EXPECT_DOUBLE_EQ(json_value(cv.out, "MR_6"), json_value(cv.out, "MR_1"));  // one hypothesis
  // The default model: fewer misses with six modalities than with its first.
  const catf::test::CliRun model = run_catf("eval" + data);
  ASSERT_EQ(model.status, 0) << model.err;
  EXPECT_LE(json_value(model.out, "MR_6"), json_value(model.out, "MR_1")) << model.out;

  // A submission of the default model: 6 modalities of frames 11..40, read back as predictions.
  const std::string sub = (dir / "DR_USA_Intersection_EP0_sub.csv").string();
  const catf::test::CliRun predict =
      run_catf("predict --map " + map + " --tracks " + cut.path + " --future 3 --format interpret --out " + sub);
  ASSERT_EQ(predict.status, 0) << predict.err;
  std::ifstream in(sub);
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header, "case_id,track_id,frame_id,timestamp_ms,agent_type,track_to_predict,x1,y1,x2,y2,x3,y3,x4,y4,x5,y5,x6,y6");
  // The submission against eval's truth of the same cases: scenes and agents match one to one,
  // and its minADE_6 is the model's own; no NLL for ranks.
  const std::string truth = (dir / "truth.csv").string();
  ASSERT_EQ(run_catf("eval" + data + " --truth-out " + truth).status, 0);
  const catf::test::CliRun metrics = run_catf("metrics --map " + map + " --pred " + sub + " --truth " + truth + " --json");
  ASSERT_EQ(metrics.status, 0) << metrics.err;
  EXPECT_NEAR(json_value(metrics.out, "minADE_6"), json_value(model.out, "minADE_6"), 1e-6) << metrics.out;
  EXPECT_NE(metrics.out.find("\"nll\":null"), std::string::npos) << metrics.out;
  const catf::test::CliRun rate = run_catf("offroad-rate --map " + map + " --pred " + sub + " --k 6 --json");
  ASSERT_EQ(rate.status, 0) << rate.err;
  EXPECT_EQ(json_value(rate.out, "agents"), static_cast<double>(cut.full_vehicles)) << rate.out;
  EXPECT_EQ(json_value(rate.out, "waypoints"), static_cast<double>(cut.full_vehicles * 6 * 30)) << rate.out;
  // Predictions of an ordinary recording are no submission: a clear error.
  const catf::test::CliRun plain =
      run_catf("predict --model cv --map " + map + " --tracks " + tracks + " --format interpret --out " + sub + ".x");
  EXPECT_EQ(plain.status, 1);
  EXPECT_NE(plain.err.find("not a benchmark case"), std::string::npos) << plain.err;
  std::filesystem::remove_all(dir);
}

}  // namespace
