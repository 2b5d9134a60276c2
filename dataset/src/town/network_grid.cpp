// The town's grid: jittered nodes, the edges between grid neighbours (some removed, some bowed),
// the arms of each node (its roads and border stubs), the node types and sizes. Every random draw
// of the network happens here, in the order build_network calls these (network_parts.h).
#include <algorithm>
#include <cmath>

#include "catf/dataset/error.h"
#include "network_parts.h"

namespace catf::dataset::town {
namespace {

// Whether every node reaches every other over the edges left.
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

void check_grid_options(const TownOptions& o) {
  if (o.columns < 2 || o.rows < 2 || o.columns > 20 || o.rows > 20) throw DataError("town: columns and rows must be 2..20");
  if (!(o.block >= 100.0 && o.block <= 1000.0)) throw DataError("town: block must be 100..1000 m");
}

namespace {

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

}  // namespace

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

namespace {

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

}  // namespace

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

namespace {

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

}  // namespace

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

}  // namespace catf::dataset::town
