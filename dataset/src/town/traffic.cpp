// Traffic in the synthetic town: vehicles on the lane graph with a kinematic bicycle model
// steered onto the lane centre (plus a slowly wandering lateral offset), IDM car following
// (leaders on the route and vehicles merging into it), speeds limited by the road and by the
// curvature ahead, junctions taken one approach at a time in order of arrival (all-way stops
// need a full stop first), roundabout entries yielding to the ring, turn choices at random.
#include <algorithm>
#include <cmath>

#include "catf/dataset/error.h"
#include "catf/dataset/transform.h"
#include "town_internal.h"

namespace catf::dataset::town {
namespace {

struct Vehicle {
  bool alive = true;
  bool truck = false;
  double x = 0, y = 0, th = 0, v = 0;
  std::vector<int> route;  // route[0]: the lane it is on
  double s = 0;            // along route[0]
  double len = 4.5, wid = 1.8, wheelbase = 2.7;
  double vdes = 1.0, amax = 1.5, bcomf = 2.0, headway = 1.4, s0 = 2.0, alat = 2.2;
  double e_noise = 0.0;
  int granted_lane = -1;
  double request_time = -1.0;
  int request_conn = -1;   // the junction connector it waits to enter
  double stopped_time = 0.0;
  int holding_conn = -1;   // the connector it was granted, until it has left it
  int target_exit = -1;
  double still_time = 0.0;
  // recorded
  int first_frame = -1;
  std::vector<AgentState> states;
};

struct Sim {
  const Network& net;
  const TownOptions& o;
  Rng& rng;
  TownStats& st;
  std::vector<Vehicle> veh;
  std::vector<std::vector<int>> occ;  // lane -> vehicles on it
  double time = 0.0;
  bool recording = false;

  const Lane& lane(int i) const { return net.lanes[static_cast<std::size_t>(i)]; }

  int choose_next(Vehicle& v, int l) {
    const Lane& L = lane(l);
    if (L.next.size() == 1) return L.next[0];
    if (L.kind == LaneKind::RingArc) {
      for (int n : L.next)
        if (lane(n).kind == LaneKind::Exit && lane(n).exit_port == v.target_exit) return n;
      for (int n : L.next)
        if (lane(n).kind == LaneKind::RingArc) return n;
    }
    double total = 0.0;
    for (double w : L.weight) total += w;
    double pick = rng.uniform() * total;
    for (std::size_t k = 0; k < L.next.size(); ++k) {
      pick -= L.weight[k];
      if (pick <= 0.0) return L.next[k];
    }
    return L.next.back();
  }

  void extend_route(Vehicle& v) {
    double ahead = lane(v.route[0]).length - v.s;
    for (std::size_t i = 1; i < v.route.size(); ++i) ahead += lane(v.route[i]).length;
    while ((ahead < 160.0 || v.route.size() < 4) && !lane(v.route.back()).sink) {
      const int n = choose_next(v, v.route.back());
      if (lane(n).kind == LaneKind::Entry) {
        const int ports = static_cast<int>(net.roundabouts[static_cast<std::size_t>(lane(n).roundabout)].entry_arc_before.size());
        const int from = lane(n).from_port;
        v.target_exit = (from + 1 + static_cast<int>(rng.below(static_cast<std::uint64_t>(ports - 1)))) % ports;
      }
      v.route.push_back(n);
      ahead += lane(n).length;
      if (v.route.size() > 64) break;
    }
  }

  V2 lane_point(int l, double s, double* heading = nullptr) const {
    const Lane& L = lane(l);
    s = std::clamp(s, 0.0, L.length);
    std::size_t i = static_cast<std::size_t>(std::upper_bound(L.s.begin(), L.s.end(), s) - L.s.begin());
    i = std::clamp<std::size_t>(i, 1, L.pts.size() - 1);
    const double f = L.s[i] > L.s[i - 1] ? (s - L.s[i - 1]) / (L.s[i] - L.s[i - 1]) : 0.0;
    const V2 d = L.pts[i] - L.pts[i - 1];
    if (heading) *heading = std::atan2(d.y(), d.x());
    return L.pts[i - 1] + f * d;
  }

  bool clear_around(int l, double s, double margin) const {
    for (int k : occ[static_cast<std::size_t>(l)])
      if (std::fabs(veh[static_cast<std::size_t>(k)].s - s) < margin) return false;
    // Also anything nearby in the plane (other lanes of the same road, junction areas).
    const V2 p = lane_point(l, s);
    for (const Vehicle& w : veh)
      if (w.alive && (V2(w.x, w.y) - p).norm() < 0.5 * margin) return false;
    return true;
  }

  void spawn(int l, double s, double speed_fraction) {
    Vehicle v;
    v.truck = rng.chance(0.08);
    if (v.truck) {
      v.len = rng.uniform(7.5, 10.0), v.wid = 2.5, v.amax = rng.uniform(0.7, 1.1), v.vdes = rng.uniform(0.8, 0.95);
      v.headway = rng.uniform(1.6, 2.2), v.alat = rng.uniform(1.5, 2.0);
    } else {
      v.len = rng.uniform(4.2, 5.0), v.wid = rng.uniform(1.75, 1.95), v.amax = rng.uniform(1.2, 2.0);
      v.vdes = rng.uniform(0.85, 1.1), v.headway = rng.uniform(1.1, 1.8), v.alat = rng.uniform(1.8, 2.6);
    }
    v.wheelbase = 0.6 * v.len;
    v.route = {l};
    v.s = s;
    const V2 p = lane_point(l, s, &v.th);
    v.x = p.x(), v.y = p.y();
    v.v = speed_fraction * v.vdes * lane(l).speed_limit;
    extend_route(v);
    veh.push_back(std::move(v));
  }

  int alive_count() const {
    int n = 0;
    for (const Vehicle& v : veh) n += v.alive;
    return n;
  }

  void rebuild_occupancy() {
    for (auto& o_ : occ) o_.clear();
    for (std::size_t i = 0; i < veh.size(); ++i)
      if (veh[i].alive) occ[static_cast<std::size_t>(veh[i].route[0])].push_back(static_cast<int>(i));
  }

  bool conflict(int a, int b) const {
    if (a == b) return false;
    const std::vector<int>& c = lane(a).conflicts;
    return std::find(c.begin(), c.end(), b) != c.end();
  }

  // Junction permission for vehicle i to leave lane route[k] into the connector route[k+1]: no
  // vehicle holds a conflicting connector, none asked earlier for one, and there is room after it.
  bool junction_ok(std::size_t i, std::size_t k, double dist_end) {
    Vehicle& v = veh[i];
    const Lane& in = lane(v.route[k]);
    if (k + 2 >= v.route.size()) return false;
    const int want = v.route[k + 1];
    if (in.end_control == Control::StopJunction) {
      if (!(v.v < 0.3 && dist_end - 0.5 * v.len < 3.0)) return false;
      if (v.request_time < 0) v.request_time = time;
      v.request_conn = want;
      if (v.stopped_time < 1.0) return false;
    } else {
      if (v.request_time < 0) v.request_time = time;
      v.request_conn = want;
    }
    for (std::size_t j = 0; j < veh.size(); ++j) {
      if (j == i || !veh[j].alive) continue;
      const Vehicle& w = veh[j];
      if (w.holding_conn >= 0 && conflict(want, w.holding_conn)) return false;
      if (w.request_conn >= 0 && conflict(want, w.request_conn) &&
          (w.request_time < v.request_time || (w.request_time == v.request_time && j < i)))
        return false;
    }
    // Do not block the box: the lane after the connector needs room.
    for (int j : occ[static_cast<std::size_t>(v.route[k + 2])])
      if (veh[static_cast<std::size_t>(j)].s < v.len + 4.0) return false;
    return true;
  }

  // Does vehicle w's route pass through lane l within its next few lanes?
  bool heads_into(const Vehicle& w, int l) const {
    const std::size_t n = std::min<std::size_t>(5, w.route.size());
    return std::find(w.route.begin(), w.route.begin() + static_cast<std::ptrdiff_t>(n), l) != w.route.begin() + static_cast<std::ptrdiff_t>(n);
  }

  // Roundabout entry: every vehicle upstream on the ring (or entering it upstream) that will pass
  // the merge point must reach it at least 2.5 s after this vehicle would (at its present speed,
  // 2.5 m/s at least); the other lane's entry of the same arm must be free.
  bool yield_ok(std::size_t i, std::size_t k, double dist_end) {
    Vehicle& v = veh[i];
    if (k + 1 >= v.route.size()) return false;
    const Lane& entry = lane(v.route[k + 1]);
    const int after = entry.next[0];
    const Roundabout& rb = net.roundabouts[static_cast<std::size_t>(entry.roundabout)];
    const double t_me = (std::max(dist_end, 0.0) + entry.length) / std::max(v.v, 2.5);
    // Walk the ring backwards from the merge point, with the entries that feed it.
    std::vector<std::pair<int, double>> todo = {{rb.entry_arc_before[static_cast<std::size_t>(entry.from_port)], 0.0}};
    for (std::size_t q = 0; q < todo.size() && q < 32; ++q) {
      const auto [l, offset] = todo[q];  // offset: from the end of l to the merge point
      for (int j : occ[static_cast<std::size_t>(l)]) {
        const Vehicle& w = veh[static_cast<std::size_t>(j)];
        if (!heads_into(w, after)) continue;  // it leaves the ring before our merge point
        const double d = lane(l).length - w.s + offset;
        if (d < 12.0 || d / std::max(w.v, 3.0) < t_me + 2.5) return false;
      }
      if (lane(l).kind == LaneKind::Entry) {
        // Vehicles granted into this upstream entry but still on its approach.
        const int approach = lane(l).prev[0];
        for (int j : occ[static_cast<std::size_t>(approach)]) {
          const Vehicle& w = veh[static_cast<std::size_t>(j)];
          if (w.granted_lane != approach || !heads_into(w, after)) continue;
          const double d = lane(approach).length - w.s + lane(l).length + offset;
          if (d < 12.0 || d / std::max(w.v, 3.0) < t_me + 2.5) return false;
        }
        continue;
      }
      const double next_offset = offset + lane(l).length;
      if (next_offset > 80.0) continue;
      for (int p : lane(l).prev)
        if (lane(p).kind == LaneKind::RingArc || lane(p).kind == LaneKind::Entry) todo.emplace_back(p, next_offset);
    }
    // The other lane's entry of the same arm: nobody on it, nobody granted into it.
    for (int p : lane(after).prev) {
      if (p == v.route[k + 1] || lane(p).kind != LaneKind::Entry) continue;
      if (!occ[static_cast<std::size_t>(p)].empty()) return false;
      for (std::size_t j = 0; j < veh.size(); ++j)
        if (j != i && veh[j].alive && veh[j].granted_lane >= 0 && veh[j].granted_lane == lane(p).prev[0]) return false;
    }
    // The first metres after the merge point must be free.
    for (int j : occ[static_cast<std::size_t>(after)])
      if (veh[static_cast<std::size_t>(j)].s < v.len + 3.0) return false;
    return true;
  }

  double accel(std::size_t i) {
    Vehicle& v = veh[i];
    // Speed wanted: the road's limit and the curvature ahead, each reachable with comfortable braking.
    double v0 = v.vdes * lane(v.route[0]).speed_limit;
    {
      double dist = -v.s;
      for (std::size_t k = 0; k < v.route.size() && dist < 70.0; ++k) {
        const Lane& L = lane(v.route[k]);
        if (k > 0) v0 = std::min(v0, std::sqrt(std::pow(v.vdes * L.speed_limit, 2) + 2.0 * v.bcomf * std::max(0.0, dist)));
        for (std::size_t p = 0; p < L.pts.size(); p += 2) {
          const double d = dist + L.s[p];
          if (d < -1.0 || d > 70.0) continue;
          const double vc = std::sqrt(v.alat / std::max(std::fabs(L.kappa[p]), 1e-4));
          v0 = std::min(v0, std::sqrt(vc * vc + 2.0 * v.bcomf * std::max(0.0, d)));
        }
        dist += L.length;
      }
    }
    v0 = std::max(v0, 0.5);
    // The nearest obstacle ahead: a leader on the route, a vehicle merging into it, a stop line.
    double gap = 1e9, v_lead = 0.0;
    double start = -v.s;  // distance from the vehicle to the start of route[k]
    for (std::size_t k = 0; k < v.route.size() && start < 90.0; ++k) {
      const int l = v.route[k];
      const Lane& L = lane(l);
      for (int j : occ[static_cast<std::size_t>(l)]) {
        if (static_cast<std::size_t>(j) == i) continue;
        const Vehicle& w = veh[static_cast<std::size_t>(j)];
        if (k == 0 && (w.s < v.s || (w.s == v.s && static_cast<std::size_t>(j) > i))) continue;
        const double g = start + w.s - 0.5 * (v.len + w.len);
        if (g < gap) gap = g, v_lead = w.v;
      }
      if (k > 0)
        for (int p : L.prev) {
          if (p == v.route[k - 1]) continue;
          for (int j : occ[static_cast<std::size_t>(p)]) {
            const Vehicle& w = veh[static_cast<std::size_t>(j)];
            const double r = lane(p).length - w.s;  // its distance to the merge point
            if (r > 40.0 || r > start || (r == start && static_cast<std::size_t>(j) > i)) continue;
            if (w.route.size() < 2 || w.route[1] != l) continue;  // it is not heading into our lane
            const double g = start - r - 0.5 * (v.len + w.len);
            if (g < gap) gap = g, v_lead = w.v * 0.5;
          }
        }
      const double dist_end = start + L.length;
      if (L.end_control != Control::None && v.granted_lane != l && dist_end < 80.0) {
        bool ok = false;
        const double ask = std::max(14.0, v.v * v.v / (2.0 * v.bcomf) + 8.0);
        if (dist_end < ask) ok = L.end_control == Control::Yield ? yield_ok(i, k, dist_end) : junction_ok(i, k, dist_end);
        if (ok) {
          v.granted_lane = l;
          if (L.end_control != Control::Yield) {
            v.holding_conn = v.route[k + 1];
            if (recording && L.end_control == Control::StopJunction) ++st.stop_sign_stops;
          }
          v.request_time = -1.0, v.request_conn = -1;
        } else {
          const double g = dist_end - 0.5 * v.len - 1.0;
          if (g < gap) gap = std::max(g, 0.01), v_lead = 0.0;
          break;
        }
      }
      start += L.length;
    }
    const double sstar = v.s0 + std::max(0.0, v.v * v.headway + v.v * (v.v - v_lead) / (2.0 * std::sqrt(v.amax * v.bcomf)));
    double a = v.amax * (1.0 - std::pow(v.v / v0, 4.0));
    if (gap < 1e8) a -= v.amax * std::pow(sstar / std::max(gap, 0.05), 2.0);
    a += 0.05 * rng.normal();
    return std::clamp(a, -7.0, v.amax);
  }

  // Projects the vehicle on its lane near s; returns lateral offset (left positive), tangent, curvature.
  void project(Vehicle& v, double& lateral, double& tangent, double& curvature) {
    for (int pass = 0; pass < 3; ++pass) {
      const Lane& L = lane(v.route[0]);
      std::size_t i0 = static_cast<std::size_t>(std::upper_bound(L.s.begin(), L.s.end(), v.s) - L.s.begin());
      i0 = std::clamp<std::size_t>(i0, 1, L.pts.size() - 1) - 1;
      const std::size_t lo = i0 > 4 ? i0 - 4 : 0, hi = std::min(L.pts.size() - 2, i0 + 8);
      double best = 1e18, best_s = v.s, best_lat = 0.0, best_t = 0.0, best_k = 0.0;
      const V2 p(v.x, v.y);
      for (std::size_t j = lo; j <= hi; ++j) {
        const V2 a = L.pts[j], d = L.pts[j + 1] - L.pts[j];
        const double len2 = d.squaredNorm();
        double f = len2 > 0 ? (p - a).dot(d) / len2 : 0.0;
        const bool last = j + 1 == L.pts.size() - 1;
        f = std::clamp(f, 0.0, last ? 1e9 : 1.0);  // may run past the end of the last segment
        const V2 q = a + f * d;
        const double dist = (p - q).squaredNorm();
        if (dist < best) {
          best = dist;
          best_s = L.s[j] + f * std::sqrt(len2);
          best_lat = (d.x() * (p - a).y() - d.y() * (p - a).x()) / std::max(std::sqrt(len2), 1e-12);
          best_t = std::atan2(d.y(), d.x());
          best_k = L.kappa[j] + std::clamp(f, 0.0, 1.0) * (L.kappa[j + 1] - L.kappa[j]);
        }
      }
      v.s = std::max(v.s - 0.5, best_s);  // never far backwards
      lateral = best_lat, tangent = best_t, curvature = best_k;
      if (v.s < L.length || L.sink) return;
      // Onto the next lane.
      v.s -= L.length;
      const int left = v.route[0];
      v.route.erase(v.route.begin());
      if (v.route.empty()) {
        v.alive = false;
        return;
      }
      on_enter(v, left, v.route[0]);
      extend_route(v);
    }
  }

  void on_enter(Vehicle& v, int from, int to) {
    if (v.granted_lane == from) v.granted_lane = -1, v.stopped_time = 0.0;
    const Lane& T = lane(to);
    if (from == v.holding_conn) v.holding_conn = -1;
    if (recording) {
      if (T.kind == LaneKind::Connector) (T.turn == 0 ? st.straight : T.turn > 0 ? st.turns_left : st.turns_right)++;
      if (T.kind == LaneKind::Entry) ++st.roundabout_passes;
    }
  }

  void step(double dt) {
    rebuild_occupancy();
    std::vector<double> acc(veh.size(), 0.0);
    for (std::size_t i = 0; i < veh.size(); ++i)
      if (veh[i].alive) acc[i] = accel(i);
    for (std::size_t i = 0; i < veh.size(); ++i) {
      Vehicle& v = veh[i];
      if (!v.alive) continue;
      v.v = std::max(0.0, v.v + acc[i] * dt);
      // Lateral offset: an Ornstein-Uhlenbeck wander, sigma 0.15 m, time constant 4 s.
      v.e_noise += -v.e_noise / 4.0 * dt + 0.15 * std::sqrt(2.0 * dt / 4.0) * rng.normal();
      double lateral = 0, tangent = 0, curvature = 0;
      project(v, lateral, tangent, curvature);
      if (!v.alive) continue;
      const double heading_error = wrap_angle(tangent - v.th);
      double steer = std::atan(v.wheelbase * curvature) + heading_error + std::atan2(1.2 * (v.e_noise - lateral), v.v + 1.0);
      steer = std::clamp(steer, -0.65, 0.65);
      v.th = wrap_angle(v.th + v.v / v.wheelbase * std::tan(steer) * dt);
      v.x += v.v * std::cos(v.th) * dt;
      v.y += v.v * std::sin(v.th) * dt;
      const Lane& L = lane(v.route[0]);
      if (L.end_control == Control::StopJunction && v.v < 0.3 && L.length - v.s - 0.5 * v.len < 3.5) v.stopped_time += dt;
      v.still_time = v.v < 0.05 ? v.still_time + dt : 0.0;
      if ((L.sink && v.s > L.length - 2.0) || v.still_time > 120.0 || std::fabs(lateral) > 3.0) {
        v.alive = false;
        v.holding_conn = -1, v.request_conn = -1;
      }
    }
    time += dt;
  }
};

}  // namespace

void simulate(const Network& net, const TownOptions& o, Rng& rng, Recording& rec, TownStats& st) {
  if (!(o.duration_s > 0 && o.duration_s <= 36000)) throw DataError("town: duration must be in (0, 36000] s");
  if (o.vehicles < 1 || o.vehicles > 5000) throw DataError("town: vehicles must be 1..5000");
  if (!(o.dt >= 0.01 && o.dt <= 1.0)) throw DataError("town: dt must be 0.01..1 s");
  Sim sim{net, o, rng, st, {}, std::vector<std::vector<int>>(net.lanes.size()), 0.0, false};
  // Initial traffic on random road lanes.
  std::vector<int> roads;
  for (std::size_t l = 0; l < net.lanes.size(); ++l)
    if (net.lanes[l].kind == LaneKind::Road && net.lanes[l].length > 20.0) roads.push_back(static_cast<int>(l));
  for (int n = 0, tries = 0; n < o.vehicles && tries < 50 * o.vehicles; ++tries) {
    const int l = roads[static_cast<std::size_t>(rng.below(roads.size()))];
    const double s = rng.uniform(5.0, net.lanes[static_cast<std::size_t>(l)].length - 5.0);
    sim.rebuild_occupancy();
    if (!sim.clear_around(l, s, 30.0)) continue;
    sim.spawn(l, s, 0.6);
    ++n;
  }
  const int substeps = 2;
  const double h = o.dt / substeps;
  const long warm = std::lround(o.warmup_s / o.dt), frames = std::lround(o.duration_s / o.dt);
  const double rate = 0.25;  // arrivals per second per entry while below the target
  for (long f = -warm; f < frames; ++f) {
    sim.recording = f >= 0;
    for (int k = 0; k < substeps; ++k) {
      if (sim.alive_count() < o.vehicles) {
        sim.rebuild_occupancy();
        for (int l : net.sources)
          if (rng.chance(rate * h) && sim.clear_around(l, 0.0, 35.0)) sim.spawn(l, 1.0, 0.8);
      }
      sim.step(h);
    }
    if (f < 0) continue;
    for (Vehicle& v : sim.veh) {
      if (!v.alive) continue;
      if (v.first_frame < 0) v.first_frame = static_cast<int>(f);
      AgentState s;
      s.x = v.x, s.y = v.y, s.heading = v.th;
      s.vx = v.v * std::cos(v.th), s.vy = v.v * std::sin(v.th);
      s.length = v.len, s.width = v.wid;
      s.type = v.truck ? 1 : 0;
      v.states.push_back(s);
    }
  }
  rec.format = "interaction";
  rec.dt = o.dt;
  rec.first_frame_id = 1;
  rec.frame_count = frames;
  rec.type_names = {"car", "truck"};
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < sim.veh.size(); ++i)
    if (!sim.veh[i].states.empty()) order.push_back(i);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return sim.veh[a].first_frame < sim.veh[b].first_frame; });
  for (std::size_t n = 0; n < order.size(); ++n) {
    Vehicle& v = sim.veh[order[n]];
    Track t;
    t.id = std::to_string(n + 1);
    t.first_frame = v.first_frame;
    t.states = std::move(v.states);
    t.present.assign(t.states.size(), 1);
    t.type = v.truck ? 1 : 0;
    st.trucks += v.truck;
    rec.tracks.push_back(std::move(t));
  }
  st.vehicles = rec.tracks.size();
  st.frames = static_cast<std::size_t>(frames);
}

}  // namespace catf::dataset::town
