// The synthetic town's road network: a jittered grid of nodes joined by straight or bowed roads
// (one or two lanes per direction), whose nodes become 4-way or T junctions, roundabouts or
// curves, with border roads where traffic enters and leaves. Produces the drivable polygons and
// the lane graph the traffic drives on.
#include <algorithm>
#include <cmath>

#include "catf/dataset/error.h"
#include "network_parts.h"

namespace catf::dataset::town {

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
