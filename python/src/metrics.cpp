// catf.metrics: minADE_K, minFDE_K, l5kit's NLL and (with an index) r_o,K of predictions held in
// numpy against ground truth, with the keys of `catf metrics --json`.
#include <cmath>
#include <optional>

#include <pybind11/stl.h>

#include "bindings.h"
#include "catf/common/json.h"
#include "catf/feasibility/plausibility.h"
#include "catf/feasibility/metrics.h"
#include "predictions.h"

namespace catf::python {

namespace {

// The CLI reads confidences that sum to 1 (within 1e-6) and so does l5kit's NLL.
void require_normalised(const ArrayPredictions& p) {
  for (std::size_t a = 0; a < p.agents; ++a) {
    double sum = 0.0;
    for (double c : p.meta[a].confidences) sum += c;
    if (std::abs(sum - 1.0) > 1e-6)
      throw py::value_error("confidences[" + std::to_string(a) + "] sum to " + std::to_string(sum) +
                            ", not 1: divide by confidences.sum(axis=1, keepdims=True)");
  }
}

struct ArrayTruth {
  Doubles truth;
  Flags avail;
  std::vector<std::uint8_t> all_available;  // when no avail is given
  std::vector<feasibility::AgentTruth> meta;
  bool given = false;

  feasibility::GroundTruthView view() const {
    const std::uint8_t* a = given ? avail.data() : all_available.data();
    const std::size_t n = static_cast<std::size_t>(truth.size() / 2);
    return {meta, {as_points(truth), n}, {a, n}, given, "numpy ground truth"};
  }
};

ArrayTruth array_truth(const ArrayPredictions& p, const py::handle& truth, const py::handle& avail) {
  ArrayTruth t;
  t.truth = as_doubles(truth, "truth");
  const auto n = static_cast<py::ssize_t>(p.agents), steps = static_cast<py::ssize_t>(p.steps);
  const std::string shape = "(N, T, 2) = (" + std::to_string(n) + ", " + std::to_string(steps) + ", 2)";
  check_shape(t.truth, "truth", {n, steps, 2}, shape.c_str());
  require_finite(t.truth, "truth");
  t.given = !avail.is_none();
  if (t.given) {
    t.avail = as_flags(avail, "avail");
    check_shape(t.avail, "avail", {n, steps},
                ("(N, T) = (" + std::to_string(n) + ", " + std::to_string(steps) + ")").c_str());
  } else {
    t.all_available.assign(p.agents * p.steps, 1);
  }
  t.meta.resize(p.agents);
  for (std::size_t a = 0; a < p.agents; ++a) {
    t.meta[a].agent_id = p.meta[a].agent_id;
    t.meta[a].steps = p.steps;
    t.meta[a].offset = a * p.steps;
  }
  return t;
}

feasibility::Evaluation evaluate(const map::GridIndex* index, const ArrayPredictions& p, const ArrayTruth& t,
                                 const std::vector<std::size_t>& ks, const feasibility::CheckOptions& options) {
  if (index) return feasibility::evaluate(*index, p.view(), t.view(), ks, options);
  // Without a map: the same evaluation with no waypoint flagged (its off-road numbers are not
  // reported).
  const feasibility::PredictionsView pv = p.view();
  return feasibility::evaluate(std::vector<std::uint8_t>(pv.waypoints.size(), 0), pv, t.view(), ks, options.unmapped);
}

// catf metrics --json's keys, but for the file names (map, pred, truth): catf eval's names for
// the metrics (feasibility::evaluation_json), without the off-road ones when there is no map.
py::dict metrics_dict(const feasibility::Evaluation& e, bool offroad, bool avail) {
  py::dict d;
  d["agents"] = e.agents;
  d["hypotheses"] = e.hypotheses;
  json::Writer text;
  text.begin_object();
  feasibility::evaluation_json(text, e, e.agents);
  const py::dict metrics = py::module_::import("json").attr("loads")(text.end_object().take());
  for (const auto& kv : metrics) {
    const std::string key = py::str(kv.first);
    if (!offroad && (key.rfind("offroad_", 0) == 0 || key.rfind("outside_map", 0) == 0)) continue;
    d[kv.first] = kv.second;
  }
  if (offroad)
    for (const feasibility::MetricsAtK& m : e.at_k) {
      d[py::str("offroad_waypoints_" + std::to_string(m.displacement.k))] = m.offroad.offroad_waypoints;
      d[py::str("waypoints_" + std::to_string(m.displacement.k))] = m.offroad.waypoints;
    }
  d["avail"] = avail;
  return d;
}

py::dict metrics(const py::object& trajectories, const py::object& confidences, const py::object& truth,
                 const py::object& avail, const map::GridIndex* index, const std::vector<std::size_t>& ks,
                 const std::string& unmapped, unsigned threads) {
  for (std::size_t k : ks)
    if (k < 1) throw py::value_error("ks must be positive integers");
  feasibility::CheckOptions options;
  options.unmapped = unmapped_policy(unmapped);
  options.threads = threads;
  const ArrayPredictions p = array_predictions(trajectories, confidences, /*ids=*/true);
  require_normalised(p);
  const ArrayTruth t = array_truth(p, truth, avail);
  feasibility::Evaluation e;
  {
    py::gil_scoped_release release;
    e = evaluate(index, p, t, ks, options);
  }
  py::dict d = metrics_dict(e, index != nullptr, t.given);
  if (index) {
    // catf metrics's kinematic and collision rates need each agent's state at t from --tracks,
    // which arrays do not carry: None, as the command says without --tracks (catf.feasibility
    // computes them).
    for (const char* k : {"1", "3", "6"}) {
      d[py::str(std::string("kinematic_rate_") + k)] = py::none();
      d[py::str(std::string("collision_rate_") + k)] = py::none();
    }
  }
  if (index) {  // the ground truth against the map, as catf metrics checks it
    const feasibility::Plausibility plausible = feasibility::plausibility(*index, feasibility::truth_positions(t.view()));
    d["positions_outside_map"] = plausible.outside_rate();
    d["positions_not_drivable"] = plausible.not_drivable_rate();
    const std::string warning = feasibility::plausibility_warning(plausible, "the ground truth", "this index", "positions");
    if (!warning.empty() && PyErr_WarnEx(PyExc_UserWarning, warning.c_str() + 9, 1) < 0) throw py::error_already_set();
  }
  return d;
}

}  // namespace

void bind_metrics(py::module_& m) {
  m.def(
      "metrics", &metrics, py::arg("trajectories"), py::arg("confidences"), py::arg("truth"),
      py::arg("avail") = py::none(), py::kw_only(), py::arg("index") = nullptr,
      py::arg("ks") = std::vector<std::size_t>{1, 3, 6}, py::arg("unmapped") = "count", py::arg("threads") = 1,
      R"(metrics(trajectories, confidences, truth, avail=None, *, index=None, ks=(1, 3, 6), unmapped="count", threads=1) -> dict

The metrics of `catf metrics`: for each K in ks, minADE_K and minFDE_K (Li & Yu eqs. 10-11: the
smallest average / final displacement over the K most confident hypotheses, averaged over
agents) and, given an index, r_o,K; and l5kit's negative multi-modal log-likelihood over all
hypotheses, averaged over agents (nll).

trajectories: (N, K, T, 2); confidences: (N, K), each agent's summing to 1 (within 1e-6);
truth: (N, T, 2), finite; avail: (N, T) bool or 0/1, or None (every step available). With
avail, l5kit's conventions: an unavailable step's error is 0 and still counts in ADE's mean,
FDE is taken at the last available step, the NLL sums the available steps only. index: a
catf.GridIndex for the off-road rates (unmapped and threads as in offroad_rate).

Returns a dict with the keys of `catf metrics --json` (catf eval's names) but the file names
(map, pred, truth): agents, hypotheses, samples (= agents), minADE_K, minFDE_K, offroad_rate_K,
outside_map_rate_K, outside_map_rate, nll, offroad_waypoints_K, waypoints_K, avail (whether
avail was given), positions_outside_map and positions_not_drivable (the ground truth's
positions against the map: a UserWarning past 5 %, as catf metrics warns), and
kinematic_rate_K and collision_rate_K (K = 1, 3, 6) as None: they need each agent's state at t,
which catf metrics takes from --tracks and catf.feasibility from its tracks. Without an index
the off-road, outside-map, position, kinematic and collision keys are absent.)");
}

}  // namespace catf::python
