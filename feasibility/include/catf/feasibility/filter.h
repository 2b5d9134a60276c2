// The hypothesis filter: reweights each agent's hypotheses by their feasibility.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "catf/feasibility/predictions.h"
#include "catf/feasibility/report.h"
#include "catf/map/grid_index.h"

namespace catf::feasibility {

struct FilterOptions {
  // c'_k proportional to c_k * exp(-lambda * f_k), f_k the fraction of hypothesis k's waypoints
  // that are infeasible (computed in log space, so no underflow to an all-zero agent).
  double lambda = 10.0;
  // With the other checks' flags (report.h's check_hypotheses): log c'_k also loses `kinematic`
  // when hypothesis k breaks a kinematic limit and `collision` when it hits a stationary agent
  // (0: the check is ignored). With `hard`, such a hypothesis counts as infeasible.
  // (docs/feasibility.md, "The filter", says how they were chosen on validation.)
  double kinematic = 3.0, collision = 1.0;
  // filter_with_checks: off-road waypoints within this many metres of the road count as on it.
  double tolerance = 0.0;
  // filter_with_checks: off-road waypoints within this many metres of the road move onto it
  // (snap_to_road; a context without maps moves none) before the hypotheses are judged, unless
  // that puts their hypothesis onto an obstacle of the layer, or makes it break a kinematic limit
  // or hit a standing agent that it did not before, where those checks are weighed. 0: none. The
  // output's waypoints are the moved ones. (docs/feasibility.md, "The filter": chosen on
  // validation.)
  double snap = 3.0;
  // The most confident hypothesis is the predictor's best single guess: it keeps its confidence
  // (and so its place) while less than this fraction of its waypoints count as off the road
  // and no other check flags it; the others are reweighted as usual. 0: judged as the others
  // are; above 1: never demoted for the road. The defaults (0.8, with no tolerance) were chosen
  // on validation (docs/feasibility.md, "The filter").
  double protect_first = 0.8;
  // Drop the hypotheses with an infeasible waypoint, unless all of the agent's have one (then all
  // are kept and only reweighted). If the kept ones all have confidence 0, they share it equally.
  bool hard = false;
  // Keep only the `keep` most confident after reweighting (0: all).
  std::size_t keep = 0;
};

struct FilterReport {
  std::size_t agents = 0;
  std::size_t hypotheses_in = 0, hypotheses_out = 0;
  std::size_t infeasible_hypotheses = 0;  // with at least one infeasible waypoint, before filtering
  std::size_t agents_all_infeasible = 0;  // agents whose every hypothesis has an infeasible waypoint
  std::size_t agents_reordered = 0;       // agents whose most confident hypothesis changed
};

// One agent filtered: the hypotheses kept, most confident first (indices into the agent's
// hypotheses), and their new confidences, summing to 1.
struct AgentFilter {
  std::vector<std::size_t> order;
  std::vector<double> confidences;
  // Scratch, reused when one AgentFilter serves many agents (no allocation per agent).
  std::vector<double> fraction_, logw_, weight_, penalty_;
  std::vector<std::size_t> kept_, rank_;
};

// Filters one agent (see filter_predictions) from its hypotheses' waypoint flags (agent.hypotheses()
// x agent.steps, hypothesis-major), adding to `report` (its agents count is the caller's).
// `hypothesis_flags` (may be null): the agent's hypotheses' HypothesisFlag bits.
void filter_agent(const AgentPrediction& agent, const std::uint8_t* flags, const FilterOptions& options,
                  AgentFilter& out, FilterReport& report, const std::uint8_t* hypothesis_flags = nullptr);

// Per agent: reweight, drop (hard), renormalise, order by the new confidence (stable), keep the
// top `keep`, renormalise again so the confidences sum to 1, and renumber the modes 0..K'-1 in
// that order. `flags` are check_waypoints' for `predictions`. The result keeps the format,
// origins and source of the input, so write_predictions writes the format it read.
// `hypothesis_flags` (may be null): check_hypotheses' flags of the same predictions.
Predictions filter_predictions(const Predictions& predictions, const std::vector<std::uint8_t>& flags,
                               const FilterOptions& options = {}, FilterReport* report = nullptr,
                               const std::vector<std::uint8_t>* hypothesis_flags = nullptr);

// What the filter with every check knows besides the predictions.
struct FilterContext {
  // The map of agent a is maps[agent_map[a]] (agent_map empty: maps[0] for every agent).
  std::vector<const map::GridIndex*> maps;
  std::vector<std::uint16_t> agent_map;
  // Each agent's state at t and own place (empty: none known), from its track
  // (catf/dataset/feasibility_inputs.h) or its features (predictor::agents_at_t), and the
  // stationary agents of each scene.
  std::vector<AgentAtT> agents;
  std::vector<StationaryAgents> scenes;
  FeasibilityOptions checks;
};

// Clears kOffRoad and kOutsideMap from the waypoints within about `tolerance` metres of the road:
// one of 16 points around each (8 directions at tolerance and at half of it) is drivable. A
// map's edges are drawn to within a metre or so, and a vehicle whose centre is that close to the
// road still has wheels on it. Returns how many it cleared.
std::size_t clear_near_road(const FilterContext& context, const PredictionsView& predictions, double tolerance,
                            std::vector<std::uint8_t>& flags);

// Moves each off-road waypoint (kOffRoad, not kObstacle) within `distance` metres of the road to
// the nearest drivable point (GridIndex::nearest_drivable) and clears its road flags, for the
// agents on the road at t (their known position or origin; else their most confident
// hypothesis's first waypoint): a car that stands off the mapped road is not pulled onto it. The
// moved points go to out[i] for waypoint i (out holds predictions.waypoints.size() points, the
// others untouched; it may be the waypoints' own array, or null for the flags alone). Returns how
// many moved. Needs context.maps.
std::size_t snap_to_road(const FilterContext& context, const PredictionsView& predictions, double distance,
                         std::vector<std::uint8_t>& flags, Point* out);

// The filter with every check: `flags` (check_waypoints') without the waypoints near the road
// (options.tolerance), inside the agent's own place or of an agent off the road at t
// (clear_own_place), with the waypoints near the road moved onto it (options.snap), and, where
// the options weigh them, each hypothesis's kinematics and collisions (check_hypotheses). Agents unknown in the context are filtered on the road alone.
Predictions filter_with_checks(const Predictions& predictions, std::vector<std::uint8_t> flags,
                               const FilterContext& context, const FilterOptions& options,
                               FilterReport* report = nullptr);

}  // namespace catf::feasibility
