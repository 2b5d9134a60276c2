// The grid index against the brute-force definition (drivable_exact): zero disagreements.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "catf/map/error.h"
#include "catf/map/grid_index.h"
#include "grid_test_maps.h"
#include "test_support.h"

namespace catf::map {
namespace {

using namespace test_grid;

TEST(GridIndex, AgreesWithExactOnAwkwardMapAutoCells) {
  for (std::uint32_t seed = 1; seed <= 3; ++seed) expect_agrees(awkward_map(seed), {}, seed);
}

TEST(GridIndex, AgreesWithExactAtManyCellSizes) {
  const DrivableMap map = awkward_map(7);
  for (double cs : {0.173, 0.5, 1.3, 3.7, 11.0, 60.0}) {
    GridOptions options;
    options.cell_size = cs;
    expect_agrees(map, options, 11);
  }
}

TEST(GridIndex, AgreesOnAGridTooBigForTheCaches) {
  // Above 1 MiB of cell blocks the batch query prefetches ahead: same answers required.
  GridOptions options;
  options.cell_size = 0.03;
  const DrivableMap map = awkward_map(8);
  const GridIndex index = GridIndex::build(map, options);
  ASSERT_GT(index.stats().nx * index.stats().ny, std::size_t{3} << 20);
  expect_agrees(map, options, 8);
}

TEST(GridIndex, HugeExtentGetsCoarserCellsNotUnboundedMemory) {
  // Two small lanes 2000 km apart: the grid stays in proportion to the boundary, answers exact.
  DrivableMap map;
  map.polygons.push_back(make_polygon({{0, 0}, {30, 0}, {30, 3.5}, {0, 3.5}}));
  map.polygons.push_back(make_polygon({{2e6, 2e6}, {2e6 + 30, 2e6}, {2e6 + 30, 2e6 + 3.5}}));
  const GridIndex index = GridIndex::build(map);
  const GridOptions defaults;
  EXPECT_LE(index.stats().nx * index.stats().ny,
            std::max(defaults.min_cells, defaults.max_cells_per_boundary_cell * (index.stats().boundary_cells + 7) * 2));
  EXPECT_LT(index.stats().bytes, std::size_t{1} << 20);
  EXPECT_TRUE(index.drivable(15, 1));
  EXPECT_TRUE(index.drivable(2e6 + 29, 2e6 + 0.5));
  EXPECT_FALSE(index.drivable(1e6, 1e6));
  expect_agrees(map, {}, 21, 0.001);  // uniform probes over 2000 km rarely land on a lane
}

TEST(GridIndex, AgreesFarFromTheOrigin) {
  // UTM-sized coordinates: the cell lookup must not round into the wrong cell.
  DrivableMap map = awkward_map(5);
  for (Polygon& p : map.polygons) {
    for (Point& v : p.outer) v = {v.x + 500000.123, v.y + 5400000.456};
    for (Ring& h : p.holes)
      for (Point& v : h) v = {v.x + 500000.123, v.y + 5400000.456};
  }
  expect_agrees(map, {}, 5);
}

TEST(GridIndex, SharedLaneEdgesDoNotMakeBoundaryCells) {
  // A 4x4 block of lanelets sharing bounds exactly covers the block: only cells on its rim
  // should be boundary cells, not those along the shared edges inside.
  DrivableMap map;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      map.polygons.push_back(make_polygon({{i * 10.0, j * 3.5}, {i * 10.0 + 10, j * 3.5}, {i * 10.0 + 10, j * 3.5 + 3.5},
                                           {i * 10.0, j * 3.5 + 3.5}}));
  GridOptions options;
  options.cell_size = 0.25;
  const GridIndex index = GridIndex::build(map, options);
  const GridStats& s = index.stats();
  const double rim_cells = 2 * (40 + 14) / 0.25 * 2;  // rim length / cell, both sides of the line
  EXPECT_LT(static_cast<double>(s.boundary_cells), rim_cells * 1.2);
  EXPECT_TRUE(index.drivable(10.0, 3.5));  // shared corner of four lanelets
  EXPECT_TRUE(index.drivable(20.0, 5.0));  // on a shared edge
  EXPECT_TRUE(index.drivable(40.0, 14.0));
  EXPECT_FALSE(index.drivable(std::nextafter(40.0, 41.0), 5.0));
  expect_agrees(map, options, 3);
}

TEST(GridIndex, NonzeroRuleAndHoles) {
  const DrivableMap map = awkward_map(1);
  const GridIndex index = GridIndex::build(map);
  EXPECT_TRUE(index.drivable(80, 5));     // pentagram centre winds twice: inside by nonzero
  EXPECT_TRUE(index.drivable(62, 5));     // left bowtie lobe
  EXPECT_TRUE(index.drivable(68, 5));     // right lobe, wound the other way
  EXPECT_TRUE(index.drivable(65, 5));     // the crossing point itself
  EXPECT_FALSE(index.drivable(65, 2));    // between the lobes
  EXPECT_FALSE(index.drivable(65, 5.5));
  EXPECT_FALSE(index.drivable(12, 27));   // strictly inside a hole
  EXPECT_TRUE(index.drivable(8, 27));     // island polygon inside the hole
  EXPECT_TRUE(index.drivable(15, 27));    // on the hole's edge
  EXPECT_TRUE(index.drivable(35, 35));    // on the spike
  EXPECT_TRUE(index.drivable(50, -8));    // on the zero-area polygon
  EXPECT_FALSE(index.drivable(50, -7.9));
}

TEST(GridIndex, OutsideAndNonFinitePointsAreNotDrivable) {
  const GridIndex index = GridIndex::build(awkward_map(1));
  EXPECT_FALSE(index.drivable(NAN, 1));
  EXPECT_FALSE(index.drivable(1, INFINITY));
  EXPECT_FALSE(index.drivable(-INFINITY, 1));
  EXPECT_FALSE(index.drivable(1e300, -1e300));
  EXPECT_FALSE(index.drivable(-1000, -1000));
}

TEST(GridIndex, ParallelBatchEqualsSerial) {
  const DrivableMap map = awkward_map(2);
  const GridIndex index = GridIndex::build(map);
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(-5, 100);
  std::vector<Point> pts(300000);
  for (Point& p : pts) p = {u(rng), u(rng) * 0.5};
  std::vector<std::uint8_t> a(pts.size()), b(pts.size());
  index.drivable(pts.data(), pts.size(), a.data());
  index.drivable_parallel(pts.data(), pts.size(), b.data(), 2);
  EXPECT_EQ(a, b);
  // The same points as separate coordinate arrays (what the Python bindings pass for x, y).
  std::vector<double> xs, ys;
  for (const Point& p : pts) xs.push_back(p.x), ys.push_back(p.y);
  for (unsigned threads : {1u, 3u, 0u}) {
    std::vector<std::uint8_t> c(pts.size(), 7);
    index.drivable_parallel(xs.data(), ys.data(), xs.size(), c.data(), threads);
    EXPECT_EQ(a, c) << threads << " threads";
  }
}

TEST(GridIndex, RefusesEmptyMapsAndAbsurdSizes) {
  EXPECT_THROW(GridIndex::build(DrivableMap{}), MapError);
  DrivableMap nan_map;
  nan_map.polygons.push_back(make_polygon({{0, 0}, {1, NAN}, {0, 1}}));
  EXPECT_THROW(GridIndex::build(nan_map), MapError);
  GridOptions tiny;
  tiny.cell_size = 1e-6;
  EXPECT_THROW(GridIndex::build(awkward_map(1), tiny), MapError);
  GridOptions negative;
  negative.cell_size = -1;
  EXPECT_THROW(GridIndex::build(awkward_map(1), negative), MapError);
  DrivableMap far;  // metre-sized polygon 1e13 m from the origin
  far.polygons.push_back(make_polygon({{1e13, 0}, {1e13 + 1, 0}, {1e13, 1}}));
  EXPECT_THROW(GridIndex::build(far), MapError);
  // Edges near the end of the double range: their lengths overflow (this looped for ever).
  DrivableMap huge;
  huge.polygons.push_back(make_polygon({{-1e308, 0}, {1e308, 0}, {0, 1}}));
  catf::test::expect_error<MapError>([&] { GridIndex::build(huge); }, {"too large"});
}

TEST(GridIndex, ARingOfNoAreaGetsAFewCellsNotMillions) {
  // Collinear vertices and a 1000 m x 1 um sliver: the fine rule for small areas would make
  // nanometre cells (a 56-byte file built a 500 MB index).
  for (const std::vector<Point>& ring : {std::vector<Point>{{0, 0}, {1, 0}, {2, 0}},
                                         std::vector<Point>{{0, 0}, {1000, 0}, {500, 1e-6}}}) {
    DrivableMap m;
    m.polygons.push_back(make_polygon(ring));
    const GridIndex index = GridIndex::build(m);
    EXPECT_LT(index.stats().nx * index.stats().ny, std::size_t{1} << 16);
    EXPECT_LT(index.stats().bytes, std::size_t{1} << 20);
    for (const Point& p : ring) EXPECT_EQ(index.drivable(p.x, p.y), drivable_exact(m, p.x, p.y));
    EXPECT_FALSE(index.drivable(1.0, 0.5));
  }
}

TEST(GridIndex, SaveLoadRoundTripAndCorruption) {
  const DrivableMap map = awkward_map(4);
  const GridIndex index = GridIndex::build(map);
  const auto dir = test::temp_dir("grid_io");
  const std::string path = (dir / "map.catfidx").string();
  index.save(path);
  const GridIndex loaded = GridIndex::load(path);
  EXPECT_EQ(loaded.stats().boundary_cells, index.stats().boundary_cells);
  EXPECT_EQ(loaded.stats().polygons, index.stats().polygons);
  const std::vector<Point> pts = probe_points(map, index, 4);
  for (const Point& p : pts) ASSERT_EQ(loaded.drivable(p.x, p.y), index.drivable(p.x, p.y)) << p.x << "," << p.y;

  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  auto expect_refused = [&](const std::string& content, const char* what) {
    const std::string bad = (dir / "bad.catfidx").string();
    test::write_text(bad, content);
    SCOPED_TRACE(what);
    test::expect_error<MapError>([&] { GridIndex::load(bad); }, {"bad.catfidx"});
  };
  expect_refused(bytes.substr(0, bytes.size() / 2), "truncated");
  expect_refused("", "empty");
  std::string flipped = bytes;
  flipped[flipped.size() / 3] ^= 0x10;
  expect_refused(flipped, "flipped bit");
  std::string version = bytes;
  version[8] = 99;
  expect_refused(version, "future version");
  expect_refused("CATFGRID", "magic only");
  EXPECT_THROW(GridIndex::load((dir / "missing.catfidx").string()), MapError);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace catf::map
