// Do the positions and the map belong together? Tracks from another map, or in another frame,
// give off-road rates that look like a predictor's failure (NGSIM tracks on a neighbouring map:
// r_o,1 0.14 instead of 0.004). Every command that takes a map with tracks, predictions or a ground
// truth counts the positions outside the map's extent and, of those inside, the ones that are not
// drivable, and warns past kPlausibleOutside or kPlausibleNotDrivable (docs/reliability.md).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "catf/common/json.h"
#include "catf/feasibility/predictions.h"
#include "catf/map/grid_index.h"

namespace catf::feasibility {

// The shares past which a warning is given. The 165 INTERACTION recordings on their own maps
// reach 0.06 % outside and 2.4 % not drivable; maps without parking lots leave far more off them.
inline constexpr double kPlausibleOutside = 0.05;
inline constexpr double kPlausibleNotDrivable = 0.05;

struct Plausibility {
  std::size_t positions = 0;
  std::size_t outside = 0;       // outside the map's extent
  std::size_t not_drivable = 0;  // inside it, but not drivable
  double outside_rate() const { return positions ? static_cast<double>(outside) / static_cast<double>(positions) : 0.0; }
  double not_drivable_rate() const {  // of the positions inside the extent
    const std::size_t inside = positions - outside;
    return inside ? static_cast<double>(not_drivable) / static_cast<double>(inside) : 0.0;
  }
  bool suspicious() const { return outside_rate() > kPlausibleOutside || not_drivable_rate() > kPlausibleNotDrivable; }
  // Counts of positions on another map added (samples spread over several maps).
  Plausibility& operator+=(const Plausibility& o) {
    positions += o.positions, outside += o.outside, not_drivable += o.not_drivable;
    return *this;
  }
};

Plausibility plausibility(const map::GridIndex& index, const map::Point* positions, std::size_t n);
inline Plausibility plausibility(const map::GridIndex& index, const std::vector<map::Point>& positions) {
  return plausibility(index, positions.data(), positions.size());
}

// Where the predicted agents are at t: each agent's origin when the file gives it (l5kit), else
// the first waypoint of its most confident hypothesis.
std::vector<map::Point> positions_at_t(const PredictionsView& predictions);
// The ground truth's available waypoints.
std::vector<map::Point> truth_positions(const GroundTruthView& truth);

// "warning: DATA on MAP: 12.0 % of the 3513 track positions lie outside the map's extent, and
// 58.0 % of those inside are not drivable: are they from this map and in its frame?" when the
// check is suspicious, else empty. `what`: "track positions", "predicted positions at t", ...
std::string plausibility_warning(const Plausibility& p, const std::string& data, const std::string& map,
                                 const std::string& what);

// "positions_outside_map":..,"positions_not_drivable":.. (the two shares, for a --json line),
// written into the object open in `out`.
void plausibility_json(json::Writer& out, const Plausibility& p);

}  // namespace catf::feasibility
