// Clearing the road bits of waypoints the filter counts as on the road (report.cpp's own place,
// filter.cpp's tolerance): one loop for both. And what the filter's steps (filter.cpp, snap.cpp)
// look up for an agent: its map and its most confident hypothesis.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "catf/feasibility/error.h"
#include "catf/feasibility/feasibility.h"
#include "catf/feasibility/filter.h"
#include "catf/feasibility/predictions.h"

namespace catf::feasibility::internal {

// Clears kOffRoad and kOutsideMap from each of agent a's off-road waypoints for which
// on_road(waypoint) holds; returns how many it cleared.
template <class OnRoad>
std::size_t clear_road_where(const PredictionsView& predictions, std::size_t a, std::vector<std::uint8_t>& flags,
                             OnRoad on_road) {
  constexpr std::uint8_t kRoad = kOffRoad | kOutsideMap;
  const AgentPrediction& p = predictions.agents[a];
  std::size_t cleared = 0;
  for (std::size_t i = p.offset; i < p.offset + p.hypotheses() * p.steps; ++i)
    if ((flags[i] & kOffRoad) && on_road(predictions.waypoints[i], flags[i])) {
      flags[i] &= static_cast<std::uint8_t>(~kRoad);
      ++cleared;
    }
  return cleared;
}

// The map of agent a in the context (maps[agent_map[a]], or maps[0] without agent_map).
inline const map::GridIndex& map_of(const FilterContext& context, std::size_t a) {
  const std::size_t m = context.agent_map.empty() ? 0 : context.agent_map.at(a);
  const map::GridIndex* index = m < context.maps.size() ? context.maps[m] : nullptr;
  if (!index) throw FeasibilityError("filter: no map " + std::to_string(m) + " for agent " + std::to_string(a));
  return *index;
}

// The index of the most confident hypothesis (the first of equals); 0 without hypotheses.
inline std::size_t most_confident_index(const AgentPrediction& agent) {
  std::size_t top = 0;
  for (std::size_t k = 1; k < agent.hypotheses(); ++k)
    if (agent.confidences[k] > agent.confidences[top]) top = k;
  return top;
}

}  // namespace catf::feasibility::internal
