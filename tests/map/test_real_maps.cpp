// Every Lanelet2 map of the shared INTERACTION data loads without --lenient, and agrees with an
// independent reading of the same file: the test parses the OSM itself (pugixml), projects the
// nodes itself (GeographicLib, the origin's UTM zone as Lanelet2 does), and checks that every
// lanelet of a vehicle subtype and every freespace/parking area is a polygon made of exactly its
// members' nodes, each of its edges a segment of a member way (or one of the few closing edges a
// ring needs). Then the index is exact on every vertex, edge midpoint and point 1e-9 m to 1e-3 m
// to either side of every edge.
#include <gtest/gtest.h>

#include <GeographicLib/UTMUPS.hpp>
#include <pugixml.hpp>

#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "catf/map/grid_index.h"
#include "catf/map/load.h"
#include "test_support.h"

namespace catf::map {
namespace {

// The test's own reading of a Lanelet2 file (INTERACTION convention: origin 0,0).
struct OsmReading {
  std::map<std::string, Point> nodes;                      // projected
  std::map<std::string, std::vector<std::string>> ways;    // node ids
  // element id ("lanelet 123", "multipolygon 456") -> its member ways
  std::map<std::string, std::vector<std::string>> expected;
};

Point project(double lat, double lon) {
  int zone0 = 0, zone = 0;
  bool north0 = true, north = true;
  double x0 = 0, y0 = 0, x = 0, y = 0;
  GeographicLib::UTMUPS::Forward(0.0, 0.0, zone0, north0, x0, y0);
  GeographicLib::UTMUPS::Forward(lat, lon, zone, north, x, y, zone0);
  if (north != north0) y += north0 ? -10000000.0 : 10000000.0;
  return {x - x0, y - y0};
}

std::string tag_value(pugi::xml_node e, const std::string& key) {
  for (pugi::xml_node t : e.children("tag"))
    if (key == t.attribute("k").value()) return t.attribute("v").value();
  return "";
}

OsmReading read_osm(const std::string& path) {
  pugi::xml_document doc;
  EXPECT_TRUE(doc.load_file(path.c_str())) << path;
  OsmReading r;
  const pugi::xml_node osm = doc.child("osm");
  for (pugi::xml_node n : osm.children("node"))
    r.nodes[n.attribute("id").value()] = project(n.attribute("lat").as_double(), n.attribute("lon").as_double());
  for (pugi::xml_node w : osm.children("way"))
    for (pugi::xml_node nd : w.children("nd")) r.ways[w.attribute("id").value()].push_back(nd.attribute("ref").value());
  const std::set<std::string> vehicle = {"", "road", "highway", "play_street", "emergency_lane", "bus_lane"};
  for (pugi::xml_node rel : osm.children("relation")) {
    const std::string type = tag_value(rel, "type"), subtype = tag_value(rel, "subtype");
    const bool lanelet = type == "lanelet" && vehicle.count(subtype);
    const bool area = (type == "multipolygon" || type == "area") && (subtype == "freespace" || subtype == "parking");
    if (!lanelet && !area) continue;
    std::vector<std::string>& members = r.expected[type + " " + rel.attribute("id").value()];
    for (pugi::xml_node m : rel.children("member")) {
      const std::string role = m.attribute("role").value();
      const bool wanted = lanelet ? (role == "left" || role == "right") : (role == "outer" || role == "inner" || role.empty());
      if (wanted && std::string(m.attribute("type").value()) == "way") members.push_back(m.attribute("ref").value());
    }
  }
  return r;
}

using Key = std::pair<double, double>;
using Segment = std::pair<Key, Key>;
Key key(const Point& p) { return {p.x, p.y}; }

std::vector<const Ring*> rings_of(const Polygon& p) {
  std::vector<const Ring*> rings = {&p.outer};
  for (const Ring& h : p.holes) rings.push_back(&h);
  return rings;
}

// An element may become several polygons ("multipolygon 7 outer 0", "... outer 1").
void check_element(const OsmReading& osm, const std::vector<const Polygon*>& polygons,
                   const std::vector<std::string>& ways, bool lanelet, const std::string& id) {
  std::set<Key> want;
  std::set<Segment> segments;  // both directions
  for (const std::string& w : ways) {
    const std::vector<std::string>& ids = osm.ways.at(w);
    for (std::size_t i = 0; i < ids.size(); ++i) {
      want.insert(key(osm.nodes.at(ids[i])));
      if (i == 0) continue;
      const Key a = key(osm.nodes.at(ids[i - 1])), b = key(osm.nodes.at(ids[i]));
      segments.insert({a, b});
      segments.insert({b, a});
    }
  }
  std::set<Key> got;
  std::size_t closing = 0, rings = 0;
  for (const Polygon* p : polygons)
    for (const Ring* ring : rings_of(*p)) {
      ++rings;
      for (std::size_t i = 0; i < ring->size(); ++i) {
        got.insert(key((*ring)[i]));
        if (!segments.count({key((*ring)[i]), key((*ring)[(i + 1) % ring->size()])})) ++closing;
      }
    }
  EXPECT_EQ(got, want) << id << ": the polygon's vertices are not its members' nodes";
  // A lanelet's ring joins its two bounds' ends; an area's rings follow their ways, except where
  // a chain of ways does not close (one straight edge each).
  EXPECT_LE(closing, lanelet ? 2u : rings) << id << ": edges that follow no member way";
}

void check_exact(const DrivableMap& map, const GridIndex& index) {
  std::vector<Point> probes;
  for (const Polygon& p : map.polygons)
    for (const Ring* ring : rings_of(p))
      for (std::size_t i = 0; i < ring->size(); ++i) {
        const Point a = (*ring)[i], b = (*ring)[(i + 1) % ring->size()];
        const Point mid{(a.x + b.x) / 2, (a.y + b.y) / 2};
        probes.push_back(a);
        probes.push_back(mid);
        const double len = std::hypot(b.x - a.x, b.y - a.y);
        if (len == 0) continue;
        const double nx = -(b.y - a.y) / len, ny = (b.x - a.x) / len;
        for (double d : {1e-9, 1e-7, 1e-6, 1e-4, 1e-3})
          for (double s : {d, -d}) probes.push_back({mid.x + s * nx, mid.y + s * ny});
      }
  std::vector<std::uint8_t> got(probes.size());
  index.drivable(probes.data(), probes.size(), got.data());
  std::size_t wrong = 0, vertices_off = 0;
  for (std::size_t k = 0; k < probes.size(); ++k) {
    const bool exact = drivable_exact(map, probes[k].x, probes[k].y);
    if (static_cast<bool>(got[k]) != exact && ++wrong <= 3)
      ADD_FAILURE() << map.report.file << ": (" << probes[k].x << ", " << probes[k].y << ") index " << int(got[k])
                    << ", exact " << exact;
  }
  for (const Polygon& p : map.polygons)
    for (const Point& v : p.outer) vertices_off += !index.drivable(v.x, v.y);
  EXPECT_EQ(wrong, 0u) << map.report.file << ": of " << probes.size() << " probes";
  EXPECT_EQ(vertices_off, 0u) << map.report.file << ": vertices must be drivable (closed union)";
}

TEST(RealMaps, EveryInteractionMapLoadsAndAgreesWithAnIndependentReading) {
  CATF_SHARED_OR_SKIP(dir, "interaction/maps");
  std::size_t maps = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".osm") continue;
    const std::string path = entry.path().string();
    SCOPED_TRACE(path);
    ++maps;
    DrivableMap map;
    ASSERT_NO_THROW(map = load_map(path)) << "without --lenient";
    const OsmReading osm = read_osm(path);
    std::map<std::string, std::vector<const Polygon*>> by_id;
    for (const Polygon& p : map.polygons) by_id[p.id.substr(0, p.id.find(" outer "))].push_back(&p);
    EXPECT_EQ(by_id.size(), osm.expected.size());
    for (const auto& [id, ways] : osm.expected) {
      const auto it = by_id.find(id);
      if (it == by_id.end()) {
        ADD_FAILURE() << id << " is missing";
        continue;
      }
      check_element(osm, it->second, ways, id.rfind("lanelet ", 0) == 0, id);
    }
    check_exact(map, GridIndex::build(map));
  }
  EXPECT_GE(maps, 7u) << "the shared data has seven INTERACTION maps";
}

}  // namespace
}  // namespace catf::map
