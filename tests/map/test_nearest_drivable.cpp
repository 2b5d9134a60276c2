// GridIndex::nearest_drivable against hand-made answers and against every edge of a map.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "catf/map/grid_index.h"
#include "catf/map/load.h"
#include "grid_test_maps.h"
#include "test_support.h"

namespace catf::map {
namespace {

using namespace test_grid;

// The nearest point of any ring's edge, by brute force: for a point off the road, the nearest
// drivable point (every edge point is drivable, and the boundary lies on edges). Without
// `zero_area`, the polygon of that name is left out: the exact test confirms few of its points.
double brute_distance(const DrivableMap& map, double x, double y, bool zero_area = true) {
  double best = std::numeric_limits<double>::infinity();
  auto ring = [&](const Ring& r) {
    for (std::size_t k = 0; k < r.size(); ++k) {
      const Point a = r[k], b = r[(k + 1) % r.size()];
      const double dx = b.x - a.x, dy = b.y - a.y, len2 = dx * dx + dy * dy;
      const double t = len2 > 0 ? std::clamp(((x - a.x) * dx + (y - a.y) * dy) / len2, 0.0, 1.0) : 0.0;
      best = std::min(best, std::hypot(a.x + t * dx - x, a.y + t * dy - y));
    }
  };
  for (const Polygon& p : map.polygons) {
    if (!zero_area && p.id == "zero area") continue;
    ring(p.outer);
    for (const Ring& h : p.holes) ring(h);
  }
  return best;
}

TEST(NearestDrivable, OnASquareWithAHole) {
  DrivableMap map;
  map.polygons.push_back(make_polygon({{0, 0}, {10, 0}, {10, 10}, {0, 10}}, {{{4, 4}, {6, 4}, {6, 6}, {4, 6}}}));
  const GridIndex index = GridIndex::build(map);
  Point p;
  ASSERT_TRUE(index.nearest_drivable(2, 3, 1.0, p));  // drivable: itself
  EXPECT_EQ(p.x, 2.0);
  EXPECT_EQ(p.y, 3.0);
  ASSERT_TRUE(index.nearest_drivable(12, 5, 2.5, p));  // beside the right edge
  EXPECT_NEAR(p.x, 10.0, 1e-3);
  EXPECT_NEAR(p.y, 5.0, 1e-9);
  EXPECT_TRUE(index.drivable(p.x, p.y));
  ASSERT_TRUE(index.nearest_drivable(13, 14, 5.0, p));  // off the corner
  EXPECT_NEAR(p.x, 10.0, 1e-3);
  EXPECT_NEAR(p.y, 10.0, 1e-3);
  EXPECT_TRUE(index.nearest_drivable(5.2, 4.5, 1.0, p));  // in the hole: to its nearest side
  EXPECT_NEAR(p.y, 4.0, 1e-3);
  EXPECT_TRUE(index.drivable(p.x, p.y));
  EXPECT_FALSE(index.nearest_drivable(12, 5, 1.99, p)) << "2 m away";
  EXPECT_FALSE(index.nearest_drivable(500, 500, 10, p)) << "outside the grid";
  EXPECT_FALSE(index.nearest_drivable(std::nan(""), 5, 10, p));
  EXPECT_FALSE(index.nearest_drivable(12, 5, -1, p));
  ASSERT_TRUE(index.nearest_drivable(12, 5, std::numeric_limits<double>::infinity(), p));
  EXPECT_NEAR(p.x, 10.0, 1e-3);
}

TEST(NearestDrivable, AnAcuteCornerIsReachedAtItsVertex) {
  // The way on from outside through a 6-degree corner leaves the polygon at once: the vertex
  // itself must be the answer.
  DrivableMap map;
  map.polygons.push_back(make_polygon({{0, 0}, {10, 0}, {10, 1}}));
  const GridIndex index = GridIndex::build(map);
  Point p;
  ASSERT_TRUE(index.nearest_drivable(-1, 0.05, 2, p));
  EXPECT_EQ(p.x, 0.0);
  EXPECT_EQ(p.y, 0.0);
}

TEST(NearestDrivable, AgreesWithEveryEdgeOnAwkwardMaps) {
  for (std::uint32_t seed = 1; seed <= 3; ++seed) {
    const DrivableMap map = awkward_map(seed);
    const GridIndex index = GridIndex::build(map);
    const Box e = index.stats().map_extent;
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> ux(e.min_x - 5, e.max_x + 5), uy(e.min_y - 5, e.max_y + 5);
    int off = 0;
    for (int k = 0; k < 4000; ++k) {
      const double x = ux(rng), y = uy(rng);
      Point p;
      const bool found = index.nearest_drivable(x, y, 3.0, p);
      if (index.drivable(x, y)) {
        ASSERT_TRUE(found);
        continue;
      }
      ++off;
      // Never nearer than the nearest edge; as near as the nearest edge of a polygon with area.
      const double nearest = brute_distance(map, x, y), want = brute_distance(map, x, y, false);
      if (nearest > 3.0 + 1e-6) EXPECT_FALSE(found) << x << ", " << y;
      if (want < 3.0 - 1e-6) ASSERT_TRUE(found) << x << ", " << y << ": " << want;
      if (!found) continue;
      const double d = std::hypot(p.x - x, p.y - y);
      EXPECT_GE(d, nearest - 1e-9) << x << ", " << y;
      EXPECT_LE(d, want + 1.1e-3) << x << ", " << y;
      EXPECT_TRUE(index.drivable(p.x, p.y)) << x << ", " << y;
    }
    EXPECT_GT(off, 500) << "enough points off the road to test";
  }
}

TEST(NearestDrivable, AgreesWithEveryEdgeOnARealMap) {
  CATF_SHARED_OR_SKIP(path, "interaction/maps/DR_DEU_Merging_MT.osm");
  const DrivableMap map = load_map(path);
  const GridIndex index = GridIndex::build(map);
  const Box e = index.stats().map_extent;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> ux(e.min_x, e.max_x), uy(e.min_y - 3, e.max_y + 3);
  for (int k = 0; k < 2000; ++k) {
    const double x = ux(rng), y = uy(rng);
    if (index.drivable(x, y)) continue;
    Point p;
    const double want = brute_distance(map, x, y);
    ASSERT_EQ(index.nearest_drivable(x, y, 2.0, p), want <= 2.0) << x << ", " << y << ": " << want;
    if (want <= 2.0) EXPECT_NEAR(std::hypot(p.x - x, p.y - y), want, 1.1e-3);
  }
}

}  // namespace
}  // namespace catf::map
