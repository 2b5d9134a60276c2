// The synthetic town: determinism, what the network holds, drivable tracks, plausible motion,
// multi-modal futures, scale.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "catf/dataset/readers.h"
#include "catf/dataset/samples.h"
#include "catf/dataset/town.h"
#include "catf/map/grid_index.h"
#include "catf/map/load.h"
#include "test_support.h"

using namespace catf::dataset;
namespace cm = catf::map;

namespace {

TownOptions short_run(std::uint64_t seed, double seconds = 60.0) {
  TownOptions o;
  o.seed = seed;
  o.duration_s = seconds;
  return o;
}

// The default town, generated once for the tests that need the full 10 minutes.
const Town& default_town() {
  static const Town town = generate_town(TownOptions{});
  return town;
}

}  // namespace

TEST(Town, SameSeedSameFilesOtherSeedOtherTown) {
  const Town a = generate_town(short_run(5));
  const Town b = generate_town(short_run(5));
  const Town c = generate_town(short_run(6));
  EXPECT_EQ(a.geojson, b.geojson);
  EXPECT_EQ(format_interaction_csv(a.tracks), format_interaction_csv(b.tracks));
  EXPECT_NE(a.geojson, c.geojson);
  EXPECT_NE(format_interaction_csv(a.tracks), format_interaction_csv(c.tracks));
  // Written files are byte-identical too.
  const auto dir = catf::test::temp_dir("town_files");
  write_town(a, short_run(5), (dir / "a").string());
  write_town(b, short_run(5), (dir / "b").string());
  for (const char* f : {"map.geojson", "tracks.csv", "town.json"}) {
    std::ifstream x(dir / "a" / f), y(dir / "b" / f);
    const std::string sx((std::istreambuf_iterator<char>(x)), {}), sy((std::istreambuf_iterator<char>(y)), {});
    EXPECT_FALSE(sx.empty()) << f;
    EXPECT_EQ(sx, sy) << f;
  }
  std::filesystem::remove_all(dir);
}

TEST(Town, NetworkHasEveryKindOfRoad) {
  for (std::uint64_t seed = 1; seed <= 6; ++seed) {
    const Town t = generate_town(short_run(seed, 20.0));
    const TownStats& s = t.stats;
    EXPECT_GE(s.four_way, 1) << seed;
    EXPECT_GE(s.t_junctions, 1) << seed;
    EXPECT_GE(s.roundabouts, 1) << seed;
    EXPECT_GE(s.curves, 1) << seed;
    EXPECT_GE(s.curved_roads, 1) << seed;
    EXPECT_GE(s.two_lane_roads, 1) << seed;
    EXPECT_GE(s.border_roads, 2) << seed;
    EXPECT_EQ(s.intersections, s.four_way + s.t_junctions + s.roundabouts) << seed;
    EXPECT_EQ(t.map.report.format, "geojson");
    EXPECT_EQ(t.map.polygons.size(), s.polygons);
  }
}

// Every grid size and seed builds (grids 2 wide once put an arterial on the border, whose
// corner curve joined roads of different lane counts).
TEST(Town, SmallAndNarrowGridsBuild) {
  for (const auto& [columns, rows] : std::vector<std::pair<int, int>>{{2, 2}, {2, 4}, {3, 2}, {6, 2}, {3, 3}, {5, 4}})
    for (std::uint64_t seed = 1; seed <= 4; ++seed) {
      TownOptions o = short_run(seed, 2.0);
      o.columns = columns, o.rows = rows;
      for (double block : {110.0, 400.0}) {
        o.block = block;
        EXPECT_NO_THROW(generate_town(o)) << columns << "x" << rows << " block " << block << " seed " << seed;
      }
    }
}

TEST(Town, TracksAreDrivableByTheMapCore) {
  const Town& town = default_town();
  const auto dir = catf::test::temp_dir("town_drivable");
  write_town(town, TownOptions{}, dir.string());
  // As a user would: the map through load_map, the tracks through the INTERACTION reader.
  const cm::DrivableMap map = cm::load_map((dir / "map.geojson").string());
  const cm::GridIndex index = cm::GridIndex::build(map);
  const std::vector<Recording> recs = read_tracks((dir / "tracks.csv").string());
  ASSERT_EQ(recs.size(), 1u);
  std::size_t n = 0, on = 0;
  for (const Track& t : recs[0].tracks)
    for (const AgentState& s : t.states) ++n, on += index.drivable(s.x, s.y);
  EXPECT_EQ(n, town.stats.states);
  std::printf("town seed 1: %zu of %zu positions drivable (%.4f %%)\n", on, n, 100.0 * on / n);
  EXPECT_GE(static_cast<double>(on), 0.999 * static_cast<double>(n));
  std::filesystem::remove_all(dir);
}

TEST(Town, MotionIsPlausible) {
  const Town& town = default_town();
  const Recording& r = town.tracks;
  std::size_t n = 0, stopped = 0, moving = 0, aligned = 0, hard = 0;
  double vmax = 0.0, amax = 0.0, dmax = 0.0;
  for (const Track& t : r.tracks)
    for (std::size_t k = 0; k < t.states.size(); ++k) {
      const AgentState& s = t.states[k];
      const double v = std::hypot(s.vx, s.vy);
      ++n;
      vmax = std::max(vmax, v);
      stopped += v < 0.1;
      if (k > 0) {
        const AgentState& p = t.states[k - 1];
        const double a = (v - std::hypot(p.vx, p.vy)) / r.dt;
        amax = std::max(amax, a), dmax = std::max(dmax, -a);
        hard += a < -4.0;
        // Positions follow the velocity: the step is v dt along the heading.
        if (v > 2.0) {
          ++moving;
          const double dx = s.x - p.x, dy = s.y - p.y;
          aligned += std::fabs(std::remainder(std::atan2(dy, dx) - s.heading, 2 * M_PI)) < 0.1 &&
                     std::fabs(std::hypot(dx, dy) - v * r.dt) < 0.05;
        }
      }
    }
  EXPECT_LT(vmax, 20.0);            // 72 km/h; limits are 50 and 60 km/h
  EXPECT_LT(amax, 2.5);             // m/s^2
  EXPECT_LE(dmax, 7.5);             // hard braking is capped
  EXPECT_LT(static_cast<double>(hard), 0.002 * n);
  EXPECT_GT(static_cast<double>(stopped), 0.02 * n);  // vehicles stop and wait
  EXPECT_LT(static_cast<double>(stopped), 0.35 * n);
  EXPECT_GT(static_cast<double>(aligned), 0.99 * moving);
  EXPECT_GT(town.stats.stop_sign_stops, 0u);
  EXPECT_GT(town.stats.roundabout_passes, 0u);
}

TEST(Town, FuturesAreMultiModalAndPlentiful) {
  const Town& town = default_town();
  const std::vector<Recording> recs = {town.tracks};
  const std::vector<SampleRef> refs = enumerate_samples(recs);
  EXPECT_GE(refs.size(), 20000u);  // tens of thousands of samples from the default 10 minutes
  EXPECT_GT(town.stats.turns_left, 50u);
  EXPECT_GT(town.stats.turns_right, 50u);
  EXPECT_GT(town.stats.straight, 50u);
  // The futures' end points in the agent frame: left turns, right turns and straight runs.
  std::size_t left = 0, right = 0, ahead = 0;
  for (std::size_t i = 0; i < refs.size(); i += 7) {
    const Sample s = make_sample(recs, refs[i]);
    const Eigen::Vector2d end = s.future.back();
    if (end.y() > 8.0) ++left;
    else if (end.y() < -8.0) ++right;
    else if (end.x() > 20.0) ++ahead;
  }
  EXPECT_GT(left, 100u);
  EXPECT_GT(right, 100u);
  EXPECT_GT(ahead, 1000u);
}
