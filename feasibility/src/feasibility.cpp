#include "catf/feasibility/feasibility.h"

#include <algorithm>
#include <cmath>

namespace catf::feasibility {

Unmapped parse_unmapped(const std::string& name) {
  if (name == "count") return Unmapped::Count;
  if (name == "exclude") return Unmapped::Exclude;
  throw FeasibilityError("unknown --unmapped policy '" + name + "' (count or exclude)");
}

std::vector<std::uint8_t> check_waypoints(const map::GridIndex& index, const PredictionsView& predictions,
                                          const CheckOptions& options) {
  std::vector<std::uint8_t> flags(predictions.waypoints.size());
  check_waypoints(index, predictions, options, flags.data());
  return flags;
}

void check_waypoints(const map::GridIndex& index, const PredictionsView& predictions, const CheckOptions& options,
                     std::uint8_t* flags) {
  const std::size_t n = predictions.waypoints.size();
  // One batch over the flat waypoint array: drivable -> 1, then turned into the kOffRoad bit.
  if (options.threads == 1)
    index.drivable(predictions.waypoints.data(), n, flags);
  else
    index.drivable_parallel(predictions.waypoints.data(), n, flags, options.threads);
  const map::Box& extent = index.stats().map_extent;
  for (std::size_t i = 0; i < n; ++i) {
    const Point& p = predictions.waypoints[i];
    flags[i] = flags[i] ? 0 : (extent.contains(p.x, p.y) ? kOffRoad : kOffRoad | kOutsideMap);
  }
  if (options.obstacles && options.obstacles->stats().columns > 0) {
    std::vector<std::uint8_t> hit(n);
    std::vector<double> headings;
    if (!options.footprint.is_point()) headings = motion_headings(predictions);
    options.obstacles->collides(predictions.waypoints.data(), headings.empty() ? nullptr : headings.data(), n,
                                options.footprint, hit.data());
    for (std::size_t i = 0; i < n; ++i)
      if (hit[i]) flags[i] |= kObstacle;
  }
}

std::vector<std::uint8_t> check_waypoints(const std::vector<const map::GridIndex*>& maps,
                                          const std::vector<std::uint16_t>& agent_map, const Predictions& predictions,
                                          const CheckOptions& options) {
  if (agent_map.size() != predictions.agents.size())
    throw FeasibilityError("check_waypoints: " + std::to_string(agent_map.size()) + " map ids for " +
                           std::to_string(predictions.agents.size()) + " agents");
  if (maps.size() == 1) return check_waypoints(*maps[0], predictions, options);
  std::vector<std::uint8_t> flags(predictions.waypoints.size());
  // Each map's agents as one set of predictions sharing the waypoint buffer's layout.
  for (std::size_t m = 0; m < maps.size(); ++m) {
    Predictions part;
    for (std::size_t a = 0; a < predictions.agents.size(); ++a)
      if (agent_map[a] == m) part.agents.push_back(predictions.agents[a]);
    if (part.agents.empty()) continue;
    if (!maps[m]) throw FeasibilityError("check_waypoints: no index for map " + std::to_string(m));
    for (AgentPrediction& a : part.agents) {
      const std::size_t n = a.hypotheses() * a.steps, from = a.offset;
      a.offset = part.waypoints.size();
      part.waypoints.insert(part.waypoints.end(), predictions.waypoints.begin() + static_cast<std::ptrdiff_t>(from),
                            predictions.waypoints.begin() + static_cast<std::ptrdiff_t>(from + n));
    }
    const std::vector<std::uint8_t> f = check_waypoints(*maps[m], part, options);
    std::size_t k = 0;
    for (std::size_t a = 0; a < predictions.agents.size(); ++a) {
      if (agent_map[a] != m) continue;
      const AgentPrediction& agent = predictions.agents[a];
      const std::size_t n = agent.hypotheses() * agent.steps;
      std::copy_n(f.begin() + static_cast<std::ptrdiff_t>(part.agents[k].offset), n,
                  flags.begin() + static_cast<std::ptrdiff_t>(agent.offset));
      ++k;
    }
  }
  return flags;
}

std::vector<double> motion_headings(const PredictionsView& predictions) {
  std::vector<double> headings(predictions.waypoints.size(), 0.0);
  constexpr double kStill = 1e-3;  // metres
  for (const AgentPrediction& a : predictions.agents) {
    for (std::size_t k = 0; k < a.hypotheses(); ++k) {
      const Point* w = predictions.waypoints.data() + a.offset + k * a.steps;
      double* h = headings.data() + a.offset + k * a.steps;
      bool known = false;
      double last = 0.0;
      std::size_t first_known = a.steps;
      for (std::size_t t = 0; t < a.steps; ++t) {
        Point from;
        bool have_from = true;
        if (t > 0)
          from = w[t - 1];
        else if (a.has_origin)
          from = a.origin;
        else
          have_from = false;
        if (have_from) {
          const double dx = w[t].x - from.x, dy = w[t].y - from.y;
          if (std::hypot(dx, dy) >= kStill) {
            last = std::atan2(dy, dx);
            if (!known) first_known = t;
            known = true;
          }
        }
        h[t] = last;
      }
      // Before the first move (and at step 1 without an origin), take the first heading seen.
      if (known)
        for (std::size_t t = 0; t < first_known; ++t) h[t] = h[first_known];
    }
  }
  return headings;
}

}  // namespace catf::feasibility
