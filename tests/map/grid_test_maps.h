// Maps and probes shared by the grid index tests: an awkward map of every hard case, probe
// points on and around every edge and vertex, and the check against drivable_exact.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "catf/map/grid_index.h"

namespace catf::map::test_grid {

inline Polygon make_polygon(std::vector<Point> outer, std::vector<Ring> holes = {}, std::string id = "p") {
  Polygon p;
  p.outer = std::move(outer);
  p.holes = std::move(holes);
  p.id = std::move(id);
  return p;
}

// A map with the awkward cases: lanelet strips sharing bounds (and a reversed one), a curved
// lane, overlapping polygons, a bowtie and a pentagram (nonzero rule), a polygon with a hole,
// spikes, a zero-area polygon, and coordinates that are not round numbers.
inline DrivableMap awkward_map(std::uint32_t seed) {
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

inline std::vector<Point> probe_points(const DrivableMap& map, const GridIndex& index, std::uint32_t seed) {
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
  const GridStats& s = index.stats();
  // Around every vertex: random points within two cells, and the corners of the quarter-cells
  // (a boundary cell's sub-cells) of its cell, exactly and one ulp off, where a sub-cell lookup
  // could round either way.
  std::uniform_real_distribution<double> near(-2.0 * s.cell_size, 2.0 * s.cell_size);
  auto add_near = [&](const Point& v) {
    for (int k = 0; k < 4; ++k) pts.push_back({v.x + near(rng), v.y + near(rng)});
    const double i = std::floor((v.x - s.extent.min_x) / s.cell_size), j = std::floor((v.y - s.extent.min_y) / s.cell_size);
    for (int a = 0; a <= 4; ++a)
      for (int c = 0; c <= 4; ++c) {
        const double x = s.extent.min_x + (i + a / 4.0) * s.cell_size, y = s.extent.min_y + (j + c / 4.0) * s.cell_size;
        pts.push_back({x, y});
        pts.push_back({std::nextafter(x, -1e300), std::nextafter(y, 1e300)});
      }
  };
  for (const Polygon& p : map.polygons) {
    for (const Point& v : p.outer) add_near(v);
    for (const Ring& h : p.holes)
      for (const Point& v : h) add_near(v);
  }
  // Points on cell boundaries and corners, where a lookup could round either way.
  for (std::size_t i = 0; i <= s.nx; i += 1 + s.nx / 97)
    for (std::size_t j = 0; j <= s.ny; j += 1 + s.ny / 89) {
      const double x = s.extent.min_x + i * s.cell_size, y = s.extent.min_y + j * s.cell_size;
      pts.push_back({x, y});
      pts.push_back({std::nextafter(x, -1e9), std::nextafter(y, 1e9)});
    }
  return pts;
}

// min_drivable: the share of probes that should be drivable, so the probes test something.
inline void expect_agrees(const DrivableMap& map, const GridOptions& options, std::uint32_t seed, double min_drivable = 0.05) {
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
  EXPECT_GT(index.stats().decided_subcells, 0u) << "boundary cells should answer most points without the exact test";
}

}  // namespace catf::map::test_grid
