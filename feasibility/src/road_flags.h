// Clearing the road bits of waypoints the filter counts as on the road (report.cpp's own place,
// filter.cpp's tolerance): one loop for both.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "catf/feasibility/feasibility.h"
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

}  // namespace catf::feasibility::internal
