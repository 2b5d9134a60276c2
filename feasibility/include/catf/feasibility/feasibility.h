// Which waypoints of a set of predictions are infeasible: not drivable on the map (exactly, by
// the grid index) or, with an obstacle layer, with a footprint overlapping a static obstacle.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "catf/feasibility/obstacles.h"
#include "catf/feasibility/predictions.h"
#include "catf/map/grid_index.h"

namespace catf::feasibility {

// Bits of the per-waypoint flags.
enum WaypointFlag : std::uint8_t {
  kOffRoad = 1,    // not drivable
  kObstacle = 2,   // the footprint overlaps an obstacle
  kOutsideMap = 4, // outside the map's extent (the bounding box of its drivable polygons); with kOffRoad
};

// How r_o counts waypoints outside the map's extent. Count: eq. 12 as written (outside = not
// drivable). Exclude: they are left out of the numerator and the denominator, so that a small
// map does not inflate the rate of predictions that simply leave it.
enum class Unmapped : std::uint8_t { Count, Exclude };
Unmapped parse_unmapped(const std::string& name);  // "count" | "exclude"; FeasibilityError otherwise

struct CheckOptions {
  const ObstacleLayer* obstacles = nullptr;  // optional
  Footprint footprint;                       // used against obstacles only; the map test is per point
  unsigned threads = 1;                      // for the map queries (0: hardware concurrency)
  Unmapped unmapped = Unmapped::Count;       // for the rates (offroad_rate, evaluate)
};

// flags[i] for predictions.waypoints[i]: 0 when feasible, else kOffRoad (with kOutsideMap when
// the waypoint lies outside the map's extent) and/or kObstacle.
// One batch query over all waypoints; no allocation per point.
std::vector<std::uint8_t> check_waypoints(const map::GridIndex& index, const PredictionsView& predictions,
                                          const CheckOptions& options = {});
// The same into the caller's buffer of predictions.waypoints.size() bytes (reuse it: a fresh
// buffer of tens of MB costs more in page faults than the queries).
void check_waypoints(const map::GridIndex& index, const PredictionsView& predictions, const CheckOptions& options,
                     std::uint8_t* flags);

// The same over several maps: agent a's waypoints are checked on maps[agent_map[a]] (an
// evaluation over recordings of several locations).
std::vector<std::uint8_t> check_waypoints(const std::vector<const map::GridIndex*>& maps,
                                          const std::vector<std::uint16_t>& agent_map, const Predictions& predictions,
                                          const CheckOptions& options = {});

// The heading of every waypoint (radians from +x) for footprints: the direction of travel from
// the previous waypoint (the agent's origin for step 1 when known, else toward step 2). Where the
// vehicle does not move (under 1 mm), the last heading holds; a hypothesis that never moves gets
// heading 0.
std::vector<double> motion_headings(const PredictionsView& predictions);

}  // namespace catf::feasibility
