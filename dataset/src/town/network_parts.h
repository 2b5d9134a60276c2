// The pieces the town's road network is built from, shared by its stages: the grid of nodes and
// edges (network_grid.cpp: every random draw), the roads between the nodes (network_roads.cpp)
// and the nodes themselves: curves, roundabouts, junctions (network_nodes.cpp); network.cpp runs
// them in order. Included by those files only.
#pragma once

#include <cmath>
#include <vector>

#include "town_internal.h"

namespace catf::dataset::town {

inline V2 rot(const V2& v, double a) {
  const double c = std::cos(a), s = std::sin(a);
  return V2(c * v.x() - s * v.y(), s * v.x() + c * v.y());
}
inline V2 right_of(const V2& u) { return V2(u.y(), -u.x()); }
inline double cross(const V2& a, const V2& b) { return a.x() * b.y() - a.y() * b.x(); }

enum class NodeType { Curve, T, Four, Roundabout };

struct Arm {
  V2 u;             // unit direction from the node along the road
  int lanes = 1;    // per direction
  int edge = -1;    // index into edges, or -1 for a border stub
  int port = -1;
  double angle = 0.0;
};

struct Node {
  V2 c;
  int gx = 0, gy = 0;
  std::vector<Arm> arms;
  NodeType type = NodeType::T;
  bool stop = false;
  double d = 0.0;          // distance from the centre to the ports
  double min_gap = 0.0;    // smallest angle between neighbouring arms
  double r_island = 0.0;   // roundabouts
};

struct Edge {
  int a = -1, b = -1;
  int lanes = 1;
  double bow = 0.0;        // radians the road leaves its nodes off the straight line
  bool removed = false;
};

struct Port {
  int node = -1;
  V2 e, u;                 // point and outward unit direction
  int n = 1;
  std::vector<int> in, out;  // lane ids toward / away from the node, index 0 = rightmost
};

struct Builder {
  Network& net;
  std::vector<Port> ports;

  int add_lane(Lane lane) {
    finish_lane(lane);
    net.lanes.push_back(std::move(lane));
    return static_cast<int>(net.lanes.size()) - 1;
  }
  void link(int a, int b, double w) {
    net.lanes[static_cast<std::size_t>(a)].next.push_back(b);
    net.lanes[static_cast<std::size_t>(a)].weight.push_back(w);
    net.lanes[static_cast<std::size_t>(b)].prev.push_back(a);
  }
  void add_polygon(std::vector<V2> ring, std::vector<std::vector<V2>> holes = {}) {
    net.polygons.push_back(std::move(ring));
    net.holes.push_back(std::move(holes));
  }
  // A polygon around a lane centreline, half a lane each side.
  void lane_polygon(const std::vector<V2>& pts) {
    std::vector<V2> left, right;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const V2 t = (pts[std::min(i + 1, pts.size() - 1)] - pts[i > 0 ? i - 1 : 0]).normalized();
      left.push_back(pts[i] - 0.5 * kLaneWidth * right_of(t));
      right.push_back(pts[i] + 0.5 * kLaneWidth * right_of(t));
    }
    std::vector<V2> ring = right;
    ring.insert(ring.end(), left.rbegin(), left.rend());
    add_polygon(std::move(ring));
  }

  struct PieceLanes {
    std::vector<int> fwd, bwd;  // index 0 = rightmost in its direction
  };

  // A road piece from p0 (direction t0) to p3 (direction t3), n lanes each way: its lane strips
  // become polygons sharing their bounds exactly, its lanes join the graph (network_roads.cpp).
  PieceLanes add_piece(const V2& p0, const V2& t0, const V2& p3, const V2& t3, int n, double ctrl0, double ctrl3,
                       double limit);
  // A connector from the end of lane a to the start of lane b, or between two points and
  // directions (network_roads.cpp).
  int connector(int a, int b, LaneKind kind, double spacing = 0.5);
  int connector_points(const V2& p0, const V2& d0, const V2& p3, const V2& d1, LaneKind kind, double spacing);
};

// The grid before it becomes roads: jittered nodes and the edges between grid neighbours.
struct Grid {
  int columns = 0, rows = 0;
  int art_row = 0, art_col = 0;  // the arterials: two lanes each way
  std::vector<Node> nodes;
  std::vector<Edge> edges;

  int id(int x, int y) const { return y * columns + x; }
  bool interior(int n) const {
    const Node& v = nodes[static_cast<std::size_t>(n)];
    return v.gx > 0 && v.gx < columns - 1 && v.gy > 0 && v.gy < rows - 1;
  }
};

// The grid (network_grid.cpp), in the order build_network calls them.
void check_grid_options(const TownOptions& o);
Grid make_grid(const TownOptions& o, Rng& rng);
void add_road_arms(Grid& g);
std::vector<char> choose_stubs(const Grid& g, Rng& rng);
void add_stub_arms(Grid& g, const std::vector<char>& stub);
void sort_arms_and_type_nodes(std::vector<Node>& nodes);
void choose_roundabouts(std::vector<Node>& nodes, Rng& rng);
void size_node(Node& v, Rng& rng);

// The roads (network_roads.cpp).
void add_ports(Builder& b, std::vector<Node>& nodes);
void build_roads(Builder& b, const Grid& g, TownStats& st);
void build_border_stubs(Builder& b, const std::vector<Node>& nodes, TownStats& st);

// The nodes (network_nodes.cpp).
void build_nodes(Builder& b, const std::vector<Node>& nodes, TownStats& st);

}  // namespace catf::dataset::town
