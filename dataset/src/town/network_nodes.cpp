// The town's nodes: a curve joins its two roads, a roundabout gets its ring, aprons, entries and
// exits, a junction its area and a connector for each turn (with the conflicts between them).
#include <algorithm>
#include <cmath>

#include "catf/dataset/error.h"
#include "network_parts.h"

namespace catf::dataset::town {
namespace {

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

}  // namespace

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

}  // namespace catf::dataset::town
