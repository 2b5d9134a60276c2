// One feasibility report for anyone's predictions: the road (eq. 12's r_o,K), the vehicle's
// kinematics given its state at t, and collisions with the agents that are stationary at t,
// for each agent's K most confident hypotheses (`catf feasibility`, Python catf.feasibility).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "catf/common/json.h"
#include "catf/feasibility/agent_obstacles.h"
#include "catf/feasibility/feasibility.h"
#include "catf/feasibility/kinematics.h"
#include "catf/feasibility/predictions.h"
#include "catf/map/grid_index.h"

namespace catf::feasibility {

// What the checks know of one predicted agent at t, from its track. Unknown agents (no track)
// get the road test only; their kinematics start at the first waypoint, with the car's limits.
struct AgentAtT {
  bool known = false;
  StartState start;       // position and velocity at t
  double heading = 0.0;   // radians from +x
  double length = 0.0, width = 0.0;
  VehicleClass vehicle = VehicleClass::Car;
  std::size_t scene = 0;  // index into the scenes' stationary agents
  // The boxes its collision test skips: its own, and those its footprint at t already overlaps.
  std::vector<std::uint32_t> skip;
  // Its own place: its footprint at t and along its recent history. Where it stands or just
  // stood is drivable for it, even where the map has no road (a parking lot, a driveway).
  std::vector<OrientedBox> own_place;
  // Its position at t is not drivable: the map does not hold the road it is on (a parking lot,
  // a driveway, a map drawn from lane centre lines), so the filter does not judge its hypotheses
  // by that map's road.
  bool off_road = false;
};

struct FeasibilityOptions {
  CheckOptions road;  // the map test (and an OctoMap layer in road.obstacles) as catf offroad-rate
  KinematicOptions kinematics;
  std::array<KinematicLimits, 3> limits = {default_limits(VehicleClass::Car), default_limits(VehicleClass::Truck),
                                           default_limits(VehicleClass::Motorcycle)};
  const KinematicLimits& limits_of(VehicleClass c) const { return limits[static_cast<std::size_t>(c)]; }
};

// Bits of a hypothesis's flags.
enum HypothesisFlag : std::uint8_t {
  kHypothesisOffRoad = 1,    // a waypoint not drivable (or hitting an OctoMap obstacle)
  kHypothesisKinematic = 2,  // breaks a kinematic limit
  kHypothesisCollides = 4,   // its footprint overlaps a stationary agent
};

// flags[h] for every hypothesis, agents in order, each agent's hypotheses in their order;
// `waypoint_flags` are check_waypoints' for the same predictions. `agents` has one entry per
// predicted agent; `scenes` the stationary agents of each scene.
std::vector<std::uint8_t> check_hypotheses(const PredictionsView& predictions,
                                           const std::vector<std::uint8_t>& waypoint_flags,
                                           const std::vector<AgentAtT>& agents,
                                           const std::vector<StationaryAgents>& scenes,
                                           const FeasibilityOptions& options);

// Clears kOffRoad and kOutsideMap from the waypoints inside their agent's own place, and from
// every waypoint of an agent that is off the road at t, for the filter: flags are
// check_waypoints' for `predictions` (r_o,K itself stays eq. 12 on the flags as they were).
// Returns how many waypoints it cleared.
std::size_t clear_own_place(const PredictionsView& predictions, const std::vector<AgentAtT>& agents,
                            std::vector<std::uint8_t>& flags);

// Is p inside the box (closed)?
bool box_contains(const OrientedBox& box, const map::Point& p);

struct FeasibilityRate {
  std::size_t k = 0, k_used = 0;
  std::size_t hypotheses = 0;       // counted: sum over agents of min(K, given)
  double offroad_rate = 0.0;        // eq. 12: the fraction of their waypoints that are infeasible
  double offroad_hypotheses = 0.0;  // the fraction of them with an infeasible waypoint
  double kinematic_rate = 0.0;      // the fraction of them that break a kinematic limit
  double collision_rate = 0.0;      // the fraction of them that hit a stationary agent
};

struct FeasibilityReport {
  std::size_t agents = 0, hypotheses = 0, waypoints = 0;
  std::size_t offroad_waypoints = 0, outside_map_waypoints = 0, obstacle_waypoints = 0;
  std::size_t agents_with_track = 0, stationary_agents = 0;
  std::size_t kinematic_hypotheses = 0, collision_hypotheses = 0;  // of every hypothesis
  std::vector<FeasibilityRate> rates;  // one per K asked for
};

// The rates at each K (the K most confident hypotheses of each agent, ties by order).
FeasibilityReport feasibility_report(const PredictionsView& predictions, const std::vector<std::uint8_t>& waypoint_flags,
                                     const std::vector<std::uint8_t>& hypothesis_flags,
                                     const std::vector<std::size_t>& ks = {1, 3, 6},
                                     Unmapped unmapped = Unmapped::Count);

// The report's JSON members, written into the object open in `out`: "agents":..,"hypotheses":..,
// "waypoints":.., "offroad_waypoints":.., ..., "offroad_rate_K":..,"offroad_hypothesis_rate_K":..,
// "kinematic_rate_K":..,"collision_rate_K":.. for each K, and "k_used_K" where fewer were there.
void feasibility_json(json::Writer& out, const FeasibilityReport& report);

}  // namespace catf::feasibility
