// The two-level layout: tiles all inside, all outside or mixed, memory that follows the
// boundary rather than the extent, chains of edges, and the batch pipeline at every length.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <thread>

#include "catf/map/grid_index.h"
#include "grid_layout.h"
#include "grid_test_maps.h"

namespace catf::map {
namespace {

using namespace test_grid;

// A 1 km square with a 400 m square hole: most tiles are all inside or all outside.
DrivableMap square_with_hole() {
  DrivableMap map;
  map.report.file = "square";
  map.polygons.push_back(make_polygon({{0, 0}, {1000, 0}, {1000, 1000}, {0, 1000}},
                                      {{{300, 300}, {700, 300}, {700, 700}, {300, 700}}}));
  return map;
}

TEST(GridLayout, WholeTilesNeedNoBlock) {
  GridOptions options;
  options.cell_size = 1.0;
  const DrivableMap map = square_with_hole();
  const GridIndex index = GridIndex::build(map, options);
  const GridStats& s = index.stats();
  // Only the tiles along the 5.6 km of edges (8 m wide, two rows where an edge meets a tile
  // border) have a block; about 15,600 of 16,000 do not.
  EXPECT_GT(s.tiles, 15000u);
  EXPECT_LT(s.blocks, 2 * 5600u / 8 + 16);
  EXPECT_GT(s.inside_cells, 800000u);
  EXPECT_TRUE(index.drivable(150, 150));    // an all-inside tile
  EXPECT_FALSE(index.drivable(500, 500));   // all outside, in the hole
  EXPECT_FALSE(index.drivable(-0.5, 10));   // the padding
  EXPECT_TRUE(index.drivable(300, 500));    // on the hole's edge
  EXPECT_TRUE(index.drivable(0, 0));        // a corner
  EXPECT_FALSE(index.drivable(std::nextafter(0.0, -1.0), 0));
  EXPECT_TRUE(index.drivable(299.5, 299.5));  // a mixed tile, inside cell next to a boundary one
  EXPECT_FALSE(index.drivable(300.5, 300.5));
  expect_agrees(map, options, 31, 0.3);
}

TEST(GridLayout, MemoryFollowsTheBoundaryNotTheExtent) {
  // The same lanes, then with one small triangle 50 km away: the extent grows 500-fold in each
  // direction, the index must not.
  DrivableMap near = awkward_map(3);
  const GridIndex a = GridIndex::build(near);
  DrivableMap far = near;
  far.polygons.push_back(make_polygon({{5e4, 5e4}, {5e4 + 3, 5e4}, {5e4, 5e4 + 3}}, {}, "far"));
  const GridIndex b = GridIndex::build(far);
  EXPECT_LT(b.stats().bytes, 4 * a.stats().bytes + (std::size_t{1} << 20))
      << a.stats().bytes << " bytes near, " << b.stats().bytes << " with the far triangle";
  EXPECT_TRUE(b.drivable(5e4 + 1, 5e4 + 1));
  EXPECT_FALSE(b.drivable(2.5e4, 2.5e4));
  expect_agrees(far, {}, 32, 0.0005);
}

TEST(GridLayout, LongChainsInOneCellSplitAndStayExact) {
  // A circle of 2,000 vertices in a few cells: each cell holds chains longer than one word
  // encodes, and edges on both sides of the ring's closing vertex.
  DrivableMap map;
  std::vector<Point> circle;
  for (int k = 0; k < 2000; ++k) {
    const double t = 2 * M_PI * k / 2000;
    circle.push_back({10 + 3 * std::cos(t), 10 + 3 * std::sin(t)});
  }
  map.polygons.push_back(make_polygon(circle, {}, "circle"));
  GridOptions options;
  options.cell_size = 5.0;
  const GridIndex index = GridIndex::build(map, options);
  EXPECT_EQ(index.stats().boundary_edge_refs >= 2000u, true);
  EXPECT_TRUE(index.drivable(10, 10));
  EXPECT_TRUE(index.drivable(13, 10));  // vertex 0, where the ring closes
  EXPECT_FALSE(index.drivable(std::nextafter(13.0, 14.0), 10));
  expect_agrees(map, options, 33, 0.3);
}

TEST(GridLayout, BatchesOfEveryLengthMatchSingleQueries) {
  // Cells fine enough that the batch goes by chunks and stages (tile groups and blocks over
  // 64 KiB); lengths around a chunk and the pipeline's six chunks exercise their starts and
  // ends, and two threads at once their own chunks.
  const DrivableMap map = awkward_map(6);
  GridOptions options;
  options.cell_size = 0.01;
  options.max_cells_per_boundary_cell = 1024;  // 48 M cells for 100 k crossed
  const GridIndex index = GridIndex::build(map, options);
  ASSERT_GT(index.stats().blocks * 32 + index.stats().tiles * 24 / 64, std::size_t{256} << 10);
  std::vector<Point> pts = probe_points(map, index, 6);
  for (int k = 0; k < 50; ++k)  // outside the grid every way
    pts.insert(pts.end(), {{std::nan(""), 0.0}, {0.0, std::numeric_limits<double>::infinity()}, {-1e300, 1e300}});
  constexpr std::size_t c = detail::kBatchChunk, stages = detail::kBatchStages;
  const std::size_t probes = pts.size();
  pts.resize(std::max(probes, 2 * stages * c));  // the probes repeated
  for (std::size_t k = probes; k < pts.size(); ++k) pts[k] = pts[k % probes];
  std::shuffle(pts.begin(), pts.end(), std::mt19937_64(6));
  std::vector<std::uint8_t> single(pts.size());
  for (std::size_t k = 0; k < pts.size(); ++k) single[k] = index.drivable(pts[k].x, pts[k].y) ? 1 : 0;
  const auto check = [&](std::size_t n) {
    std::vector<std::uint8_t> out(n + 1, 7);
    index.drivable(pts.data(), n, out.data());
    for (std::size_t k = 0; k < n; ++k)
      if (out[k] != single[k]) return "batch of " + std::to_string(n) + ": point " + std::to_string(k) + " differs";
    return std::string(out[n] == 7 ? "" : "wrote past the batch of " + std::to_string(n));
  };
  for (std::size_t n : {std::size_t{0}, std::size_t{1}, std::size_t{2}, std::size_t{19}, c - 1, c, c + 1, 2 * c + 1,
                        stages * c - 1, stages * c, stages * c + 1, 2 * stages * c})
    EXPECT_EQ(check(n), "");
  std::string other;
  std::thread t([&] { other = check(2 * stages * c - 3); });
  EXPECT_EQ(check(2 * stages * c - 5), "");
  t.join();
  EXPECT_EQ(other, "");
  expect_agrees(map, options, 6);
}

TEST(GridLayout, CellRuleFollowsEdgesAndLimits) {
  const DrivableMap map = square_with_hole();
  GridOptions coarse;
  coarse.cells_per_edge = 0.001;  // huge cells by the rule, but min_cells makes them finer
  const GridIndex a = GridIndex::build(map, coarse);
  EXPECT_GE(a.stats().nx * a.stats().ny, coarse.min_cells);
  GridOptions capped;
  capped.max_cells = 1000;  // the boundary (5.6 km of L1 length) may cross at most 1,000 cells
  const GridIndex b = GridIndex::build(map, capped);
  EXPECT_GE(b.stats().cell_size, 5600.0 / 1000);
  GridOptions refused;
  refused.max_cells = 1000;
  refused.cell_size = 1.0;
  EXPECT_THROW(GridIndex::build(map, refused), MapError);
  GridOptions bad;
  bad.cells_per_edge = 0;
  EXPECT_THROW(GridIndex::build(map, bad), MapError);
}

}  // namespace
}  // namespace catf::map
