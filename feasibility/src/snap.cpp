// snap_to_road and the filter's use of it (catf/feasibility/filter.h).
#include <cmath>

#include "catf/feasibility/filter.h"
#include "road_flags.h"

namespace catf::feasibility {

namespace {

// Is agent a on the road at t: its known position (a track's, or the predictions' origin), or
// else its most confident hypothesis's first waypoint (a car parked off the map stays where it
// is and is not snapped)?
bool on_road_at_t(const FilterContext& context, const PredictionsView& predictions, std::size_t a,
                  const map::GridIndex& index) {
  if (a < context.agents.size() && context.agents[a].known) return !context.agents[a].off_road;
  const AgentPrediction& p = predictions.agents[a];
  if (p.has_origin) return index.drivable(p.origin.x, p.origin.y);
  if (p.hypotheses() == 0 || p.steps == 0) return false;
  const Point& w = predictions.waypoints[p.offset + internal::most_confident_index(p) * p.steps];
  return index.drivable(w.x, w.y);
}

}  // namespace

std::size_t snap_to_road(const FilterContext& context, const PredictionsView& view, double distance,
                         std::vector<std::uint8_t>& flags, Point* out) {
  if (!(distance > 0.0)) return 0;
  if (context.maps.empty()) throw FeasibilityError("filter: no map to snap to");
  if (flags.size() != view.waypoints.size())
    throw FeasibilityError("snap: " + std::to_string(flags.size()) + " flags for " +
                           std::to_string(view.waypoints.size()) + " waypoints");
  if (!context.agent_map.empty() && context.agent_map.size() != view.agents.size())
    throw FeasibilityError("snap: " + std::to_string(context.agent_map.size()) + " map ids for " +
                           std::to_string(view.agents.size()) + " agents");
  std::size_t moved = 0;
  for (std::size_t a = 0; a < view.agents.size(); ++a) {
    const map::GridIndex& index = internal::map_of(context, a);
    if (!on_road_at_t(context, view, a, index)) continue;
    const AgentPrediction& p = view.agents[a];
    for (std::size_t i = p.offset; i < p.offset + p.hypotheses() * p.steps; ++i) {
      if (!(flags[i] & kOffRoad) || (flags[i] & kObstacle)) continue;
      Point on;
      if (!index.nearest_drivable(view.waypoints[i].x, view.waypoints[i].y, distance, on)) continue;
      if (out) out[i] = on;
      flags[i] &= static_cast<std::uint8_t>(~(kOffRoad | kOutsideMap));
      ++moved;
    }
  }
  return moved;
}

}  // namespace catf::feasibility
