// The synthetic town's road network: a jittered grid of nodes joined by straight or bowed roads
// (one or two lanes per direction), whose nodes become 4-way or T junctions, roundabouts or
// curves, with border roads where traffic enters and leaves. Produces the drivable polygons and
// the lane graph the traffic drives on.
#include <algorithm>
#include <cmath>
#include <numeric>

#include "catf/dataset/error.h"
#include "town_internal.h"

namespace catf::dataset::town {
namespace {

V2 rot(const V2& v, double a) {
  const double c = std::cos(a), s = std::sin(a);
  return V2(c * v.x() - s * v.y(), s * v.x() + c * v.y());
}
V2 right_of(const V2& u) { return V2(u.y(), -u.x()); }
double cross(const V2& a, const V2& b) { return a.x() * b.y() - a.y() * b.x(); }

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
  // become polygons sharing their bounds exactly, its lanes join the graph.
  PieceLanes add_piece(const V2& p0, const V2& t0, const V2& p3, const V2& t3, int n, double ctrl0, double ctrl3,
                       double limit) {
    const V2 c1 = p0 + ctrl0 * t0, c2 = p3 - ctrl3 * t3;
    // Dense table of arc length, then points evenly spaced about 1 m apart.
    constexpr int kDense = 512;
    std::vector<double> arc(kDense + 1, 0.0);
    const auto at = [&](double t) {
      const double u = 1.0 - t;
      return V2(u * u * u * p0 + 3 * u * u * t * c1 + 3 * u * t * t * c2 + t * t * t * p3);
    };
    const auto deriv = [&](double t) {
      const double u = 1.0 - t;
      return V2(3 * u * u * (c1 - p0) + 6 * u * t * (c2 - c1) + 3 * t * t * (p3 - c2));
    };
    for (int i = 1; i <= kDense; ++i) arc[i] = arc[i - 1] + (at(double(i) / kDense) - at(double(i - 1) / kDense)).norm();
    const double length = arc.back();
    const int segs = std::max(2, static_cast<int>(std::ceil(length / 1.0)));
    std::vector<V2> mid(static_cast<std::size_t>(segs) + 1), tan(static_cast<std::size_t>(segs) + 1);
    for (int i = 0; i <= segs; ++i) {
      const double target = length * i / segs;
      const int j = std::min<int>(kDense - 1, static_cast<int>(std::upper_bound(arc.begin(), arc.end(), target) - arc.begin()) - 1);
      const double f = arc[j + 1] > arc[j] ? (target - arc[j]) / (arc[j + 1] - arc[j]) : 0.0;
      const double t = (j + std::clamp(f, 0.0, 1.0)) / kDense;
      mid[static_cast<std::size_t>(i)] = at(t);
      tan[static_cast<std::size_t>(i)] = deriv(t).normalized();
    }
    mid.front() = p0, tan.front() = t0, mid.back() = p3, tan.back() = t3;
    std::vector<std::vector<V2>> bound(static_cast<std::size_t>(2 * n + 1));
    for (int m = -n; m <= n; ++m)
      for (std::size_t i = 0; i < mid.size(); ++i)
        bound[static_cast<std::size_t>(m + n)].push_back(mid[i] + (m * kLaneWidth) * right_of(tan[i]));
    for (int m = 0; m < 2 * n; ++m) {
      std::vector<V2> ring = bound[static_cast<std::size_t>(m)];
      ring.insert(ring.end(), bound[static_cast<std::size_t>(m) + 1].rbegin(), bound[static_cast<std::size_t>(m) + 1].rend());
      add_polygon(std::move(ring));
    }
    PieceLanes out;
    for (int k = 0; k < n; ++k) {
      const double o = (n - k - 0.5) * kLaneWidth;
      Lane f, b;
      f.speed_limit = b.speed_limit = limit;
      f.two_lane = b.two_lane = n > 1;
      for (std::size_t i = 0; i < mid.size(); ++i) f.pts.push_back(mid[i] + o * right_of(tan[i]));
      for (std::size_t i = mid.size(); i-- > 0;) b.pts.push_back(mid[i] - o * right_of(tan[i]));
      out.fwd.push_back(add_lane(std::move(f)));
      out.bwd.push_back(add_lane(std::move(b)));
    }
    return out;
  }

  // A connector from the end of lane a to the start of lane b: a cubic whose control points sit
  // 0.55 of the way to where the two lanes' lines meet (a near-circular arc).
  int connector(int a, int b, LaneKind kind, double spacing = 0.5) {
    const Lane& la = net.lanes[static_cast<std::size_t>(a)];
    const Lane& lb = net.lanes[static_cast<std::size_t>(b)];
    const V2 p0 = la.pts.back(), d0 = (la.pts.back() - la.pts[la.pts.size() - 2]).normalized();
    const V2 p3 = lb.pts.front(), d1 = (lb.pts[1] - lb.pts.front()).normalized();
    return connector_points(p0, d0, p3, d1, kind, spacing);
  }
  int connector_points(const V2& p0, const V2& d0, const V2& p3, const V2& d1, LaneKind kind, double spacing) {
    const double dist = (p3 - p0).norm();
    double k0 = dist / 3.0, k1 = dist / 3.0;
    const double den = cross(d0, d1);
    if (std::fabs(den) > 0.2) {  // p0 + a d0 = p3 - b d1
      const V2 r = p3 - p0;
      const double a = cross(r, d1) / den, b = cross(d0, r) / den;
      if (a > 0 && b > 0) k0 = 0.55 * a, k1 = 0.55 * b;
    }
    Lane l;
    l.kind = kind;
    l.pts = bezier(p0, p0 + k0 * d0, p3 - k1 * d1, p3, spacing);
    return add_lane(std::move(l));
  }
};

std::vector<V2> convex_hull(std::vector<V2> p) {
  std::sort(p.begin(), p.end(), [](const V2& a, const V2& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  std::vector<V2> h(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(h[k - 1] - h[k - 2], p[i] - h[k - 2]) <= 0) --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i-- > 0;) {
    while (k >= t && cross(h[k - 1] - h[k - 2], p[i] - h[k - 2]) <= 0) --k;
    h[k++] = p[i];
  }
  h.resize(k - 1);
  return h;
}

std::vector<V2> circle(const V2& c, double r, int n, bool ccw) {
  std::vector<V2> out;
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * M_PI * i / n * (ccw ? 1.0 : -1.0);
    out.emplace_back(c.x() + r * std::cos(a), c.y() + r * std::sin(a));
  }
  return out;
}

bool connected(const std::vector<Node>& nodes, const std::vector<Edge>& edges) {
  std::vector<std::vector<int>> adj(nodes.size());
  for (const Edge& e : edges)
    if (!e.removed) adj[static_cast<std::size_t>(e.a)].push_back(e.b), adj[static_cast<std::size_t>(e.b)].push_back(e.a);
  std::vector<char> seen(nodes.size(), 0);
  std::vector<int> stack = {0};
  seen[0] = 1;
  std::size_t count = 1;
  while (!stack.empty()) {
    const int v = stack.back();
    stack.pop_back();
    for (int w : adj[static_cast<std::size_t>(v)])
      if (!seen[static_cast<std::size_t>(w)]) seen[static_cast<std::size_t>(w)] = 1, ++count, stack.push_back(w);
  }
  return count == nodes.size();
}

}  // namespace

std::vector<V2> bezier(const V2& p0, const V2& p1, const V2& p2, const V2& p3, double spacing) {
  constexpr int kDense = 256;
  std::vector<V2> dense;
  std::vector<double> arc = {0.0};
  for (int i = 0; i <= kDense; ++i) {
    const double t = double(i) / kDense, u = 1.0 - t;
    dense.emplace_back(u * u * u * p0 + 3 * u * u * t * p1 + 3 * u * t * t * p2 + t * t * t * p3);
    if (i > 0) arc.push_back(arc.back() + (dense[static_cast<std::size_t>(i)] - dense[static_cast<std::size_t>(i) - 1]).norm());
  }
  const int segs = std::max(2, static_cast<int>(std::ceil(arc.back() / spacing)));
  std::vector<V2> out;
  std::size_t j = 0;
  for (int i = 0; i <= segs; ++i) {
    const double target = arc.back() * i / segs;
    while (j + 2 < arc.size() && arc[j + 1] < target) ++j;
    const double f = arc[j + 1] > arc[j] ? std::clamp((target - arc[j]) / (arc[j + 1] - arc[j]), 0.0, 1.0) : 0.0;
    out.push_back(dense[j] + f * (dense[j + 1] - dense[j]));
  }
  out.front() = p0;
  out.back() = p3;
  return out;
}

void finish_lane(Lane& lane) {
  const std::size_t n = lane.pts.size();
  lane.s.assign(n, 0.0);
  for (std::size_t i = 1; i < n; ++i) lane.s[i] = lane.s[i - 1] + (lane.pts[i] - lane.pts[i - 1]).norm();
  lane.length = lane.s.back();
  lane.kappa.assign(n, 0.0);
  for (std::size_t i = 1; i + 1 < n; ++i) {
    const V2 a = lane.pts[i - 1], b = lane.pts[i], c = lane.pts[i + 1];
    const double den = (b - a).norm() * (c - b).norm() * (c - a).norm();
    lane.kappa[i] = den > 1e-12 ? 2.0 * cross(b - a, c - b) / den : 0.0;
  }
  if (n >= 3) lane.kappa[0] = lane.kappa[1], lane.kappa[n - 1] = lane.kappa[n - 2];
}

namespace {

// ---- the grid: nodes, edges, arms, node types and sizes (every random draw happens here) ------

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

void check_grid_options(const TownOptions& o) {
  if (o.columns < 2 || o.rows < 2 || o.columns > 20 || o.rows > 20) throw DataError("town: columns and rows must be 2..20");
  if (!(o.block >= 100.0 && o.block <= 1000.0)) throw DataError("town: block must be 100..1000 m");
}

// Nodes a block apart, each moved up to a tenth of a block along each axis.
void place_nodes(Grid& g, double block, Rng& rng) {
  for (int y = 0; y < g.rows; ++y)
    for (int x = 0; x < g.columns; ++x) {
      Node n;
      n.gx = x, n.gy = y;
      // One expression as before: the order of its two draws is the compiler's, and the town depends on it.
      n.c = V2(x * block + rng.uniform(-0.1, 0.1) * block, y * block + rng.uniform(-0.1, 0.1) * block);
      g.nodes.push_back(n);
    }
}

void add_grid_edges(Grid& g) {
  for (int y = 0; y < g.rows; ++y)
    for (int x = 0; x < g.columns; ++x) {
      if (x + 1 < g.columns) g.edges.push_back(Edge{g.id(x, y), g.id(x + 1, y), y == g.art_row ? 2 : 1, 0.0, false});
      if (y + 1 < g.rows) g.edges.push_back(Edge{g.id(x, y), g.id(x, y + 1), x == g.art_col ? 2 : 1, 0.0, false});
    }
}

// Remove some one-lane edges between interior nodes (4-way -> T), keeping every degree >= 3.
void remove_some_edges(Grid& g, Rng& rng) {
  std::vector<int> degree(g.nodes.size(), 0);
  for (const Edge& e : g.edges) ++degree[static_cast<std::size_t>(e.a)], ++degree[static_cast<std::size_t>(e.b)];
  for (Edge& e : g.edges) {
    if (e.lanes > 1 || !g.interior(e.a) || !g.interior(e.b)) continue;
    if (degree[static_cast<std::size_t>(e.a)] < 4 || degree[static_cast<std::size_t>(e.b)] < 4 || !rng.chance(0.3)) continue;
    e.removed = true;
    if (!connected(g.nodes, g.edges)) {
      e.removed = false;
      continue;
    }
    --degree[static_cast<std::size_t>(e.a)], --degree[static_cast<std::size_t>(e.b)];
  }
}

// Some one-lane roads bow out to one side.
void bow_some_edges(Grid& g, Rng& rng) {
  for (Edge& e : g.edges)
    if (!e.removed && e.lanes == 1 && rng.chance(0.35)) e.bow = (rng.chance(0.5) ? 1.0 : -1.0) * rng.uniform(0.17, 0.33);
}

Grid make_grid(const TownOptions& o, Rng& rng) {
  Grid g;
  g.columns = o.columns, g.rows = o.rows;
  // An arterial runs through the middle, never along the border: on a border row its corner
  // would join a two-lane road to a one-lane one in a curve. Grids 2 wide have none that way.
  g.art_row = o.rows >= 3 ? o.rows / 2 : -1, g.art_col = o.columns >= 3 ? o.columns / 2 : -1;
  place_nodes(g, o.block, rng);
  add_grid_edges(g);
  remove_some_edges(g, rng);
  bow_some_edges(g, rng);
  return g;
}

// Arms: roads to neighbours (here), and border stubs out of the town on some border non-corner
// nodes (add_stub_arms).
void add_road_arms(Grid& g) {
  for (std::size_t k = 0; k < g.edges.size(); ++k) {
    const Edge& e = g.edges[k];
    if (e.removed) continue;
    Node& a = g.nodes[static_cast<std::size_t>(e.a)];
    Node& b = g.nodes[static_cast<std::size_t>(e.b)];
    const V2 ab = (b.c - a.c).normalized();
    // A bow turns both ends the same way relative to the road, so the road bulges to one side.
    a.arms.push_back(Arm{rot(ab, e.bow), e.lanes, static_cast<int>(k), -1, 0.0});
    b.arms.push_back(Arm{rot(V2(-ab), -e.bow), e.lanes, static_cast<int>(k), -1, 0.0});
  }
}

std::vector<int> stub_candidates(const Grid& g) {
  std::vector<int> candidates;
  for (std::size_t n = 0; n < g.nodes.size(); ++n) {
    const Node& v = g.nodes[n];
    const bool border = v.gx == 0 || v.gx == g.columns - 1 || v.gy == 0 || v.gy == g.rows - 1;
    const bool corner = (v.gx == 0 || v.gx == g.columns - 1) && (v.gy == 0 || v.gy == g.rows - 1);
    if (border && !corner) candidates.push_back(static_cast<int>(n));
  }
  return candidates;
}

// Per node: 1 where a border stub leaves it.
std::vector<char> choose_stubs(const Grid& g, Rng& rng) {
  const std::vector<int> candidates = stub_candidates(g);
  std::vector<char> stub(g.nodes.size(), 0);
  int stubs = 0;
  for (int n : candidates)
    if (rng.chance(0.5)) stub[static_cast<std::size_t>(n)] = 1, ++stubs;
  // At least two ways in and out, and at least one border T junction left.
  for (std::size_t i = 0; stubs < 2 && i < candidates.size(); ++i)
    if (!stub[static_cast<std::size_t>(candidates[i])]) stub[static_cast<std::size_t>(candidates[i])] = 1, ++stubs;
  if (stubs == static_cast<int>(candidates.size()) && stubs > 2) stub[static_cast<std::size_t>(candidates.back())] = 0, --stubs;
  return stub;
}

void add_stub_arms(Grid& g, const std::vector<char>& stub) {
  for (std::size_t n = 0; n < g.nodes.size(); ++n) {
    if (!stub[n]) continue;
    Node& v = g.nodes[n];
    const V2 out = v.gx == 0 ? V2(-1, 0) : v.gx == g.columns - 1 ? V2(1, 0) : v.gy == 0 ? V2(0, -1) : V2(0, 1);
    const int lanes = (out.y() == 0 && v.gy == g.art_row) || (out.x() == 0 && v.gx == g.art_col) ? 2 : 1;
    v.arms.push_back(Arm{out, lanes, -1, -1, 0.0});
  }
}

// Arms counter-clockwise; the number of arms makes a node a curve, a T or a 4-way.
void sort_arms_and_type_nodes(std::vector<Node>& nodes) {
  for (Node& v : nodes) {
    for (Arm& a : v.arms) a.angle = std::atan2(a.u.y(), a.u.x());
    std::sort(v.arms.begin(), v.arms.end(), [](const Arm& a, const Arm& b) { return a.angle < b.angle; });
    v.type = v.arms.size() == 2 ? NodeType::Curve : v.arms.size() == 3 ? NodeType::T : NodeType::Four;
  }
}

// Whether v may become a roundabout: the last 4-way and the last T stay, and no two roundabouts
// are grid neighbours.
bool may_become_roundabout(const std::vector<Node>& nodes, const Node& v) {
  int fours = 0, ts = 0;
  for (const Node& w : nodes) fours += w.type == NodeType::Four, ts += w.type == NodeType::T;
  if ((v.type == NodeType::Four && fours <= 1) || (v.type == NodeType::T && ts <= 1)) return false;
  bool near = false;
  for (const Node& w : nodes)
    if (w.type == NodeType::Roundabout && std::abs(w.gx - v.gx) + std::abs(w.gy - v.gy) <= 1) near = true;
  return !near;
}

// Roundabouts on some 3- and 4-arm nodes, not next to each other; keep a 4-way and a T.
void choose_roundabouts(std::vector<Node>& nodes, Rng& rng) {
  std::vector<int> candidates;
  for (std::size_t n = 0; n < nodes.size(); ++n)
    if (nodes[n].arms.size() >= 3) candidates.push_back(static_cast<int>(n));
  for (std::size_t i = candidates.size(); i > 1; --i) std::swap(candidates[i - 1], candidates[rng.below(i)]);
  const int want = std::max(1, static_cast<int>(std::lround(0.2 * static_cast<double>(candidates.size()))));
  int made = 0;
  for (int n : candidates) {
    if (made >= want) break;
    Node& v = nodes[static_cast<std::size_t>(n)];
    if (!may_become_roundabout(nodes, v)) continue;
    v.type = NodeType::Roundabout;
    ++made;
  }
}

// The distance from a node's centre to its ports, from its type and its arms; a roundabout draws
// its island's radius and a junction its stop sign.
void size_node(Node& v, Rng& rng) {
  double min_gap = 2.0 * M_PI;
  int max_lanes = 1;
  for (std::size_t i = 0; i < v.arms.size(); ++i) {
    const double next = i + 1 < v.arms.size() ? v.arms[i + 1].angle : v.arms[0].angle + 2.0 * M_PI;
    min_gap = std::min(min_gap, next - v.arms[i].angle);
    max_lanes = std::max(max_lanes, v.arms[i].lanes);
  }
  const double half = max_lanes * kLaneWidth;
  v.min_gap = min_gap;
  switch (v.type) {
    case NodeType::Curve: v.d = 28.0; break;
    case NodeType::Roundabout:
      v.r_island = rng.uniform(7.0, 10.0);
      v.d = v.r_island + 6.0 + 7.0;
      break;
    default:
      // Sharper angles between arms get a roomier junction, so turns stay drivable.
      v.d = half / std::tan(std::min(min_gap, 0.6 * M_PI) / 2.0) + 2.5 + (min_gap < 1.4 ? 3.0 : 0.0);
      v.stop = rng.chance(0.4);
      break;
  }
}

// ---- roads: ports, the roads between nodes, the border stubs --------------------------------

double road_speed_limit(int lanes) { return lanes > 1 ? 16.7 : 13.9; }

// One port per arm, where the node ends and its road begins.
void add_ports(Builder& b, std::vector<Node>& nodes) {
  for (std::size_t n = 0; n < nodes.size(); ++n)
    for (Arm& a : nodes[n].arms) {
      a.port = static_cast<int>(b.ports.size());
      b.ports.push_back(Port{static_cast<int>(n), nodes[n].c + nodes[n].d * a.u, a.u, a.lanes, {}, {}});
    }
}

int port_of(const std::vector<Node>& nodes, int node, int edge) {
  for (const Arm& a : nodes[static_cast<std::size_t>(node)].arms)
    if (a.edge == edge) return a.port;
  return -1;
}

// Roads between nodes.
void build_roads(Builder& b, const Grid& g, TownStats& st) {
  for (std::size_t k = 0; k < g.edges.size(); ++k) {
    const Edge& e = g.edges[k];
    if (e.removed) continue;
    Port& pa = b.ports[static_cast<std::size_t>(port_of(g.nodes, e.a, static_cast<int>(k)))];
    Port& pb = b.ports[static_cast<std::size_t>(port_of(g.nodes, e.b, static_cast<int>(k)))];
    const double len = (pb.e - pa.e).norm();
    const Builder::PieceLanes pl = b.add_piece(pa.e, pa.u, pb.e, -pb.u, e.lanes, len / 3.0, len / 3.0, road_speed_limit(e.lanes));
    pa.out = pl.fwd, pa.in = pl.bwd, pb.in = pl.fwd, pb.out = pl.bwd;
    st.curved_roads += e.bow != 0.0;
    st.two_lane_roads += e.lanes > 1;
  }
}

// Border stubs: their outer ends are where traffic appears and disappears.
void build_border_stubs(Builder& b, const std::vector<Node>& nodes, TownStats& st) {
  const double stub_len = 70.0;
  for (const Node& v : nodes)
    for (const Arm& a : v.arms) {
      if (a.edge >= 0) continue;
      Port& p = b.ports[static_cast<std::size_t>(a.port)];
      const V2 end = p.e + stub_len * p.u;
      const Builder::PieceLanes pl = b.add_piece(p.e, p.u, end, p.u, a.lanes, stub_len / 3.0, stub_len / 3.0, road_speed_limit(a.lanes));
      p.out = pl.fwd, p.in = pl.bwd;
      for (int l : pl.fwd) b.net.lanes[static_cast<std::size_t>(l)].sink = true;
      for (int l : pl.bwd) b.net.lanes[static_cast<std::size_t>(l)].source = true, b.net.sources.push_back(l);
      ++st.border_roads;
    }
}

// ---- nodes: curves, roundabouts, junctions ---------------------------------------------------

// A curve: one piece from road to road, its lanes linked to the roads' lanes one to one.
void build_curve(Builder& b, const Node& v, const std::vector<Port*>& ps) {
  Port& p = *ps[0];
  Port& q = *ps[1];
  if (p.n != q.n) throw DataError("town: a curve joins roads with different lane counts");
  const Builder::PieceLanes pl = b.add_piece(p.e, -p.u, q.e, q.u, p.n, 0.55 * v.d, 0.55 * v.d, 13.9);
  for (int k = 0; k < p.n; ++k) {
    b.link(p.in[static_cast<std::size_t>(k)], pl.fwd[static_cast<std::size_t>(k)], 1.0);
    b.link(pl.fwd[static_cast<std::size_t>(k)], q.out[static_cast<std::size_t>(k)], 1.0);
    b.link(q.in[static_cast<std::size_t>(k)], pl.bwd[static_cast<std::size_t>(k)], 1.0);
    b.link(pl.bwd[static_cast<std::size_t>(k)], p.out[static_cast<std::size_t>(k)], 1.0);
  }
}

// Where a roundabout's arm meets the ring: its exit point before the arm, its entry point after.
struct RingEvent {
  double angle;
  int slot;
  bool entry;
};

// Events on the ring, counter-clockwise: exit of arm i at angle_i - alpha, entry at angle_i + alpha.
std::vector<RingEvent> ring_events(const std::vector<Port*>& ps, double alpha) {
  std::vector<RingEvent> events;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    const double a = std::atan2(ps[i]->u.y(), ps[i]->u.x());
    events.push_back(RingEvent{a - alpha, static_cast<int>(i), false});
    events.push_back(RingEvent{a + alpha, static_cast<int>(i), true});
  }
  return events;
}

// The aprons from the roads' ends to the ring.
void add_aprons(Builder& b, const Node& v, const std::vector<Port*>& ps, double r_c) {
  for (const Port* p : ps) {
    const V2 r = right_of(p->u);
    const double w = p->n * kLaneWidth;
    const V2 inner = v.c + r_c * p->u;
    b.add_polygon({p->e - w * r, p->e + w * r, inner + w * r, inner - w * r});
  }
}

V2 ring_point(const V2& c, double r, double a) { return V2(c.x() + r * std::cos(a), c.y() + r * std::sin(a)); }

// The ring's lanes: one arc from each event to the next.
std::vector<int> add_ring_arcs(Builder& b, const V2& c, double r_c, int r_index, const std::vector<RingEvent>& events) {
  std::vector<int> arcs;
  for (std::size_t e = 0; e < events.size(); ++e) {
    const double a0 = events[e].angle, a1 = events[(e + 1) % events.size()].angle + (e + 1 == events.size() ? 2.0 * M_PI : 0.0);
    Lane arc;
    arc.kind = LaneKind::RingArc;
    arc.roundabout = r_index;
    const int segs = std::max(2, static_cast<int>(std::ceil(r_c * (a1 - a0) / 1.0)));
    for (int s = 0; s <= segs; ++s) arc.pts.push_back(ring_point(c, r_c, a0 + (a1 - a0) * s / segs));
    arcs.push_back(b.add_lane(std::move(arc)));
  }
  return arcs;
}

// Every incoming lane of port p yields, then enters the ring at point, onto arc_out.
void add_ring_entries(Builder& b, const Port& p, int slot, const V2& point, const V2& tangent, int arc_out, int r_index) {
  for (int k = 0; k < p.n; ++k) {
    const int in = p.in[static_cast<std::size_t>(k)];
    Lane& lin = b.net.lanes[static_cast<std::size_t>(in)];
    const V2 p0 = lin.pts.back(), d0 = (lin.pts.back() - lin.pts[lin.pts.size() - 2]).normalized();
    const int entry = b.connector_points(p0, d0, point, tangent, LaneKind::Entry, 0.5);
    Lane& le = b.net.lanes[static_cast<std::size_t>(entry)];
    le.roundabout = r_index;
    le.from_port = slot;
    b.lane_polygon(le.pts);
    b.net.lanes[static_cast<std::size_t>(in)].end_control = Control::Yield;
    b.net.lanes[static_cast<std::size_t>(in)].control_id = r_index;
    b.link(in, entry, 1.0);
    b.link(entry, arc_out, 1.0);
  }
}

// The ring leaves at point into port p's rightmost outgoing lane; the ring goes on too.
void add_ring_exit(Builder& b, const Port& p, int slot, const V2& point, const V2& tangent, int arc_in, int arc_out,
                   int r_index) {
  const int out = p.out[0];
  const Lane& lout = b.net.lanes[static_cast<std::size_t>(out)];
  const int exit = b.connector_points(point, tangent, lout.pts.front(), (lout.pts[1] - lout.pts[0]).normalized(),
                                      LaneKind::Exit, 0.5);
  Lane& lx = b.net.lanes[static_cast<std::size_t>(exit)];
  lx.roundabout = r_index;
  lx.exit_port = slot;
  b.lane_polygon(lx.pts);
  b.link(arc_in, arc_out, 1.0);
  b.link(arc_in, exit, 1.0);
  b.link(exit, out, 1.0);
}

void build_roundabout(Builder& b, int n, const Node& v, const std::vector<Port*>& ps) {
  const int r_index = static_cast<int>(b.net.roundabouts.size());
  Roundabout rb;
  rb.node = n;
  rb.centre = v.c;
  const double r_i = v.r_island, r_o = r_i + 6.0, r_c = r_i + 3.0;
  rb.r_ring = r_c;
  b.add_polygon(circle(v.c, r_o, 72, true), {circle(v.c, r_i, 48, false)});
  // The entry and exit points sit this far either side of each arm (less between close arms).
  const double alpha = std::min(0.49, 0.4 * v.min_gap);
  const std::vector<RingEvent> events = ring_events(ps, alpha);
  add_aprons(b, v, ps, r_c);
  const std::vector<int> arcs = add_ring_arcs(b, v.c, r_c, r_index, events);
  rb.entry_arc_before.assign(ps.size(), -1);
  for (std::size_t e = 0; e < events.size(); ++e) {
    const int arc_in = arcs[(e + events.size() - 1) % events.size()], arc_out = arcs[e];
    const RingEvent& ev = events[e];
    const Port& p = *ps[static_cast<std::size_t>(ev.slot)];
    const V2 point = ring_point(v.c, r_c, ev.angle), tangent(-std::sin(ev.angle), std::cos(ev.angle));
    if (ev.entry) {
      rb.entry_arc_before[static_cast<std::size_t>(ev.slot)] = arc_in;
      b.link(arc_in, arc_out, 1.0);
      add_ring_entries(b, p, ev.slot, point, tangent, arc_out, r_index);
    } else {
      add_ring_exit(b, p, ev.slot, point, tangent, arc_in, arc_out, r_index);
    }
  }
  b.net.roundabouts.push_back(rb);
}

// The corners of the roads' ends, each port's full width.
std::vector<V2> port_corners(const std::vector<Port*>& ps) {
  std::vector<V2> corners;
  for (const Port* p : ps) {
    const V2 r = right_of(p->u);
    corners.push_back(p->e + p->n * kLaneWidth * r);
    corners.push_back(p->e - p->n * kLaneWidth * r);
  }
  return corners;
}

// -1 right, 0 straight, +1 left, from the direction into the junction at `from` to the way out at `to`.
int turn_between(const Port& from, const Port& to) {
  const V2 d_in = -from.u;
  const double ang = std::atan2(cross(d_in, to.u), d_in.dot(to.u));
  return std::fabs(ang) < 0.6 ? 0 : ang > 0 ? 1 : -1;
}

// The lane of `to` that lane k of `from` turns into, or -1: straight on keeps the lane, a right
// turn goes from and to the rightmost lane, a left turn from and to the leftmost.
int turn_target_lane(int turn, int k, const Port& from, const Port& to) {
  int target = -1;
  if (turn == 0 && k < to.n) target = k;
  if (turn == -1 && k == 0) target = 0;
  if (turn == 1 && k == from.n - 1) target = to.n - 1;
  return target;
}

// The junction's area covers every connector with half a lane either side.
void add_lane_corners(const Lane& lane, std::vector<V2>& corners) {
  for (std::size_t q = 0; q < lane.pts.size(); ++q) {
    const V2 t = (lane.pts[std::min(q + 1, lane.pts.size() - 1)] - lane.pts[q > 0 ? q - 1 : 0]).normalized();
    corners.push_back(lane.pts[q] + 0.5 * kLaneWidth * right_of(t));
    corners.push_back(lane.pts[q] - 0.5 * kLaneWidth * right_of(t));
  }
}

// The connectors for every turn of junction j_index, in port and lane order; their area joins corners.
std::vector<int> add_turn_connectors(Builder& b, int j_index, bool stop, const std::vector<Port*>& ps,
                                     std::vector<V2>& corners) {
  std::vector<int> conns;
  for (std::size_t i = 0; i < ps.size(); ++i) {
    const Port& pi = *ps[i];
    for (int k = 0; k < pi.n; ++k) {
      const int in = pi.in[static_cast<std::size_t>(k)];
      b.net.lanes[static_cast<std::size_t>(in)].end_control = stop ? Control::StopJunction : Control::Junction;
      b.net.lanes[static_cast<std::size_t>(in)].control_id = j_index;
      for (std::size_t j = 0; j < ps.size(); ++j) {
        if (j == i) continue;
        const Port& pj = *ps[j];
        const int turn = turn_between(pi, pj);
        const int to = turn_target_lane(turn, k, pi, pj);
        if (to < 0) continue;
        const int c = b.connector(in, pj.out[static_cast<std::size_t>(to)], LaneKind::Connector);
        Lane& lc = b.net.lanes[static_cast<std::size_t>(c)];
        lc.junction = j_index;
        lc.from_port = static_cast<int>(i);
        lc.turn = turn;
        b.link(in, c, turn == 0 ? 2.0 : 1.0);
        b.link(c, pj.out[static_cast<std::size_t>(to)], 1.0);
        conns.push_back(c);
        add_lane_corners(lc, corners);
      }
    }
  }
  return conns;
}

// Connectors from different lanes whose centrelines come within 3 m of each other conflict.
void mark_conflicts(Network& net, const std::vector<int>& conns) {
  for (std::size_t x = 0; x < conns.size(); ++x)
    for (std::size_t y = x + 1; y < conns.size(); ++y) {
      Lane& a = net.lanes[static_cast<std::size_t>(conns[x])];
      Lane& c = net.lanes[static_cast<std::size_t>(conns[y])];
      if (a.prev == c.prev) continue;  // the same lane: following handles it
      bool close = false;
      for (std::size_t p = 0; p < a.pts.size() && !close; ++p)
        for (std::size_t q = 0; q < c.pts.size() && !close; ++q) close = (a.pts[p] - c.pts[q]).squaredNorm() < 9.0;
      if (close) a.conflicts.push_back(conns[y]), c.conflicts.push_back(conns[x]);
    }
}

// A junction: its area is the convex hull of the roads' ends; connectors for each turn.
void build_junction(Builder& b, int n, const Node& v, const std::vector<Port*>& ps) {
  const int j_index = static_cast<int>(b.net.junctions.size());
  b.net.junctions.push_back(Junction{n, v.stop, static_cast<int>(ps.size())});
  std::vector<V2> corners = port_corners(ps);
  const std::vector<int> conns = add_turn_connectors(b, j_index, v.stop, ps, corners);
  b.add_polygon(convex_hull(corners));
  mark_conflicts(b.net, conns);
}

void build_nodes(Builder& b, const std::vector<Node>& nodes, TownStats& st) {
  for (std::size_t n = 0; n < nodes.size(); ++n) {
    const Node& v = nodes[n];
    std::vector<Port*> ps;
    for (const Arm& a : v.arms) ps.push_back(&b.ports[static_cast<std::size_t>(a.port)]);
    if (v.type == NodeType::Curve) {
      build_curve(b, v, ps);
      ++st.curves;
      continue;
    }
    ++st.intersections;
    if (v.type == NodeType::Roundabout) {
      build_roundabout(b, static_cast<int>(n), v, ps);
      ++st.roundabouts;
      continue;
    }
    build_junction(b, static_cast<int>(n), v, ps);
    ps.size() == 3 ? ++st.t_junctions : ++st.four_way;
    st.stop_controlled += v.stop;
  }
}

void check_lanes_and_count(Network& net) {
  TownStats& st = net.stats;
  for (const Lane& l : net.lanes) {
    if (l.next.empty() && !l.sink) throw DataError("town: internal error: a lane leads nowhere");
    st.lane_km += l.length / 1000.0;
  }
  st.lanes = net.lanes.size();
}

}  // namespace

// The grid's phases draw from rng in a fixed order (a town is reproducible from its seed); the
// roads and nodes built from it draw nothing.
Network build_network(const TownOptions& o, Rng& rng) {
  check_grid_options(o);
  Grid g = make_grid(o, rng);
  add_road_arms(g);
  add_stub_arms(g, choose_stubs(g, rng));
  sort_arms_and_type_nodes(g.nodes);
  choose_roundabouts(g.nodes, rng);
  for (Node& v : g.nodes) size_node(v, rng);

  Network net;
  Builder b{net, {}};
  add_ports(b, g.nodes);
  build_roads(b, g, net.stats);
  build_border_stubs(b, g.nodes, net.stats);
  build_nodes(b, g.nodes, net.stats);
  check_lanes_and_count(net);
  return net;
}

}  // namespace catf::dataset::town
