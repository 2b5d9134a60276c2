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
