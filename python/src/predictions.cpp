#include "predictions.h"

#include <numeric>

namespace catf::python {

feasibility::PredictionsView ArrayPredictions::view() const {
  return {meta, {as_points(trajectories), agents * hypotheses * steps}, "numpy predictions"};
}

ArrayPredictions array_predictions(const py::handle& trajectories, const py::handle& confidences, bool ids) {
  ArrayPredictions p;
  p.trajectories = as_doubles(trajectories, "trajectories");
  p.confidences = as_doubles(confidences, "confidences");
  check_shape(p.trajectories, "trajectories", {-1, -1, -1, 2}, "(N, K, T, 2)");
  p.agents = static_cast<std::size_t>(p.trajectories.shape(0));
  p.hypotheses = static_cast<std::size_t>(p.trajectories.shape(1));
  p.steps = static_cast<std::size_t>(p.trajectories.shape(2));
  if (p.hypotheses == 0 || p.steps == 0)
    throw py::value_error("trajectories must have at least one hypothesis (K) and one step (T), got shape " +
                          shape_text(p.trajectories));
  check_shape(p.confidences, "confidences", {p.trajectories.shape(0), p.trajectories.shape(1)},
              ("(N, K) = (" + std::to_string(p.agents) + ", " + std::to_string(p.hypotheses) + ")").c_str());
  require_finite(p.trajectories, "trajectories");
  require_finite(p.confidences, "confidences");
  const double* c = p.confidences.data();
  for (std::size_t i = 0; i < p.agents * p.hypotheses; ++i)
    if (c[i] < 0.0)
      throw py::value_error("confidences[" + std::to_string(i / p.hypotheses) + ", " +
                            std::to_string(i % p.hypotheses) + "] is negative");
  {
    py::gil_scoped_release release;
    p.meta.resize(p.agents);
    std::vector<int> modes(p.hypotheses);
    std::iota(modes.begin(), modes.end(), 0);
    for (std::size_t a = 0; a < p.agents; ++a) {
      feasibility::AgentPrediction& m = p.meta[a];
      m.steps = p.steps;
      m.offset = a * p.hypotheses * p.steps;
      m.modes = modes;
      m.confidences.assign(c + a * p.hypotheses, c + (a + 1) * p.hypotheses);
      if (ids) m.agent_id = std::to_string(a);
    }
  }
  return p;
}

feasibility::Unmapped unmapped_policy(const std::string& name) {
  if (name != "count" && name != "exclude")
    throw py::value_error("unmapped must be 'count' or 'exclude', got '" + name + "'");
  return feasibility::parse_unmapped(name);
}

}  // namespace catf::python

namespace catf::python {
namespace {

// A predictions file as arrays: every agent must have the same K and T (a numpy array is square).
py::dict read_predictions_file(const std::string& path, bool renormalize) {
  feasibility::ReadOptions options;
  options.renormalize = renormalize;
  options.absolute = true;  // l5kit's wide CSV: absolute coordinates (offsets need their positions)
  feasibility::Predictions p;
  {
    py::gil_scoped_release release;
    p = feasibility::read_predictions(path, options);
  }
  const std::size_t n = p.agents.size(), k = n ? p.agents[0].hypotheses() : 0, t = n ? p.agents[0].steps : 0;
  for (const feasibility::AgentPrediction& a : p.agents)
    if (a.hypotheses() != k || a.steps != t)
      throw py::value_error(path + ": agents have different numbers of hypotheses or steps (" + a.scene_id + " " +
                            a.agent_id + ": " + std::to_string(a.hypotheses()) + " x " + std::to_string(a.steps) +
                            ", the first " + std::to_string(k) + " x " + std::to_string(t) + "): not one array");
  py::array_t<double> traj({n, k, t, std::size_t{2}}), conf({n, k});
  double* w = traj.mutable_data();
  for (const map::Point& q : p.waypoints) *w++ = q.x, *w++ = q.y;
  double* c = conf.mutable_data();
  py::list scenes, agents;
  for (const feasibility::AgentPrediction& a : p.agents) {
    for (double v : a.confidences) *c++ = v;
    scenes.append(a.scene_id), agents.append(a.agent_id);
  }
  py::dict d;
  d["trajectories"] = traj;
  d["confidences"] = conf;
  d["scene_id"] = scenes;
  d["agent_id"] = agents;
  d["format"] = feasibility::format_name(p.format);
  d["ranked_only"] = p.ranked_only;
  return d;
}

}  // namespace

void bind_predictions(py::module_& m) {
  m.def("read_predictions", &read_predictions_file, py::arg("path"), py::kw_only(), py::arg("renormalize") = false,
        R"(read_predictions(path, *, renormalize=False) -> dict

A predictions file in any format catf reads (the long CSV, l5kit's wide CSV with absolute
coordinates, an INTERACTION benchmark submission), as arrays for offroad_rate, filter and
metrics: "trajectories" (N, K, T, 2) float64 map-frame metres, "confidences" (N, K), "scene_id"
and "agent_id" (lists of N), "format" ("long", "l5kit", "interpret") and "ranked_only" (True for
a submission: its confidences are rank confidences, docs/cli.md). Every agent must have the same
K and T (ValueError otherwise). Errors in the file raise catf.Error naming file and line.)");
}

}  // namespace catf::python
