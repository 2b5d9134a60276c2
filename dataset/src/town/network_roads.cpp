// The town's roads: a port where each arm leaves its node, a road piece between the ports of the
// two nodes of each edge, and the border stubs where traffic enters and leaves; the pieces and
// the connectors the nodes join them with (Builder, network_parts.h).
#include <algorithm>
#include <cmath>

#include "network_parts.h"

namespace catf::dataset::town {

// A road piece from p0 (direction t0) to p3 (direction t3), n lanes each way: its lane strips
// become polygons sharing their bounds exactly, its lanes join the graph.
Builder::PieceLanes Builder::add_piece(const V2& p0, const V2& t0, const V2& p3, const V2& t3, int n, double ctrl0,
                                       double ctrl3, double limit) {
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
int Builder::connector(int a, int b, LaneKind kind, double spacing) {
  const Lane& la = net.lanes[static_cast<std::size_t>(a)];
  const Lane& lb = net.lanes[static_cast<std::size_t>(b)];
  const V2 p0 = la.pts.back(), d0 = (la.pts.back() - la.pts[la.pts.size() - 2]).normalized();
  const V2 p3 = lb.pts.front(), d1 = (lb.pts[1] - lb.pts.front()).normalized();
  return connector_points(p0, d0, p3, d1, kind, spacing);
}
int Builder::connector_points(const V2& p0, const V2& d0, const V2& p3, const V2& d1, LaneKind kind, double spacing) {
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

namespace {

double road_speed_limit(int lanes) { return lanes > 1 ? 16.7 : 13.9; }

}  // namespace

// One port per arm, where the node ends and its road begins.
void add_ports(Builder& b, std::vector<Node>& nodes) {
  for (std::size_t n = 0; n < nodes.size(); ++n)
    for (Arm& a : nodes[n].arms) {
      a.port = static_cast<int>(b.ports.size());
      b.ports.push_back(Port{static_cast<int>(n), nodes[n].c + nodes[n].d * a.u, a.u, a.lanes, {}, {}});
    }
}

namespace {

int port_of(const std::vector<Node>& nodes, int node, int edge) {
  for (const Arm& a : nodes[static_cast<std::size_t>(node)].arms)
    if (a.edge == edge) return a.port;
  return -1;
}

}  // namespace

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

}  // namespace catf::dataset::town
