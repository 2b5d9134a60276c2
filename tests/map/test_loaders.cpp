// The four map loaders on small hand-made maps, then on the shared real data.
#include <gtest/gtest.h>

#include <pugixml.hpp>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "catf/map/error.h"
#include "catf/map/grid_index.h"
#include "catf/map/load.h"
#include "catf/map/projection.h"
#include "test_support.h"

namespace catf::map {
namespace {

// --- small builders for inline Lanelet2 documents -------------------------------------------

std::string osm(const std::string& body) { return "<?xml version='1.0'?>\n<osm version='0.6'>\n" + body + "</osm>\n"; }

std::string node(int id, double lat, double lon) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "<node id='%d' lat='%.17g' lon='%.17g'/>\n", id, lat, lon);
  return buf;
}

std::string way(int id, const std::vector<int>& nodes) {
  std::string s = "<way id='" + std::to_string(id) + "'>";
  for (int n : nodes) s += "<nd ref='" + std::to_string(n) + "'/>";
  return s + "</way>\n";
}

std::string tags(const std::string& type, const std::string& subtype) {
  std::string s = "<tag k='type' v='" + type + "'/>";
  if (!subtype.empty()) s += "<tag k='subtype' v='" + subtype + "'/>";
  return s;
}

std::string lanelet(int id, int left, int right, const std::string& subtype = "road") {
  return "<relation id='" + std::to_string(id) + "'><member type='way' ref='" + std::to_string(left) +
         "' role='left'/><member type='way' ref='" + std::to_string(right) + "' role='right'/>" +
         tags("lanelet", subtype) + "</relation>\n";
}

std::string multipolygon(int id, const std::vector<int>& outer, const std::vector<int>& inner,
                         const std::string& subtype = "freespace", const std::string& type = "multipolygon") {
  std::string s = "<relation id='" + std::to_string(id) + "'>";
  for (int w : outer) s += "<member type='way' ref='" + std::to_string(w) + "' role='outer'/>";
  for (int w : inner) s += "<member type='way' ref='" + std::to_string(w) + "' role='inner'/>";
  return s + tags(type, subtype) + "</relation>\n";
}

bool has_line(const std::vector<std::string>& lines, const std::string& part) {
  return std::any_of(lines.begin(), lines.end(), [&](const std::string& l) { return l.find(part) != std::string::npos; });
}

// The ring rotated so that it starts at `first` (rings have no fixed start vertex).
Ring starting_at(Ring ring, const Point& first) {
  const auto it = std::find(ring.begin(), ring.end(), first);
  EXPECT_NE(it, ring.end()) << "vertex not in ring";
  if (it != ring.end()) std::rotate(ring.begin(), it, ring.end());
  return ring;
}

void expect_ring(const Ring& got, const Ring& want) {
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_DOUBLE_EQ(got[i].x, want[i].x) << "vertex " << i;
    EXPECT_DOUBLE_EQ(got[i].y, want[i].y) << "vertex " << i;
  }
}

const UtmProjector kUtm(0.0, 0.0);
Point ll(double lat, double lon) { return kUtm.forward(lat, lon); }

// --- Lanelet2 ---------------------------------------------------------------------------------

TEST(LoadLanelet2, LaneletIsLeftBoundThenReversedRightBound) {
  const std::string text = osm(node(1, 3e-5, 0) + node(2, 3e-5, 1e-4) + node(3, 3e-5, 2e-4) + node(4, 0, 0) +
                               node(5, 0, 1e-4) + node(6, 0, 2e-4) + way(10, {1, 2, 3}) + way(11, {4, 5, 6}) +
                               lanelet(30001, 10, 11));
  const DrivableMap map = load_lanelet2(text, "tiny.osm", {});
  EXPECT_EQ(map.report.file, "tiny.osm");
  EXPECT_EQ(map.report.format, "lanelet2");
  ASSERT_EQ(map.polygons.size(), 1u);
  EXPECT_EQ(map.polygons[0].id, "lanelet 30001");
  EXPECT_TRUE(map.polygons[0].holes.empty());
  expect_ring(map.polygons[0].outer,
              {ll(3e-5, 0), ll(3e-5, 1e-4), ll(3e-5, 2e-4), ll(0, 2e-4), ll(0, 1e-4), ll(0, 0)});
  EXPECT_EQ(map.report.polygons, 1u);
  EXPECT_EQ(map.report.vertices, 6u);
  // About 3.3 m wide and 22 m long, near the origin of the local frame.
  const Box box = map.extent();
  EXPECT_NEAR(box.height(), 3.3, 0.1);
  EXPECT_NEAR(box.width(), 22.3, 0.2);
}

TEST(LoadLanelet2, RightBoundRunningBackwardsIsReversedFirst) {
  const std::string text = osm(node(1, 3e-5, 0) + node(2, 3e-5, 1e-4) + node(3, 3e-5, 2e-4) + node(4, 0, 0) +
                               node(5, 0, 1e-4) + node(6, 0, 2e-4) + way(10, {1, 2, 3}) + way(12, {6, 5, 4}) +
                               lanelet(7, 10, 12));
  const DrivableMap map = load_lanelet2(text, "tiny.osm", {});
  ASSERT_EQ(map.polygons.size(), 1u);
  // Same ring as with a forward right bound: no self-crossing bow tie.
  expect_ring(map.polygons[0].outer,
              {ll(3e-5, 0), ll(3e-5, 1e-4), ll(3e-5, 2e-4), ll(0, 2e-4), ll(0, 1e-4), ll(0, 0)});
  EXPECT_TRUE(drivable_exact(map, map.extent().min_x + 11.0, map.extent().min_y + 1.6));
}

TEST(LoadLanelet2, OnlyVehicleSubtypesBecomePolygons) {
  std::string body = node(1, 3e-5, 0) + node(2, 3e-5, 1e-4) + node(4, 0, 0) + node(5, 0, 1e-4) + way(10, {1, 2}) +
                     way(11, {4, 5});
  int id = 100;
  for (const char* subtype : {"road", "", "highway", "play_street", "emergency_lane", "bus_lane", "crosswalk",
                              "walkway", "bicycle_lane", "stairs"})
    body += lanelet(id++, 10, 11, subtype);
  body += "<relation id='500'><member type='way' ref='10' role='refers'/>" + tags("regulatory_element", "speed_limit") +
          "</relation>\n";
  body += multipolygon(600, {10}, {}, "building");
  const DrivableMap map = load_lanelet2(osm(body), "subtypes.osm", {});
  ASSERT_EQ(map.polygons.size(), 6u);
  EXPECT_EQ(map.polygons[1].id, "lanelet 101");  // no subtype tag: a road
  EXPECT_EQ(map.report.skipped.size(), 6u);
  EXPECT_TRUE(has_line(map.report.skipped, "lanelet 106: subtype crosswalk is not for vehicles"));
  EXPECT_TRUE(has_line(map.report.skipped, "lanelet 107: subtype walkway"));
  EXPECT_TRUE(has_line(map.report.skipped, "lanelet 108: subtype bicycle_lane"));
  EXPECT_TRUE(has_line(map.report.skipped, "lanelet 109: subtype stairs"));
  EXPECT_TRUE(has_line(map.report.skipped, "relation 500: type 'regulatory_element' is not a drivable area"));
  EXPECT_TRUE(has_line(map.report.skipped, "multipolygon 600: subtype 'building'"));
  EXPECT_TRUE(map.report.warnings.empty());
}

TEST(LoadLanelet2, MultipolygonJoinsWaysReversingWhereNeededAndKeepsItsHole) {
  // Square A B C D (0.0004 degrees, about 44 m) from ways A-B, C-B (backwards) and C-D-A, listed
  // out of order; a closed inner way E F G E is the hole.
  const std::string text =
      osm(node(1, 0, 0) + node(2, 0, 4e-4) + node(3, 4e-4, 4e-4) + node(4, 4e-4, 0) + node(5, 1e-4, 1e-4) +
          node(6, 1e-4, 3e-4) + node(7, 3e-4, 2e-4) + way(20, {1, 2}) + way(21, {3, 2}) + way(22, {3, 4, 1}) +
          way(23, {5, 6, 7, 5}) + multipolygon(1771728, {20, 22, 21}, {23}));
  const DrivableMap map = load_lanelet2(text, "area.osm", {});
  ASSERT_EQ(map.polygons.size(), 1u);
  const Polygon& p = map.polygons[0];
  EXPECT_EQ(p.id, "multipolygon 1771728");
  expect_ring(starting_at(p.outer, ll(0, 0)), {ll(0, 0), ll(0, 4e-4), ll(4e-4, 4e-4), ll(4e-4, 0)});
  ASSERT_EQ(p.holes.size(), 1u);
  expect_ring(starting_at(p.holes[0], ll(1e-4, 1e-4)), {ll(1e-4, 1e-4), ll(1e-4, 3e-4), ll(3e-4, 2e-4)});
  const Point in_hole = ll(1.5e-4, 2e-4), in_area = ll(3.5e-4, 0.5e-4);
  EXPECT_FALSE(drivable_exact(map, in_hole.x, in_hole.y));
  EXPECT_TRUE(drivable_exact(map, in_area.x, in_area.y));
}

// A lanelet whose bounds are given as several ways (INTERACTION's GL, MA, EP1, FT, SR, EP, MT,
// LN maps do this): the ways chain end to end, in any member order, each reversed as needed.
std::string split_lanelet(int id, const std::vector<int>& left, const std::vector<int>& right) {
  std::string s = "<relation id='" + std::to_string(id) + "'>";
  for (int w : left) s += "<member type='way' ref='" + std::to_string(w) + "' role='left'/>";
  for (int w : right) s += "<member type='way' ref='" + std::to_string(w) + "' role='right'/>";
  return s + tags("lanelet", "road") + "</relation>\n";
}

const std::string kSplitNodes = node(1, 3e-5, 0) + node(2, 3e-5, 1e-4) + node(3, 3e-5, 2e-4) + node(4, 3e-5, 3e-4) +
                                node(5, 0, 0) + node(6, 0, 1.5e-4) + node(7, 0, 3e-4);

TEST(LoadLanelet2, BoundOfSeveralWaysIsTheirChainInAnyOrderAndDirection) {
  // Left 1-2-3-4 as ways 10 (1-2), 11 (3-2, backwards) and 12 (3-4), listed 12, 10, 11; right
  // 5-6-7 as ways 13 (6-7) and 14 (6-5, backwards).
  const std::string ways = way(10, {1, 2}) + way(11, {3, 2}) + way(12, {3, 4}) + way(13, {6, 7}) + way(14, {6, 5});
  const DrivableMap map = load_lanelet2(osm(kSplitNodes + ways + split_lanelet(100, {12, 10, 11}, {13, 14})), "split.osm", {});
  ASSERT_EQ(map.polygons.size(), 1u);
  EXPECT_TRUE(map.report.warnings.empty());
  const Ring want = {ll(3e-5, 0), ll(3e-5, 1e-4), ll(3e-5, 2e-4), ll(3e-5, 3e-4), ll(0, 3e-4), ll(0, 1.5e-4), ll(0, 0)};
  Ring got = starting_at(map.polygons[0].outer, ll(3e-5, 0));
  if (got[1] != want[1]) std::reverse(got.begin() + 1, got.end());  // either orientation
  expect_ring(got, want);
  const Point inside = ll(1.5e-5, 2.5e-4);
  EXPECT_TRUE(drivable_exact(map, inside.x, inside.y));
}

TEST(LoadLanelet2, BoundWaysThatDoNotChainAreAnErrorNamingTheWays) {
  // Way 12 (3-4) shares no end with 10 (1-2): the left bound has a gap.
  const std::string ways = way(10, {1, 2}) + way(12, {3, 4}) + way(13, {5, 6, 7});
  test::expect_error<MapError>(
      [&] { load_lanelet2(osm(kSplitNodes + ways + split_lanelet(100, {10, 12}, {13})), "gap.osm", {}); },
      {"gap.osm", "lanelet 100", "left bound's ways 10, 12 do not form one chain", "way 12"});
}

TEST(LoadLanelet2, MissingNodeOfASplitBoundIsReportedAsAMissingNode) {
  const std::string ways = way(10, {1, 2}) + way(11, {2, 99}) + way(13, {5, 6, 7});
  test::expect_error<MapError>(
      [&] { load_lanelet2(osm(kSplitNodes + ways + split_lanelet(100, {10, 11}, {13})), "hole.osm", {}); },
      {"hole.osm", "lanelet 100: way 11 references missing node 99"});
}

TEST(LoadLanelet2, MultipolygonMemberWithoutARoleIsOuter) {
  // TC_BGR_Intersection_VA: the closing way of a freespace area has role ''.
  const std::string text = osm(node(1, 0, 0) + node(2, 0, 4e-4) + node(3, 4e-4, 4e-4) + way(20, {1, 2, 3}) +
                               way(21, {3, 1}) +
                               "<relation id='300'><member type='way' ref='20' role='outer'/>"
                               "<member type='way' ref='21' role=''/>" + tags("multipolygon", "freespace") +
                               "</relation>\n");
  const DrivableMap map = load_lanelet2(text, "va.osm", {});
  ASSERT_EQ(map.polygons.size(), 1u);
  EXPECT_EQ(map.polygons[0].outer.size(), 3u);
  EXPECT_TRUE(map.report.warnings.empty());
}

TEST(LoadLanelet2, HolesGoToTheOuterRingThatContainsThem) {
  // Two separate squares (type=area, subtype parking); the hole lies in the second.
  const std::string text =
      osm(node(1, 0, 0) + node(2, 0, 1e-4) + node(3, 1e-4, 1e-4) + node(4, 1e-4, 0) + node(11, 0, 3e-4) +
          node(12, 0, 4e-4) + node(13, 1e-4, 4e-4) + node(14, 1e-4, 3e-4) + node(21, 2e-5, 3.2e-4) +
          node(22, 2e-5, 3.8e-4) + node(23, 8e-5, 3.5e-4) + way(30, {1, 2, 3}) + way(31, {3, 4, 1}) +
          way(32, {11, 12, 13, 14, 11}) + way(33, {21, 22}) + way(34, {23, 22}) + way(35, {23, 21}) +
          multipolygon(9, {30, 32, 31}, {33, 34, 35}, "parking", "area"));
  const DrivableMap map = load_lanelet2(text, "two.osm", {});
  ASSERT_EQ(map.polygons.size(), 2u);
  EXPECT_EQ(map.polygons[0].id, "area 9 outer 0");
  EXPECT_EQ(map.polygons[1].id, "area 9 outer 1");
  EXPECT_TRUE(map.polygons[0].holes.empty());
  ASSERT_EQ(map.polygons[1].holes.size(), 1u);
  EXPECT_EQ(map.polygons[1].holes[0].size(), 3u);
}

TEST(LoadLanelet2, OriginMovesTheLocalFrame) {
  LoadOptions options;
  options.origin_lat = 49.0;
  options.origin_lon = 8.4;
  const std::string text = osm(node(1, 49.0, 8.4) + node(2, 49.0, 8.4001) + node(3, 49.00003, 8.4) +
                               node(4, 49.00003, 8.4001) + way(10, {3, 4}) + way(11, {1, 2}) + lanelet(1, 10, 11));
  const DrivableMap map = load_lanelet2(text, "karlsruhe.osm", options);
  ASSERT_EQ(map.polygons.size(), 1u);
  const Ring& r = map.polygons[0].outer;
  EXPECT_DOUBLE_EQ(r[3].x, 0.0);  // node 1, the origin
  EXPECT_DOUBLE_EQ(r[3].y, 0.0);
  EXPECT_NEAR(r[0].y, 3.34, 0.02);
  EXPECT_NEAR(r[1].x, 7.3, 0.1);
}

TEST(LoadLanelet2, SmallFileFromDisk) {
  const std::string path = test::source_path("tests/data/maps/small_lanelet2.osm");
  const DrivableMap map = load_map(path);
  EXPECT_EQ(map.report.format, "lanelet2");
  ASSERT_EQ(map.polygons.size(), 3u);
  EXPECT_EQ(map.polygons[0].id, "lanelet 100");
  EXPECT_EQ(map.polygons[1].id, "lanelet 101");
  EXPECT_EQ(map.polygons[2].id, "multipolygon 200");
  // Lanelet 101's right bound (way 13: 8 -> 6) runs backwards: the ring is 3 7 8 6.
  expect_ring(map.polygons[1].outer, {ll(3e-5, 2e-4), ll(3e-5, 3e-4), ll(0, 3e-4), ll(0, 2e-4)});
  expect_ring(starting_at(map.polygons[2].outer, ll(1e-4, 0)),
              {ll(1e-4, 0), ll(1e-4, 3e-4), ll(3e-4, 3e-4), ll(3e-4, 0)});
  EXPECT_EQ(map.report.skipped.size(), 2u);
  EXPECT_TRUE(has_line(map.report.skipped, "lanelet 102: subtype crosswalk is not for vehicles"));
  EXPECT_TRUE(has_line(map.report.skipped, "relation 300"));
}

// --- CommonRoad -------------------------------------------------------------------------------

TEST(LoadCommonRoad, DirectLaneletsOnlyWithTheReversalRule) {
  const std::string path = test::source_path("tests/data/maps/small_commonroad.xml");
  const DrivableMap map = load_map(path);
  EXPECT_EQ(map.report.format, "commonroad");
  ASSERT_EQ(map.polygons.size(), 2u);
  EXPECT_EQ(map.polygons[0].id, "commonroad lanelet 1");
  expect_ring(map.polygons[0].outer, {{0, 3}, {10, 3}, {10, 0}, {0, 0}});
  // Lanelet 2's right bound runs backwards (20,0 -> 10,0).
  EXPECT_EQ(map.polygons[1].id, "commonroad lanelet 2");
  expect_ring(map.polygons[1].outer, {{10, 3}, {15, 3.5}, {20, 3}, {20, 0}, {10, 0}});
  EXPECT_TRUE(has_line(map.report.skipped, "commonroad lanelet 3: laneletType sidewalk is not for vehicles"));
  EXPECT_TRUE(has_line(map.report.skipped, "commonroad lanelet ref 2 in planningProblem 60: a reference"));
  EXPECT_TRUE(has_line(map.report.skipped, "1 dynamicObstacle"));
  EXPECT_TRUE(drivable_exact(map, 2, 1.5));
}

TEST(LoadCommonRoad, Version2018b) {
  const std::string text = R"(<?xml version="1.0" encoding="utf-8"?>
<commonRoad commonRoadVersion="2018b" benchmarkID="X">
  <lanelet id="100">
    <leftBound><point><x> 0.5 </x><y>2</y></point><point><x>4</x><y>2</y></point></leftBound>
    <rightBound><point><x>0.5</x><y>-1.5e0</y></point><point><x>4</x><y>-1.5</y></point></rightBound>
    <speedLimit>20</speedLimit>
  </lanelet>
  <obstacle id="5"><role>dynamic</role></obstacle>
</commonRoad>)";
  const DrivableMap map = load_commonroad(text, "old.xml", {});
  ASSERT_EQ(map.polygons.size(), 1u);
  expect_ring(map.polygons[0].outer, {{0.5, 2}, {4, 2}, {4, -1.5}, {0.5, -1.5}});
  EXPECT_TRUE(has_line(map.report.skipped, "1 obstacle"));
}

// --- Argoverse 2 ------------------------------------------------------------------------------

TEST(LoadArgoverse2, EachDrivableAreaIsAPolygon) {
  const std::string path = test::source_path("tests/data/maps/small_argoverse2.json");
  const DrivableMap map = load_map(path);
  EXPECT_EQ(map.report.format, "argoverse2");
  ASSERT_EQ(map.polygons.size(), 2u);
  EXPECT_EQ(map.polygons[0].id, "drivable_area 7");
  expect_ring(map.polygons[0].outer, {{0, 0}, {10, 0}, {10, 5}, {0, 5}});
  EXPECT_EQ(map.polygons[1].id, "drivable_area 8");
  expect_ring(map.polygons[1].outer, {{10, 0}, {20, 0}, {15, 5}});
  EXPECT_TRUE(has_line(map.report.skipped, "lane_segments: 2 entries are not drivable areas"));
}

TEST(LoadArgoverse2, AcceptsAnArrayOfAreas) {
  const std::string text =
      R"({"drivable_areas": [{"id": 42, "area_boundary": [{"x": 0, "y": 0}, {"x": 1, "y": 0}, {"x": 0, "y": 1}]}]})";
  const DrivableMap map = load_argoverse2(text, "array.json", {});
  ASSERT_EQ(map.polygons.size(), 1u);
  EXPECT_EQ(map.polygons[0].id, "drivable_area 42");
}

// --- GeoJSON ----------------------------------------------------------------------------------

TEST(LoadGeoJson, PolygonsMultiPolygonsAndSkippedGeometries) {
  const std::string path = test::source_path("tests/data/maps/small.geojson");
  const DrivableMap map = load_map(path);
  EXPECT_EQ(map.report.format, "geojson");
  ASSERT_EQ(map.polygons.size(), 3u);
  EXPECT_EQ(map.polygons[0].id, "geojson feature 0 polygon 0");
  expect_ring(map.polygons[0].outer, {{0, 0}, {10, 0}, {10, 10}, {0, 10}});  // closing vertex dropped
  ASSERT_EQ(map.polygons[0].holes.size(), 1u);
  expect_ring(map.polygons[0].holes[0], {{4, 4}, {6, 4}, {6, 6}, {4, 6}});
  EXPECT_EQ(map.polygons[1].id, "geojson feature 1 polygon 0");
  EXPECT_EQ(map.polygons[2].id, "geojson feature 1 polygon 1");
  expect_ring(map.polygons[2].outer, {{40, 0}, {50, 0}, {45, 5}});
  EXPECT_TRUE(has_line(map.report.skipped, "geojson feature 2: geometry type LineString is not a polygon"));
  EXPECT_TRUE(has_line(map.report.skipped, "geojson feature 3: has no geometry"));
  EXPECT_TRUE(has_line(map.report.skipped, "geojson feature 4: geometry type GeometryCollection"));
  EXPECT_FALSE(drivable_exact(map, 5, 5));
  EXPECT_TRUE(drivable_exact(map, 2, 2));
}

TEST(LoadGeoJson, SingleFeatureAndBareGeometry) {
  const std::string feature =
      R"({"type": "Feature", "geometry": {"type": "Polygon", "coordinates": [[[0,0],[1,0],[1,1],[0,0]]]}})";
  EXPECT_EQ(load_geojson(feature, "f.geojson", {}).polygons.size(), 1u);
  const std::string bare = R"({"type": "MultiPolygon", "coordinates": [[[[0,0],[1,0],[1,1]]], [[[5,5],[6,5],[6,6]]]]})";
  const DrivableMap map = load_geojson(bare, "g.geojson", {});
  ASSERT_EQ(map.polygons.size(), 2u);
  EXPECT_EQ(map.polygons[1].id, "geojson feature 0 polygon 1");
}

TEST(LoadGeoJson, LonLatIsProjectedWhenAnOriginIsSet) {
  LoadOptions options;
  options.origin_set = true;
  options.origin_lat = 49.0;
  options.origin_lon = 8.4;
  const std::string text =
      R"({"type": "Polygon", "coordinates": [[[8.4, 49.0], [8.401, 49.0], [8.401, 49.001], [8.4, 49.0]]]})";
  const DrivableMap map = load_geojson(text, "lonlat.geojson", options);
  ASSERT_EQ(map.polygons.size(), 1u);
  const UtmProjector utm(49.0, 8.4);
  expect_ring(map.polygons[0].outer, {utm.forward(49.0, 8.4), utm.forward(49.0, 8.401), utm.forward(49.001, 8.401)});
  EXPECT_DOUBLE_EQ(map.polygons[0].outer[0].x, 0.0);
  EXPECT_NEAR(map.polygons[0].outer[2].y, 111.0, 1.0);  // 0.001 degree of latitude north
}

TEST(LoadGeoJson, BracketsInsideStringsAreNotNesting) {
  const std::string deep_string(1000, '[');
  const std::string text = R"({"type": "Feature", "properties": {"note": ")" + deep_string +
                           R"("}, "geometry": {"type": "Polygon", "coordinates": [[[0,0],[1,0],[1,1]]]}})";
  EXPECT_EQ(load_geojson(text, "s.geojson", {}).polygons.size(), 1u);
}

// --- shared real data -------------------------------------------------------------------------

TEST(LoadSharedData, InteractionEP0AndItsVehicleTracks) {
  CATF_SHARED_OR_SKIP(osm_path, "interaction/DR_USA_Intersection_EP0.osm");
  CATF_SHARED_OR_SKIP(csv_path, "interaction/vehicle_tracks_000.csv");
  const DrivableMap map = load_map(osm_path);
  ASSERT_EQ(map.polygons.size(), 60u);
  const auto lanelets = std::count_if(map.polygons.begin(), map.polygons.end(),
                                      [](const Polygon& p) { return p.id.rfind("lanelet ", 0) == 0; });
  EXPECT_EQ(lanelets, 59);
  EXPECT_EQ(map.polygons.back().id, "multipolygon 1771728");
  EXPECT_EQ(map.report.skipped.size(), 4u);  // the four regulatory elements
  for (const char* id : {"relation 50000", "relation 50001", "relation 50002", "relation 50003"})
    EXPECT_TRUE(has_line(map.report.skipped, id)) << id;
  EXPECT_TRUE(map.report.warnings.empty());

  std::ifstream csv(csv_path);
  std::string line;
  std::getline(csv, line);
  ASSERT_EQ(line.rfind("track_id,frame_id,timestamp_ms,agent_type,x,y", 0), 0u) << line;
  std::size_t rows = 0, drivable = 0;
  while (std::getline(csv, line)) {
    std::stringstream fields(line);
    std::string f[6];
    for (std::string& field : f) std::getline(fields, field, ',');
    ++rows;
    if (drivable_exact(map, std::stod(f[4]), std::stod(f[5]))) ++drivable;
  }
  EXPECT_EQ(rows, 14118u);
  const double share = 100.0 * static_cast<double>(drivable) / static_cast<double>(rows);
  std::printf("EP0: %zu of %zu track positions drivable (%.3f %%)\n", drivable, rows, share);
  EXPECT_GE(share, 99.9);
}

TEST(LoadSharedData, CommonRoadUS101EveryVehiclePositionIsDrivable) {
  CATF_SHARED_OR_SKIP(path, "commonroad/USA_US101-4_1_T-1.xml");
  const DrivableMap map = load_map(path);
  ASSERT_EQ(map.polygons.size(), 12u);
  EXPECT_EQ(map.polygons[0].id, "commonroad lanelet 2");

  pugi::xml_document doc;
  ASSERT_TRUE(doc.load_file(path.c_str()));
  std::size_t positions = 0, obstacles = 0;
  std::vector<std::string> off_map;
  const auto check = [&](pugi::xml_node point, const std::string& where) {
    const double x = std::stod(point.child_value("x")), y = std::stod(point.child_value("y"));
    ++positions;
    if (!drivable_exact(map, x, y)) off_map.push_back(where + " (" + std::to_string(x) + ", " + std::to_string(y) + ")");
  };
  for (pugi::xml_node obstacle : doc.child("commonRoad").children("dynamicObstacle")) {
    ++obstacles;
    const std::string id = obstacle.attribute("id").value();
    check(obstacle.child("initialState").child("position").child("point"), "obstacle " + id + " initial state");
    for (pugi::xml_node state : obstacle.child("trajectory").children("state"))
      check(state.child("position").child("point"), "obstacle " + id + " at time " + state.child("time").child_value("exact"));
  }
  EXPECT_EQ(obstacles, 22u);
  EXPECT_GT(positions, 1000u);
  EXPECT_TRUE(off_map.empty()) << off_map.size() << " positions off the map, first: " << (off_map.empty() ? "" : off_map.front());
}

TEST(LoadSharedData, Argoverse2MapArchive) {
  CATF_SHARED_OR_SKIP(path, "argoverse2/log_map_archive_0a0a2bb7-c4f4-44cd-958a-9ee15cb34aca.json");
  const DrivableMap map = load_map(path);
  EXPECT_EQ(map.report.format, "argoverse2");
  ASSERT_EQ(map.polygons.size(), 3u);
  for (const char* id : {"drivable_area 10707192", "drivable_area 10707225", "drivable_area 10707240"})
    EXPECT_TRUE(std::any_of(map.polygons.begin(), map.polygons.end(), [&](const Polygon& p) { return p.id == id; }))
        << id;
  // An Argoverse 2 log map covers some tens to a few hundred metres of city, in city coordinates.
  const Box box = map.extent();
  EXPECT_GT(box.width(), 20.0);
  EXPECT_LT(box.width(), 1000.0);
  EXPECT_GT(box.height(), 20.0);
  EXPECT_LT(box.height(), 1000.0);
  EXPECT_GT(map.vertex_count(), 30u);
}

TEST(LoadSharedData, LoadersAgreeWithLoadMapOnText) {
  CATF_SHARED_OR_SKIP(path, "interaction/DR_USA_Intersection_EP0.osm");
  const DrivableMap direct = load_lanelet2(catf::test::read_text(path), "EP0", {});
  EXPECT_EQ(direct.report.file, "EP0");
  EXPECT_EQ(direct.vertex_count(), load_map(path).vertex_count());
}

}  // namespace
}  // namespace catf::map
