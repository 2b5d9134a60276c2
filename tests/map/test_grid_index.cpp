// The grid index against the brute-force definition (drivable_exact): zero disagreements.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "catf/map/error.h"
#include "catf/map/grid_index.h"
#include "test_support.h"

namespace catf::map {
namespace {

Polygon make_polygon(std::vector<Point> outer, std::vector<Ring> holes = {}, std::string id = "p") {
  Polygon p;
  p.outer = std::move(outer);
  p.holes = std::move(holes);
  p.id = std::move(id);
  return p;
}

// A map with the awkward cases: lanelet strips sharing bounds (and a reversed one), a curved
// lane, overlapping polygons, a bowtie and a pentagram (nonzero rule), a polygon with a hole,
// spikes, a zero-area polygon, and coordinates that are not round numbers.
DrivableMap awkward_map(std::uint32_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.3, 0.3);
  DrivableMap map;
  map.report.file = "awkward";
  // Three lanes of five lanelets; bounds built once, shared exactly.
  std::vector<std::vector<Point>> bounds(4);
  for (int b = 0; b < 4; ++b)
    for (int k = 0; k <= 5; ++k) bounds[b].push_back({k * 10.1 + jitter(rng), b * 3.3 + jitter(rng)});
  for (int lane = 0; lane < 3; ++lane)
    for (int k = 0; k < 5; ++k) {
      std::vector<Point> ring = {bounds[lane][k], bounds[lane][k + 1], bounds[lane + 1][k + 1], bounds[lane + 1][k]};
      if ((lane + k) % 2) std::reverse(ring.begin(), ring.end());  // orientation must not matter
      map.polygons.push_back(make_polygon(ring, {}, "lanelet"));
    }
  // A curved lane (arc) crossing the strips.
  std::vector<Point> arc;
  for (int k = 0; k <= 24; ++k) {
    const double t = M_PI * k / 24.0;
    arc.push_back({25.0 + 14.0 * std::cos(t), 2.0 + 14.0 * std::sin(t)});
  }
  for (int k = 24; k >= 0; --k) {
    const double t = M_PI * k / 24.0;
    arc.push_back({25.0 + 10.5 * std::cos(t), 2.0 + 10.5 * std::sin(t)});
  }
  map.polygons.push_back(make_polygon(arc, {}, "arc"));
  map.polygons.push_back(make_polygon({{60, 0}, {70, 10}, {70, 0}, {60, 10}}, {}, "bowtie"));
  std::vector<Point> star;
  for (int k = 0; k < 5; ++k) {
    const double t = M_PI / 2 + 4 * M_PI * k / 5;
    star.push_back({80 + 8 * std::cos(t), 5 + 8 * std::sin(t)});
  }
  map.polygons.push_back(make_polygon(star, {}, "pentagram"));
  map.polygons.push_back(make_polygon({{0, 20}, {20, 20}, {20, 35}, {0, 35}},
                                      {{{5, 25}, {15, 25}, {15, 30}, {5, 30}}, {{16, 21}, {19, 21}, {19, 24}}}, "holes"));
  map.polygons.push_back(make_polygon({{6, 26}, {9, 26}, {9, 29}}, {}, "island in a hole"));
  map.polygons.push_back(make_polygon({{30, 20}, {40, 20}, {40, 30}, {35, 30}, {35, 38}, {35, 30}, {30, 30}}, {}, "spike"));
  map.polygons.push_back(make_polygon({{45, -10}, {50, -8}, {55, -6}}, {}, "zero area"));
  map.polygons.push_back(make_polygon({{10.05, 8}, {30.3, 8.7}, {31, 15}, {9.7, 14.2}}, {}, "overlap"));
  // Random star-shaped polygons with irrational-looking coordinates.
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int s = 0; s < 6; ++s) {
    const double cx = 50 + 40 * u(rng), cy = 20 + 20 * u(rng);
    std::vector<Point> ring;
    const int n = 5 + static_cast<int>(u(rng) * 20);
    for (int k = 0; k < n; ++k) {
      const double t = 2 * M_PI * k / n, r = 1 + 6 * u(rng);
      ring.push_back({cx + r * std::cos(t), cy + r * std::sin(t)});
    }
    map.polygons.push_back(make_polygon(ring, {}, "star"));
  }
  return map;
}

std::vector<Point> probe_points(const DrivableMap& map, const GridIndex& index, std::uint32_t seed) {
  std::vector<Point> pts;
  const Box box = map.extent();
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> ux(box.min_x - 5, box.max_x + 5), uy(box.min_y - 5, box.max_y + 5);
  for (int k = 0; k < 20000; ++k) pts.push_back({ux(rng), uy(rng)});
  auto add_ring = [&](const Ring& ring) {
    for (std::size_t k = 0; k < ring.size(); ++k) {
      const Point a = ring[k], b = ring[(k + 1) % ring.size()];
      pts.push_back(a);
      const Point mid{(a.x + b.x) / 2, (a.y + b.y) / 2};
      pts.push_back(mid);
      const double len = std::hypot(b.x - a.x, b.y - a.y);
      if (len == 0) continue;
      const double nx = -(b.y - a.y) / len, ny = (b.x - a.x) / len;
      for (double d : {1e-9, -1e-9, 1e-12, -1e-12}) {
        pts.push_back({mid.x + d * nx, mid.y + d * ny});
        pts.push_back({a.x + d * nx, a.y + d * ny});
      }
      for (double t : {0.25, 0.1, 0.9}) pts.push_back({a.x + t * (b.x - a.x), a.y + t * (b.y - a.y)});
      pts.push_back({std::nextafter(a.x, 1e9), a.y});
      pts.push_back({a.x, std::nextafter(a.y, -1e9)});
    }
  };
  for (const Polygon& p : map.polygons) {
    add_ring(p.outer);
    for (const Ring& h : p.holes) add_ring(h);
  }
  // Points on cell boundaries and corners, where a lookup could round either way.
  const GridStats& s = index.stats();
  for (std::size_t i = 0; i <= s.nx; i += 1 + s.nx / 97)
    for (std::size_t j = 0; j <= s.ny; j += 1 + s.ny / 89) {
      const double x = s.extent.min_x + i * s.cell_size, y = s.extent.min_y + j * s.cell_size;
      pts.push_back({x, y});
      pts.push_back({std::nextafter(x, -1e9), std::nextafter(y, 1e9)});
    }
  return pts;
}

// min_drivable: the share of probes that should be drivable, so the probes test something.
void expect_agrees(const DrivableMap& map, const GridOptions& options, std::uint32_t seed, double min_drivable = 0.05) {
  const GridIndex index = GridIndex::build(map, options);
  const std::vector<Point> pts = probe_points(map, index, seed);
  std::vector<std::uint8_t> batch(pts.size());
  index.drivable(pts.data(), pts.size(), batch.data());
  std::size_t disagreements = 0, drivable = 0;
  for (std::size_t k = 0; k < pts.size(); ++k) {
    const bool expected = drivable_exact(map, pts[k].x, pts[k].y);
    drivable += expected;
    if (index.drivable(pts[k].x, pts[k].y) != expected || batch[k] != expected) {
      if (++disagreements <= 5)
        ADD_FAILURE() << "disagreement at (" << pts[k].x << ", " << pts[k].y << "): exact says " << expected;
    }
  }
  EXPECT_EQ(disagreements, 0u) << "of " << pts.size() << " points, cell size " << index.stats().cell_size;
  EXPECT_GE(drivable, min_drivable * pts.size()) << "the probes should hit the drivable area often";
  EXPECT_GT(index.stats().boundary_cells, 0u);
}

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
  // Two small lanes 2000 km apart: the cell count stays within the cap, answers stay exact.
  DrivableMap map;
  map.polygons.push_back(make_polygon({{0, 0}, {30, 0}, {30, 3.5}, {0, 3.5}}));
  map.polygons.push_back(make_polygon({{2e6, 2e6}, {2e6 + 30, 2e6}, {2e6 + 30, 2e6 + 3.5}}));
  const GridIndex index = GridIndex::build(map);
  EXPECT_LE(index.stats().nx * index.stats().ny, GridOptions{}.max_cells);
  EXPECT_LT(index.stats().bytes, std::size_t{64} << 20);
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
    try {
      GridIndex::load(bad);
      ADD_FAILURE() << what << ": loaded a bad file";
    } catch (const MapError& e) {
      EXPECT_NE(std::string(e.what()).find("bad.catfidx"), std::string::npos) << e.what();
    }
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
