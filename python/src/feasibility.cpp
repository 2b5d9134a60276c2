// catf.feasibility: the road, kinematic and collision checks of predictions held in numpy, the
// keys of `catf feasibility --json` from the same library calls.
#include <pybind11/stl.h>

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "bindings.h"
#include "catf/common/json.h"
#include "catf/dataset/feasibility_inputs.h"
#include "catf/feasibility/report.h"
#include "predictions.h"
#include "tracks.h"

namespace catf::python {

namespace {

// limits: {"car": {"max_lateral": 9.0, ...}, "truck": {...}} over the defaults.
void apply_limits(const py::dict& limits, feasibility::FeasibilityOptions& o) {
  for (const auto& item : limits) {
    const std::string name = py::str(item.first);
    feasibility::VehicleClass c;
    try {
      c = feasibility::parse_vehicle_class(name);
    } catch (const feasibility::FeasibilityError& e) {
      throw py::value_error(std::string("limits: ") + e.what());
    }
    for (const auto& kv : item.second.cast<py::dict>()) {
      const std::string text = std::string(py::str(kv.first)) + "=" + std::string(py::str(kv.second));
      try {
        feasibility::set_limit(o.limits[static_cast<std::size_t>(c)], text);
      } catch (const feasibility::FeasibilityError& e) {
        throw py::value_error(std::string("limits['") + name + "']: " + e.what());
      }
    }
  }
}

py::dict feasibility_of(const map::GridIndex& index, const py::object& trajectories, const py::object& confidences,
                        const py::object& tracks, const std::optional<std::vector<std::string>>& agent_ids,
                        const std::optional<std::vector<std::string>>& scene_ids, std::optional<std::int64_t> frame,
                        const py::dict& limits, double stationary_for, double queue_lateral,
                        const std::string& unmapped) {
  ArrayPredictions p = array_predictions(trajectories, confidences);
  for (const auto* ids : {&agent_ids, &scene_ids})
    if (*ids && (*ids)->size() != p.agents)
      throw py::value_error((ids == &agent_ids ? "agent_ids" : "scene_ids") + std::string(" must have N = ") +
                            std::to_string(p.agents) + " entries, got " + std::to_string((*ids)->size()));
  for (std::size_t a = 0; a < p.agents; ++a) {
    if (agent_ids) p.meta[a].agent_id = (*agent_ids)[a];
    if (scene_ids) p.meta[a].scene_id = (*scene_ids)[a];
  }
  feasibility::FeasibilityOptions options;
  options.road.unmapped = unmapped_policy(unmapped);
  apply_limits(limits, options);
  dataset::ObstacleOptions obstacles;
  obstacles.stationary_for = stationary_for;
  obstacles.queue_lateral = queue_lateral;
  if (!(stationary_for >= 0.0)) throw py::value_error("stationary_for must be >= 0");
  if (!(queue_lateral >= 0.0) || !std::isfinite(queue_lateral))
    throw py::value_error("queue_lateral must be a finite number >= 0");
  const Tracks* t = tracks.is_none() ? nullptr : &tracks.cast<const Tracks&>();
  if (t && !agent_ids) throw py::value_error("tracks= needs agent_ids= (the track id of each agent)");
  feasibility::FeasibilityReport r;
  {
    py::gil_scoped_release release;
    const feasibility::PredictionsView view = p.view();
    dataset::FeasibilityInputs in;
    in.agents.resize(p.agents);
    if (t) in = dataset::feasibility_inputs(view, t->recordings, frame, &index, obstacles);
    const std::vector<std::uint8_t> waypoints = feasibility::check_waypoints(index, view, options.road);
    const std::vector<std::uint8_t> hypotheses = feasibility::check_hypotheses(view, waypoints, in.agents, in.scenes, options);
    r = feasibility::feasibility_report(view, waypoints, hypotheses, {1, 3, 6}, options.road.unmapped);
    r.agents_with_track = in.agents_with_track;
    r.stationary_agents = in.stationary_agents;
  }
  json::Writer text;
  text.begin_object();
  feasibility::feasibility_json(text, r);
  return py::module_::import("json").attr("loads")(text.end_object().take());
}

}  // namespace

void bind_feasibility(py::module_& m) {
  m.def("feasibility", &feasibility_of, py::arg("index"), py::arg("trajectories"), py::arg("confidences"),
        py::kw_only(), py::arg("tracks") = py::none(), py::arg("agent_ids") = py::none(),
        py::arg("scene_ids") = py::none(), py::arg("frame") = py::none(), py::arg("limits") = py::dict(),
        py::arg("stationary_for") = 10.0, py::arg("queue_lateral") = 1.5, py::arg("unmapped") = "count",
        R"(feasibility(index, trajectories, confidences, *, tracks=None, agent_ids=None, scene_ids=None, frame=None, limits={}, stationary_for=10.0, queue_lateral=1.5, unmapped="count") -> dict

The road, kinematic and collision checks of `catf feasibility --json`, with its keys: agents,
hypotheses, waypoints, the waypoint counts, and for K = 1, 3, 6 offroad_rate_K (eq. 12),
offroad_hypothesis_rate_K, kinematic_rate_K and collision_rate_K (the fraction of each agent's K
most confident hypotheses that break a kinematic limit or hit a stationary agent).

trajectories (N, K, T, 2) and confidences (N, K) as for offroad_rate. tracks: a catf.Tracks of
the recording, with agent_ids (N track ids) and scene_ids (N scene ids: a scene's id with
frame=, the file's frame number of t, or "RECORDING@FRAME" as catf eval --pred-out writes);
without tracks only the road is checked. A Forecast's agent_ids, scene_ids and frame_ids[0]
fit. limits: {"car": {"max_lateral": 9.0}, ...} over the defaults (docs/feasibility.md).
stationary_for: seconds an agent must have stood still to be an obstacle (off the road: always).
queue_lateral: an agent stopped at t skips the obstacles on the road within this many metres of
its axis, its queue's cars (0: off).)");
}

}  // namespace catf::python
