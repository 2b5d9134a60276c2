// catf.filter: the hypothesis filter (catf::feasibility::filter_agent, as `catf filter` runs it)
// on predictions held in numpy; new confidences aligned with the input, and the new order.
#include <algorithm>
#include <cmath>
#include <optional>

#include <pybind11/stl.h>

#include "bindings.h"
#include "catf/feasibility/filter.h"
#include "guards.h"
#include "named_tuple.h"
#include "predictions.h"

namespace catf::python {

namespace {

py::dict report_dict(const feasibility::FilterReport& r) {
  py::dict d;  // the counts of catf filter --json
  d["agents"] = r.agents;
  d["hypotheses_in"] = r.hypotheses_in;
  d["hypotheses_out"] = r.hypotheses_out;
  d["infeasible_hypotheses"] = r.infeasible_hypotheses;
  d["agents_all_infeasible"] = r.agents_all_infeasible;
  d["agents_reordered"] = r.agents_reordered;
  return d;
}

// The filter's waypoint flags as catf filter finds them without --tracks: the map test, then the
// waypoints within `tolerance` of the road and those that snapping moves counted as on it (the
// moved points into `moved`, which may be null).
std::vector<std::uint8_t> filter_flags(const map::GridIndex& index, const feasibility::PredictionsView& view,
                                       unsigned threads, double tolerance, double snap, map::Point* moved) {
  feasibility::CheckOptions check;
  check.threads = threads;
  std::vector<std::uint8_t> flags = feasibility::check_waypoints(index, view, check);
  feasibility::FilterContext context;
  context.maps = {&index};
  feasibility::clear_near_road(context, view, tolerance, flags);
  feasibility::snap_to_road(context, view, snap, flags, moved);
  return flags;
}

// The trajectories with the waypoints near the road moved onto it, as the filter moves them.
py::array_t<double> snap_to_road(const map::GridIndex& index, const py::object& trajectories,
                                 const py::object& confidences, double snap, unsigned threads, double tolerance) {
  checked_metres("snap", snap);
  checked_metres("tolerance", tolerance);
  const ArrayPredictions p = array_predictions(trajectories, confidences);
  py::array_t<double> out({static_cast<py::ssize_t>(p.agents), static_cast<py::ssize_t>(p.hypotheses),
                           static_cast<py::ssize_t>(p.steps), py::ssize_t{2}});
  auto* points = reinterpret_cast<map::Point*>(out.mutable_data());
  {
    py::gil_scoped_release release;
    const feasibility::PredictionsView view = p.view();
    std::copy(view.waypoints.begin(), view.waypoints.end(), points);
    filter_flags(index, view, threads, tolerance, snap, points);
  }
  return out;
}

py::object filter(const map::GridIndex& index, const py::object& trajectories, const py::object& confidences,
                  double lam, bool hard, std::optional<std::size_t> keep, unsigned threads, double tolerance,
                  double protect_first, double snap) {
  feasibility::FilterOptions options;
  if (!std::isfinite(lam) || lam < 0.0) throw py::value_error("lam must be a finite number >= 0");
  checked_metres("tolerance", tolerance);
  if (!std::isfinite(protect_first) || protect_first < 0.0) throw py::value_error("protect_first must be a finite number >= 0");
  checked_metres("snap", snap);
  options.lambda = lam;
  options.snap = snap;
  options.tolerance = tolerance;
  options.protect_first = protect_first;
  options.hard = hard;
  if (keep && *keep < 1) throw py::value_error("keep must be a positive integer or None");
  options.keep = keep.value_or(0);
  const ArrayPredictions p = array_predictions(trajectories, confidences);
  const auto n = static_cast<py::ssize_t>(p.agents), K = static_cast<py::ssize_t>(p.hypotheses);
  py::array_t<double> new_conf({n, K});
  py::array_t<std::int64_t> order({n, K});
  feasibility::FilterReport report;
  double* c = new_conf.mutable_data();
  std::int64_t* o = order.mutable_data();
  {
    py::gil_scoped_release release;
    // Where snapping moves the waypoints, catf.snap_to_road says.
    const std::vector<std::uint8_t> flags = filter_flags(index, p.view(), threads, tolerance, snap, nullptr);
    std::fill(c, c + n * K, 0.0);
    std::fill(o, o + n * K, -1);
    feasibility::AgentFilter kept;
    for (std::size_t a = 0; a < p.agents; ++a) {
      const feasibility::AgentPrediction& agent = p.meta[a];
      feasibility::filter_agent(agent, flags.data() + agent.offset, options, kept, report);
      for (std::size_t i = 0; i < kept.order.size(); ++i) {
        c[a * p.hypotheses + kept.order[i]] = kept.confidences[i];
        o[a * p.hypotheses + i] = static_cast<std::int64_t>(kept.order[i]);
      }
    }
    report.agents = p.agents;
  }
  return make_named_tuple("catf._catf", "Filtered", new_conf, order, report_dict(report));
}

}  // namespace

void bind_filter(py::module_& m) {
  add_named_tuple(m, "Filtered", {"confidences", "order", "report"},
                  "catf.filter's result: new confidences (N, K) aligned with the input hypotheses, the kept "
                  "hypotheses' order (N, K) padded with -1, and the report of counts.");
  m.def("filter", &filter, py::arg("index"), py::arg("trajectories"), py::arg("confidences"), py::arg("lam") = 10.0,
        py::arg("hard") = false, py::arg("keep") = py::none(), py::kw_only(), py::arg("threads") = 1,
        py::arg("tolerance") = 0.0, py::arg("protect_first") = 0.8, py::arg("snap") = 3.0,
        R"(filter(index, trajectories, confidences, lam=10.0, hard=False, keep=None, *, threads=1, tolerance=0.0, protect_first=0.8, snap=3.0) -> Filtered

Reweights each agent's hypotheses by how much of each leaves the road, as `catf filter` does
(without --tracks): c'_k proportional to c_k * exp(-lam * f_k), f_k the fraction of hypothesis
k's waypoints that are not drivable and not within `tolerance` metres of the road; hard=True drops the hypotheses with any such waypoint (unless all of the
agent's have one); keep=n keeps the n most confident after reweighting; the most confident
hypothesis keeps its place while less than `protect_first` of its waypoints are off (--protect-first). The kept confidences sum
to 1 per agent. The waypoints off the road within `snap` metres of it, of the agents whose most
confident hypothesis starts on the road, count as on it (--snap; 0: none): `catf filter` writes
them moved onto the road, and catf.snap_to_road gives them so.

trajectories: (N, K, T, 2) map-frame metres; confidences: (N, K), finite and >= 0 (see
offroad_rate). threads: for the map queries (0: every core); the GIL is released.

Returns the named tuple Filtered(confidences, order, report): confidences (N, K) float64, the new
confidence of each input hypothesis (0 for those dropped), so trajectories stay as they are;
order (N, K) int64, each agent's kept hypotheses most confident first (indices into K), padded
with -1; report, the counts of `catf filter --json` (agents, hypotheses_in, hypotheses_out,
infeasible_hypotheses, agents_all_infeasible, agents_reordered).)");
  m.def("snap_to_road", &snap_to_road, py::arg("index"), py::arg("trajectories"), py::arg("confidences"),
        py::arg("snap") = 3.0, py::kw_only(), py::arg("threads") = 1, py::arg("tolerance") = 0.0,
        R"(snap_to_road(index, trajectories, confidences, snap=3.0, *, threads=1, tolerance=0.0) -> ndarray

The trajectories (a new (N, K, T, 2) array) with each waypoint that is off the road but within
`snap` metres of it moved to the nearest drivable point, for the agents whose most confident
hypothesis starts on the road (a car parked off the map stays): the waypoints catf.filter and
`catf filter --snap` judge and `catf filter` writes. confidences (N, K) say which is most confident.
tolerance: as catf.filter's, the waypoints within it of the road stay where they are.)");
}

}  // namespace catf::python
