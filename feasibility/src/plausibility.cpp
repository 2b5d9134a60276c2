#include "catf/feasibility/plausibility.h"

#include <cstdio>

#include "catf/feasibility/metrics.h"

namespace catf::feasibility {

Plausibility plausibility(const map::GridIndex& index, const map::Point* positions, std::size_t n) {
  Plausibility p;
  p.positions = n;
  const map::Box& e = index.stats().map_extent;
  std::vector<std::uint8_t> drivable(n);
  index.drivable(positions, n, drivable.data());
  for (std::size_t i = 0; i < n; ++i) {
    const map::Point& q = positions[i];
    if (!(q.x >= e.min_x && q.x <= e.max_x && q.y >= e.min_y && q.y <= e.max_y))
      ++p.outside;
    else
      p.not_drivable += drivable[i] ? 0 : 1;
  }
  return p;
}

std::vector<map::Point> positions_at_t(const PredictionsView& predictions) {
  std::vector<map::Point> out;
  out.reserve(predictions.agents.size());
  std::vector<std::size_t> top;
  for (const AgentPrediction& a : predictions.agents) {
    if (a.has_origin) {
      out.push_back(a.origin);
    } else if (a.hypotheses() > 0 && a.steps > 0) {
      most_confident(a, 1, top);
      out.push_back(predictions.waypoints[a.offset + top[0] * a.steps]);
    }
  }
  return out;
}

std::vector<map::Point> truth_positions(const GroundTruthView& truth) {
  std::vector<map::Point> out;
  for (std::size_t i = 0; i < truth.waypoints.size(); ++i)
    if (truth.avail.empty() || truth.avail[i]) out.push_back(truth.waypoints[i]);
  return out;
}

std::string plausibility_warning(const Plausibility& p, const std::string& data, const std::string& map,
                                 const std::string& what) {
  if (!p.suspicious()) return {};
  char text[512];
  std::snprintf(text, sizeof text,
                "warning: %s on %s: %.1f %% of the %zu %s lie outside the map's extent, and %.1f %% of those inside "
                "are not drivable (above %.0f %% either way): are they from this map and in its frame?",
                data.c_str(), map.c_str(), 100.0 * p.outside_rate(), p.positions, what.c_str(), 100.0 * p.not_drivable_rate(),
                100.0 * kPlausibleOutside);
  return text;
}

void plausibility_json(json::Writer& out, const Plausibility& p) {
  out.field("positions_outside_map", p.outside_rate()).field("positions_not_drivable", p.not_drivable_rate());
}

}  // namespace catf::feasibility
