// Lanelet2 OSM: drivable lanelets (left bound + reversed right bound) and freespace/parking
// multipolygons (ways chained into rings), projected from lat/lon with UtmProjector.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <deque>
#include <functional>
#include <optional>
#include <type_traits>
#include <unordered_map>
#include <unordered_set>

#include "catf/map/load.h"
#include "catf/map/projection.h"
#include "loader_util.h"

namespace catf::map {
namespace {

using detail::ElementError;

bool is_vehicle_lanelet(const std::string& subtype) {
  return subtype.empty() || subtype == "road" || subtype == "highway" || subtype == "play_street" ||
         subtype == "emergency_lane" || subtype == "bus_lane";
}

std::string tag(pugi::xml_node element, const char* key) {
  for (pugi::xml_node t : element.children("tag"))
    if (std::string(t.attribute("k").value()) == key) return t.attribute("v").value();
  return {};
}

class Osm {
 public:
  Osm(const pugi::xml_node root, const std::string& name, const std::string& text, const LoadOptions& options,
      DrivableMap& map)
      : name_(name), projector_(make_projector(name, options)) {
    for (pugi::xml_node e : root.children()) {
      const std::string kind = e.name();
      if (kind != "node" && kind != "way") continue;
      const std::string id = e.attribute("id").value();
      if (id.empty()) throw MapError(name + ": " + kind + " without id at " + detail::text_place(text, e.offset_debug()));
      auto& index = kind == "node" ? nodes_ : ways_;
      if (!index.emplace(id, e).second) map.report.warnings.push_back(kind + " " + id + " is defined twice; the first is used");
    }
  }

  // The node ids of a way; `element` is the relation that needs it.
  std::vector<std::string> way_nodes(const std::string& way_id, const std::string& element) const {
    const auto it = ways_.find(way_id);
    if (it == ways_.end()) throw ElementError(element + ": references missing way " + way_id);
    std::vector<std::string> ids;
    for (pugi::xml_node nd : it->second.children("nd")) ids.emplace_back(nd.attribute("ref").value());
    return ids;
  }

  Point point(const std::string& node_id, const std::string& way_id, const std::string& element) {
    if (const auto cached = projected_.find(node_id); cached != projected_.end()) return cached->second;
    const auto it = nodes_.find(node_id);
    if (it == nodes_.end()) throw ElementError(element + ": way " + way_id + " references missing node " + node_id);
    const std::string where = element + ": node " + node_id;
    double lat = 0.0, lon = 0.0;
    if (!detail::parse_number(it->second.attribute("lat").value(), lat) ||
        !detail::parse_number(it->second.attribute("lon").value(), lon))
      throw ElementError(where + " has no numeric lat/lon");
    if (!std::isfinite(lat) || !std::isfinite(lon)) throw MapError(name_ + ": " + where + " has a non-finite coordinate");
    Point p;
    try {
      p = projector_.forward(lat, lon);
    } catch (const MapError& e) {
      throw MapError(name_ + ": " + where + ": " + e.what());
    }
    projected_.emplace(node_id, p);
    return p;
  }

  std::vector<Point> points(const std::vector<std::string>& node_ids, const std::string& way_id,
                            const std::string& element) {
    std::vector<Point> out;
    out.reserve(node_ids.size());
    for (const std::string& id : node_ids) out.push_back(point(id, way_id, element));
    return out;
  }

 private:
  static UtmProjector make_projector(const std::string& name, const LoadOptions& options) {
    try {
      return UtmProjector(options.origin_lat, options.origin_lon);
    } catch (const MapError& e) {
      throw MapError(name + ": " + e.what());
    }
  }

  std::string name_;
  UtmProjector projector_;
  std::unordered_map<std::string, pugi::xml_node> nodes_, ways_;
  std::unordered_map<std::string, Point> projected_;
};

struct PointHash {
  std::size_t operator()(const Point& p) const {
    return std::hash<double>()(p.x) * 1000003u ^ std::hash<double>()(p.y);
  }
};
template <class T>
using HashOf = std::conditional_t<std::is_same_v<T, Point>, PointHash, std::hash<T>>;

// Joins parts end to end into a chain: starting from one part, it attaches, again and again, the
// unused part of lowest index that has an end at either end of the chain (reversed as needed).
// Each part's ends are indexed once, so a bound of many ways joins in linear time.
template <class T>
class Chainer {
 public:
  explicit Chainer(const std::vector<std::vector<T>>& parts) : parts_(parts), used_(parts.size(), false) {
    for (std::size_t j = 0; j < parts.size(); ++j) {
      at_[parts[j].front()].indices.push_back(j);
      if (!(parts[j].back() == parts[j].front())) at_[parts[j].back()].indices.push_back(j);
    }
  }
  bool used(std::size_t j) const { return used_[j]; }
  // Starts a chain from part j.
  std::deque<T> start(std::size_t j) {
    used_[j] = true;
    return std::deque<T>(parts_[j].begin(), parts_[j].end());
  }
  // Attaches one part to `chain`; false when no unused part meets either end.
  bool extend(std::deque<T>& chain) {
    const std::size_t j = std::min(first_unused(chain.back()), first_unused(chain.front()));
    if (j == kNone) return false;
    used_[j] = true;
    const std::vector<T>& w = parts_[j];
    const bool reverse = w.back() == chain.back() || w.front() == chain.front();
    const T& first = reverse ? w.back() : w.front();
    if (first == chain.back()) {
      if (reverse) chain.insert(chain.end(), w.rbegin() + 1, w.rend());
      else chain.insert(chain.end(), w.begin() + 1, w.end());
    } else if (reverse) {
      chain.insert(chain.begin(), w.rbegin(), w.rend() - 1);
    } else {
      chain.insert(chain.begin(), w.begin(), w.end() - 1);
    }
    return true;
  }

 private:
  static constexpr std::size_t kNone = static_cast<std::size_t>(-1);
  struct Ends {
    std::vector<std::size_t> indices;  // ascending
    std::size_t next = 0;              // those before it are used
  };
  std::size_t first_unused(const T& end) {
    const auto it = at_.find(end);
    if (it == at_.end()) return kNone;
    Ends& e = it->second;
    while (e.next < e.indices.size() && used_[e.indices[e.next]]) ++e.next;
    return e.next < e.indices.size() ? e.indices[e.next] : kNone;
  }
  const std::vector<std::vector<T>>& parts_;
  std::vector<bool> used_;
  std::unordered_map<T, Ends, HashOf<T>> at_;
};

// The way members with this role, in file order; a member of another type is an error.
std::vector<std::string> member_ways(pugi::xml_node relation, const char* role, const std::string& element) {
  std::vector<std::string> ways;
  for (pugi::xml_node m : relation.children("member")) {
    if (std::string(m.attribute("role").value()) != role) continue;
    if (std::string(m.attribute("type").value()) != "way")
      throw ElementError(element + ": " + role + " member is not a way");
    ways.emplace_back(m.attribute("ref").value());
  }
  if (ways.empty()) throw ElementError(element + ": has no " + role + " bound");
  return ways;
}

std::string id_list(const std::vector<std::string>& ids) {
  std::string out;
  for (std::size_t i = 0; i < ids.size(); ++i) out += (i ? ", " : "") + ids[i];
  return out;
}

// A bound given as several ways is their chain: joined end to end, in any member order, each way
// reversed as needed. Ways meet at a shared node (or two nodes at the same position).
std::vector<Point> bound_chain(Osm& osm, const std::vector<std::string>& ways, const char* role,
                               const std::string& element) {
  std::vector<std::vector<Point>> parts;
  std::size_t vertices = 0;
  for (const std::string& way : ways) {
    const std::vector<std::string> nodes = osm.way_nodes(way, element);
    if ((vertices += nodes.size()) > kMaxMapVertices)  // a way listed many times counts each time
      throw ElementError(element + ": its " + role + " bound has more than " + std::to_string(kMaxMapVertices) +
                         " vertices (the limit)");
    parts.push_back(osm.points(nodes, way, element));  // missing nodes first
    if (parts.back().size() < 2)
      throw ElementError(element + ": " + role + " bound (way " + way + ") has " +
                         detail::count_of(parts.back().size(), "point") + ", at least 2 are needed");
  }
  Chainer<Point> chainer(parts);
  std::deque<Point> chain = chainer.start(0);
  for (std::size_t joined = 1; joined < parts.size(); ++joined) {
    if (!chainer.extend(chain)) {
      std::vector<std::string> loose;
      for (std::size_t j = 0; j < parts.size(); ++j)
        if (!chainer.used(j)) loose.push_back(ways[j]);
      throw ElementError(element + ": the " + role + " bound's ways " + id_list(ways) +
                         " do not form one chain end to end (way" + (loose.size() > 1 ? "s " : " ") +
                         id_list(loose) + " meet" + (loose.size() > 1 ? "" : "s") + " no end of the others)");
    }
  }
  return std::vector<Point>(chain.begin(), chain.end());
}

void add_lanelet(DrivableMap& map, Osm& osm, pugi::xml_node relation, const std::string& element) {
  std::vector<Point> bounds[2];
  const char* roles[2] = {"left", "right"};
  for (int side = 0; side < 2; ++side)
    bounds[side] = bound_chain(osm, member_ways(relation, roles[side], element), roles[side], element);
  detail::add_element_polygon(map, {detail::lanelet_ring(bounds[0], bounds[1]), {}, element});
}

// A ring of node ids (stored open). `open_from`/`open_to`: set when the ways formed a chain whose
// ends do not meet; the ring is then closed by a straight edge between them, as a polygon's
// last vertex joins its first.
struct JoinedRing {
  std::vector<std::string> nodes;
  bool closed_by_edge = false;
  std::string first_way;
};

// A ring of fewer than three distinct nodes that shares a node with another ring is an
// out-and-back whose ways were chained on their own (way 6 -> 7, then way 7 -> 6, leaving the
// ring's other ways at node 6): it goes back into that ring at the shared node, so the spike is
// a line of its edges as docs/design.md says, not a degenerate ring of its own.
void splice_spikes(std::vector<JoinedRing>& rings) {
  const auto degenerate = [](const JoinedRing& r) {
    return std::unordered_set<std::string>(r.nodes.begin(), r.nodes.end()).size() < 3;
  };
  for (std::size_t s = 0; s < rings.size();) {
    bool spliced = false;
    if (degenerate(rings[s])) {
      const std::vector<std::string>& spike = rings[s].nodes;
      for (std::size_t r = 0; r < rings.size() && !spliced; ++r) {
        if (r == s || degenerate(rings[r])) continue;
        std::vector<std::string>& ring = rings[r].nodes;
        for (std::size_t k = 0; k < spike.size() && !spliced; ++k) {
          const auto at = std::find(ring.begin(), ring.end(), spike[k]);
          if (at == ring.end()) continue;
          // The spike from its node k round to k again, after that node's place in the ring.
          std::vector<std::string> loop;
          for (std::size_t j = 1; j <= spike.size(); ++j) loop.push_back(spike[(k + j) % spike.size()]);
          ring.insert(at + 1, loop.begin(), loop.end());
          spliced = true;
        }
      }
    }
    if (spliced)
      rings.erase(rings.begin() + static_cast<std::ptrdiff_t>(s));
    else
      ++s;
  }
}

// Chains ways end to end (reversing where needed) into rings of node ids. A closed way is a ring
// by itself; a chain that meets no further way is closed by an edge between its ends.
std::vector<JoinedRing> join_rings(std::vector<std::pair<std::string, std::vector<std::string>>> ways,
                                   const std::string& role, const std::string& element) {
  for (const auto& [id, nodes] : ways)
    if (nodes.size() < 2)
      throw ElementError(element + ": " + role + " way " + id + " has " + detail::count_of(nodes.size(), "node") +
                         ", at least 2 are needed");
  std::vector<JoinedRing> rings;
  std::vector<std::vector<std::string>> nodes;
  for (auto& way : ways) nodes.push_back(std::move(way.second));  // ids stay in `ways`
  Chainer<std::string> chainer(nodes);
  for (std::size_t start = 0; start < ways.size(); ++start) {
    if (chainer.used(start)) continue;
    std::deque<std::string> chain = chainer.start(start);
    while (chain.front() != chain.back() && chainer.extend(chain)) {
    }
    JoinedRing ring;
    ring.first_way = ways[start].first;
    ring.closed_by_edge = chain.front() != chain.back();
    if (!ring.closed_by_edge) chain.pop_back();  // the ring is stored open
    ring.nodes.assign(std::make_move_iterator(chain.begin()), std::make_move_iterator(chain.end()));
    rings.push_back(std::move(ring));
  }
  splice_spikes(rings);
  return rings;
}

// Decided by the first hole vertex that is not also a vertex of the outer ring (`vertices`).
bool ring_contains(const Ring& outer, const std::unordered_set<Point, PointHash>& vertices, const Ring& hole) {
  for (const Point& p : hole)
    if (!vertices.count(p)) return detail::ring_covers(outer, p);
  return true;
}

void add_multipolygon(DrivableMap& map, Osm& osm, pugi::xml_node relation, const std::string& element) {
  std::vector<std::pair<std::string, std::vector<std::string>>> ways[2];  // outer, inner
  std::size_t vertices = 0;
  for (pugi::xml_node m : relation.children("member")) {
    std::string role = m.attribute("role").value();
    if (role.empty()) role = "outer";  // the usual OSM reading of a member without a role
    if (role != "outer" && role != "inner") continue;
    if (std::string(m.attribute("type").value()) != "way")
      throw ElementError(element + ": " + role + " member is not a way");
    const std::string way = m.attribute("ref").value();
    std::vector<std::string> nodes = osm.way_nodes(way, element);
    // A way may be listed many times: its vertices count each time, before they are copied.
    vertices += nodes.size();
    if (map.report.vertices + vertices > kMaxMapVertices)
      throw ElementError(element + ": its members have more than " + std::to_string(kMaxMapVertices) +
                         " vertices with the map's others (the limit)");
    osm.points(nodes, way, element);  // resolves every node now, so errors name the way
    ways[role == "outer" ? 0 : 1].emplace_back(way, std::move(nodes));
  }
  if (ways[0].empty()) throw ElementError(element + ": has no outer way");

  // A ring whose ways do not meet end to end is closed by a straight edge, with a warning.
  const auto ring_points = [&](const JoinedRing& ring, const char* which) {
    Ring points = osm.points(ring.nodes, std::string("of the ") + which + " ring", element);
    if (ring.closed_by_edge) {
      const double gap = std::hypot(points.front().x - points.back().x, points.front().y - points.back().y);
      char text[64];
      std::snprintf(text, sizeof text, "%.3f", gap);
      map.report.warnings.push_back(map.report.file + ": " + element + ": the " + which + " ring's ways (from way " +
                                    ring.first_way + ") end at nodes " + ring.nodes.back() + " and " +
                                    ring.nodes.front() + ", " + text + " m apart; closed by a straight edge");
    }
    return points;
  };
  std::vector<Polygon> polygons;
  for (const JoinedRing& ring : join_rings(ways[0], "outer", element))
    polygons.push_back({ring_points(ring, "outer"), {}, element});
  if (polygons.size() > 1)
    for (std::size_t k = 0; k < polygons.size(); ++k) polygons[k].id += " outer " + std::to_string(k);

  std::vector<std::unordered_set<Point, PointHash>> outer_vertices;
  if (polygons.size() > 1)
    for (const Polygon& p : polygons) outer_vertices.emplace_back(p.outer.begin(), p.outer.end());
  for (const JoinedRing& ring : join_rings(ways[1], "inner", element)) {
    Ring hole = ring_points(ring, "inner");
    // The hole goes to the smallest outer ring that contains it.
    Polygon* owner = polygons.size() == 1 ? &polygons[0] : nullptr;
    for (std::size_t k = 0; k < outer_vertices.size(); ++k) {
      Polygon& p = polygons[k];
      if (ring_contains(p.outer, outer_vertices[k], hole) &&
          (!owner || detail::ring_area(p.outer) < detail::ring_area(owner->outer)))
        owner = &p;
    }
    if (!owner) throw ElementError(element + ": inner ring at node " + ring.nodes.front() + " lies in no outer ring");
    owner->holes.push_back(std::move(hole));
  }
  for (Polygon& p : polygons) detail::clean_polygon(p, map.report.file);
  for (Polygon& p : polygons) add_polygon(map, std::move(p));
}

}  // namespace

DrivableMap load_lanelet2(const std::string& text, const std::string& name, const LoadOptions& options) {
  DrivableMap map = detail::start_map(name, MapFormat::Lanelet2);
  pugi::xml_document doc;
  detail::parse_xml(doc, text, name);
  const pugi::xml_node root = doc.document_element();
  if (std::string(root.name()) != "osm")
    throw MapError(name + ": root element is <" + root.name() + ">, expected <osm> (Lanelet2 OSM)");
  Osm osm(root, name, text, options, map);

  for (pugi::xml_node relation : root.children("relation")) {
    const std::string id = relation.attribute("id").value();
    const std::string type = tag(relation, "type");
    const std::string subtype = tag(relation, "subtype");
    if (type == "lanelet") {
      const std::string element = "lanelet " + id;
      if (!is_vehicle_lanelet(subtype)) {
        map.report.skipped.push_back(element + ": subtype " + subtype + " is not for vehicles");
        continue;
      }
      detail::per_element(map, options, [&] { add_lanelet(map, osm, relation, element); });
    } else if (type == "multipolygon" || type == "area") {
      const std::string element = type + " " + id;
      if (subtype != "freespace" && subtype != "parking") {
        map.report.skipped.push_back(element + ": subtype '" + subtype + "' is not freespace or parking");
        continue;
      }
      detail::per_element(map, options, [&] { add_multipolygon(map, osm, relation, element); });
    } else {
      map.report.skipped.push_back("relation " + id + ": type '" + type + "' is not a drivable area");
    }
  }
  return map;
}

}  // namespace catf::map
