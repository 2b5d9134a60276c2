// catf.offroad_rate: r_o,K (Li & Yu eq. 12) of predictions held in numpy, the keys of
// `catf offroad-rate --json` from the same library call.
#include <algorithm>
#include <chrono>

#include "bindings.h"
#include "catf/feasibility/metrics.h"
#include "catf/feasibility/plausibility.h"
#include "predictions.h"

namespace catf::python {

namespace {

double rate(std::size_t part, std::size_t whole) {
  return whole ? static_cast<double>(part) / static_cast<double>(whole) : 0.0;
}

// --per-agent's columns as arrays.
py::dict per_agent(const feasibility::OffroadRate& r) {
  const std::size_t n = r.per_agent.size();
  py::array_t<std::int64_t> hyp(n), way(n), off(n), out(n);
  py::array_t<double> rates(n);
  for (std::size_t a = 0; a < n; ++a) {
    const feasibility::AgentOffroad& pa = r.per_agent[a];
    hyp.mutable_data()[a] = static_cast<std::int64_t>(pa.hypotheses);
    way.mutable_data()[a] = static_cast<std::int64_t>(pa.waypoints);
    off.mutable_data()[a] = static_cast<std::int64_t>(pa.offroad);
    out.mutable_data()[a] = static_cast<std::int64_t>(pa.outside);
    rates.mutable_data()[a] = rate(pa.offroad, pa.waypoints);
  }
  py::dict d;
  d["hypotheses"] = hyp;
  d["waypoints"] = way;
  d["offroad_waypoints"] = off;
  d["offroad_rate"] = rates;
  d["outside_waypoints"] = out;
  return d;
}

// --per-step's columns as arrays (index t is step t + 1).
py::dict per_step(const feasibility::OffroadRate& r) {
  const std::size_t n = r.step_waypoints.size();
  py::array_t<double> rates(n);
  for (std::size_t t = 0; t < n; ++t) rates.mutable_data()[t] = rate(r.step_offroad[t], r.step_waypoints[t]);
  py::dict d;
  d["waypoints"] = to_array(std::vector<std::int64_t>(r.step_waypoints.begin(), r.step_waypoints.end()));
  d["offroad_waypoints"] = to_array(std::vector<std::int64_t>(r.step_offroad.begin(), r.step_offroad.end()));
  d["offroad_rate"] = rates;
  return d;
}

py::dict offroad(const map::GridIndex& index, const py::object& trajectories, const py::object& confidences,
                 std::size_t k, const std::string& unmapped, unsigned threads, bool agents, bool steps) {
  if (k < 1) throw py::value_error("k must be a positive integer");
  feasibility::CheckOptions options;
  options.unmapped = unmapped_policy(unmapped);
  options.threads = threads;
  const ArrayPredictions p = array_predictions(trajectories, confidences);
  feasibility::OffroadRate r;
  double query_ms;
  {
    py::gil_scoped_release release;
    const auto start = std::chrono::steady_clock::now();
    r = feasibility::offroad_rate(index, p.view(), k, options);
    query_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  }
  // The keys of catf offroad-rate --json, in its order, but for those naming files (format, map, pred).
  py::dict d;
  d["offroad_rate"] = r.rate;
  d["offroad_waypoints"] = r.offroad_waypoints;
  d["waypoints"] = r.waypoints;
  d["agents"] = r.agents;
  d["hypotheses"] = r.hypotheses;
  d["k"] = k;
  d["k_used"] = r.k_used;
  d["obstacle_waypoints"] = r.obstacle_waypoints;
  d["outside_map_rate"] = r.outside_map_rate;
  d["outside_waypoints"] = r.outside_waypoints;
  d["unmapped"] = r.unmapped == feasibility::Unmapped::Exclude ? "exclude" : "count";
  d["hypotheses_given"] = p.view().hypothesis_count();
  d["query_ms"] = query_ms;
  // Where the agents are at t against the map, as the CLI checks it; a warning past the thresholds.
  const feasibility::Plausibility plausible = feasibility::plausibility(index, feasibility::positions_at_t(p.view()));
  d["positions_outside_map"] = plausible.outside_rate();
  d["positions_not_drivable"] = plausible.not_drivable_rate();
  const std::string warning = feasibility::plausibility_warning(plausible, "the predictions", "this index", "predicted positions at t");
  if (!warning.empty() && PyErr_WarnEx(PyExc_UserWarning, warning.c_str() + 9, 1) < 0) throw py::error_already_set();
  if (agents) d["per_agent"] = per_agent(r);
  if (steps) d["per_step"] = per_step(r);
  return d;
}

}  // namespace

void bind_offroad(py::module_& m) {
  m.def(
      "offroad_rate", &offroad, py::arg("index"), py::arg("trajectories"), py::arg("confidences"), py::arg("k") = 3,
      py::arg("unmapped") = "count", py::kw_only(), py::arg("threads") = 1, py::arg("per_agent") = false,
      py::arg("per_step") = false,
      R"(offroad_rate(index, trajectories, confidences, k=3, unmapped="count", *, threads=1, per_agent=False, per_step=False) -> dict

The off-road rate r_o,K of Li & Yu's eq. 12, answered exactly by the grid index: over all agents
together, the fraction of the K*T waypoints of each agent's k most confident hypotheses (ties
keep the order given) that are not drivable. The same numbers as `catf offroad-rate --json` on
the same predictions.

trajectories: (N, K, T, 2) map-frame metres, N agents with K hypotheses of T steps (float64
C-contiguous is read in place). confidences: (N, K), finite and >= 0; only their order matters
here. unmapped: "count" (eq. 12 as written: outside the map's extent = not drivable) or
"exclude" (waypoints outside the extent are left out of r_o). threads: agents split over this
many threads (0: every core); the GIL is released.

Returns a dict with the keys of `catf offroad-rate --json` but the file names (format, map,
pred): offroad_rate, offroad_waypoints, waypoints, agents, hypotheses (counted, sum of
min(k, K)), k, obstacle_waypoints (0: no obstacle layer), outside_map_rate, outside_waypoints,
unmapped, hypotheses_given, query_ms. per_agent=True adds "per_agent": arrays hypotheses,
waypoints, offroad_waypoints, offroad_rate, outside_waypoints of length N (--per-agent's
columns); per_step=True adds "per_step": arrays waypoints, offroad_waypoints, offroad_rate of
length T (--per-step's, index t = step t+1).)");
}

}  // namespace catf::python
