// Degenerate map parts as docs/design.md defines them: a spike (a ring running A -> B -> A), a
// zero-area ring and repeated nodes are lines of drivable points, through the Lanelet2 loader
// and the index, exactly (drivable_exact is the reference, at many cell sizes).
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "catf/map/grid_index.h"
#include "catf/map/load.h"
#include "catf/map/projection.h"
#include "grid_test_maps.h"

namespace catf::map {
namespace {

using namespace test_grid;

// A freespace multipolygon of one closed way through `nodes` (lat, lon near 0, 0: UTM gives
// coordinates that are not round numbers, as on real maps).
std::string freespace_osm(const std::vector<std::pair<double, double>>& nodes, const std::vector<int>& way) {
  std::string s = "<?xml version='1.0'?>\n<osm version='0.6'>\n";
  for (std::size_t k = 0; k < nodes.size(); ++k)
    s += "<node id='" + std::to_string(k + 1) + "' lat='" + std::to_string(nodes[k].first) + "' lon='" +
         std::to_string(nodes[k].second) + "'/>\n";
  s += "<way id='10'>";
  for (int n : way) s += "<nd ref='" + std::to_string(n) + "'/>";
  s += "</way>\n<relation id='20'><member type='way' ref='10' role='outer'/>"
       "<tag k='type' v='multipolygon'/><tag k='subtype' v='freespace'/></relation>\n</osm>\n";
  return s;
}

// Every vertex of the map is drivable, and the index agrees with drivable_exact on the probes
// (vertices, midpoints, points 1e-9 m and 1e-12 m to either side of every edge, ...) at every
// cell size.
void expect_lines_of_drivable_points(const DrivableMap& map, double min_drivable = 0.01) {
  const GridIndex index = GridIndex::build(map);
  for (const Polygon& p : map.polygons)
    for (const Point& v : p.outer) {
      EXPECT_TRUE(drivable_exact(map, v.x, v.y)) << "vertex (" << v.x << ", " << v.y << ")";
      EXPECT_TRUE(index.drivable(v.x, v.y)) << "vertex (" << v.x << ", " << v.y << ")";
    }
  for (double cell : {0.0, 0.05, 0.37, 1.9, 7.0}) {
    SCOPED_TRACE("cell size " + std::to_string(cell));
    GridOptions options;
    options.cell_size = cell;
    expect_agrees(map, options, 5, min_drivable);
  }
}

Point ll(const std::pair<double, double>& lat_lon) { return UtmProjector(0.0, 0.0).forward(lat_lon.first, lat_lon.second); }

// Nodes: a square of about 11 m with node 6 on its east side, 7 and 8 beyond it and inside it.
const std::vector<std::pair<double, double>> kNodes = {
    {0, 0}, {0, 1e-4}, {1e-4, 1e-4}, {1e-4, 0}, {0.5e-4, 0}, {0.5e-4, 1e-4}, {0.53e-4, 1.9e-4}, {0.47e-4, 0.4e-4}};

TEST(DegenerateParts, AnOutwardSpikeIsALineOfDrivablePoints) {
  // 2 -> 6 -> 7 -> 6 -> 3: the spike 6 -> 7 -> 6 leaves the square to the east.
  const DrivableMap map = load_lanelet2(freespace_osm(kNodes, {1, 2, 6, 7, 6, 3, 4, 1}), "spike.osm", {});
  ASSERT_EQ(map.polygons.size(), 1u);
  EXPECT_EQ(map.polygons[0].outer.size(), 7u) << "the spike's nodes are kept";
  expect_lines_of_drivable_points(map);
  const Point tip = map.polygons[0].outer[3];
  EXPECT_TRUE(GridIndex::build(map).drivable(tip.x, tip.y));
  EXPECT_FALSE(GridIndex::build(map).drivable(tip.x + 0.01, tip.y)) << "beyond the tip";
}

TEST(DegenerateParts, AnInwardSpikeAndOneAtTheRingsStart) {
  expect_lines_of_drivable_points(load_lanelet2(freespace_osm(kNodes, {1, 2, 3, 6, 8, 6, 4, 1}), "inward.osm", {}));
  // The way starts at the tip: 7 -> 6 -> 3 -> 4 -> 1 -> 2 -> 6 -> 7.
  expect_lines_of_drivable_points(load_lanelet2(freespace_osm(kNodes, {7, 6, 3, 4, 1, 2, 6, 7}), "start.osm", {}));
}

TEST(DegenerateParts, ARepeatedNodeAndAZeroAreaRing) {
  // A node listed twice in a row, and a ring that runs out and back along one line.
  expect_lines_of_drivable_points(load_lanelet2(freespace_osm(kNodes, {1, 2, 2, 6, 3, 4, 4, 1}), "repeated.osm", {}));
  const DrivableMap line = load_lanelet2(freespace_osm(kNodes, {1, 5, 4, 5, 1}), "line.osm", {});
  expect_lines_of_drivable_points(line, 0.0);  // a line: few random probes lie on it
}

TEST(DegenerateParts, ASpikeSplitAcrossWaysInAnyMemberOrder) {
  // The out-and-back as two ways of their own (6 -> 7 and 7 -> 6) among the ring's others, in
  // every order of the members: the chain must not close early at the spike's foot.
  const std::vector<std::vector<int>> ways = {{1, 2, 6}, {6, 7}, {7, 6}, {6, 3, 4, 1}};
  std::vector<int> order = {0, 1, 2, 3};
  do {
    std::string osm = freespace_osm(kNodes, {});
    std::string way_text, members;
    for (int k : order) {
      way_text += "<way id='" + std::to_string(30 + k) + "'>";
      for (int n : ways[static_cast<std::size_t>(k)]) way_text += "<nd ref='" + std::to_string(n) + "'/>";
      way_text += "</way>\n";
      members += "<member type='way' ref='" + std::to_string(30 + k) + "' role='outer'/>";
    }
    osm.replace(osm.find("<way id='10'>"), osm.find("</relation>") - osm.find("<way id='10'>"),
                way_text + "<relation id='20'>" + members + "<tag k='type' v='multipolygon'/><tag k='subtype' v='freespace'/>");
    SCOPED_TRACE(osm);
    DrivableMap map;
    ASSERT_NO_THROW(map = load_lanelet2(osm, "split.osm", {}));
    const GridIndex index = GridIndex::build(map);
    const Point tip = ll(kNodes[6]);
    EXPECT_TRUE(drivable_exact(map, tip.x, tip.y));
    EXPECT_TRUE(index.drivable(tip.x, tip.y));
  } while (std::next_permutation(order.begin(), order.end()));
}

TEST(DegenerateParts, ASpikeBesideAnotherPolygonsSharedEdge) {
  // Two squares sharing an edge, one with a spike along that edge: the shared edge may be left
  // out of the cells, the spike may not.
  DrivableMap map;
  map.report.file = "shared";
  map.polygons.push_back(make_polygon({{0, 0}, {10, 0}, {10, 10}, {0, 10}}, {}, "west"));
  map.polygons.push_back(make_polygon({{10, 0}, {20, 0}, {20, 10}, {10, 10}}, {}, "east"));
  map.polygons.push_back(make_polygon({{0.3, 20.1}, {10.7, 20.1}, {10.7, 30.3}, {17.9, 30.3}, {10.7, 30.3}, {0.3, 30.3}}, {}, "spike"));
  expect_lines_of_drivable_points(map);
}

}  // namespace
}  // namespace catf::map
