// check_hypotheses and the feasibility report (catf/feasibility/report.h).
#include "catf/feasibility/report.h"

#include <algorithm>
#include <cmath>

#include "catf/feasibility/error.h"
#include "catf/feasibility/metrics.h"
#include "road_flags.h"

namespace catf::feasibility {

std::vector<std::uint8_t> check_hypotheses(const PredictionsView& predictions,
                                           const std::vector<std::uint8_t>& waypoint_flags,
                                           const std::vector<AgentAtT>& agents,
                                           const std::vector<StationaryAgents>& scenes,
                                           const FeasibilityOptions& options) {
  if (waypoint_flags.size() != predictions.waypoints.size())
    throw FeasibilityError("check_hypotheses: " + std::to_string(waypoint_flags.size()) + " waypoint flags for " +
                           std::to_string(predictions.waypoints.size()) + " waypoints");
  if (agents.size() != predictions.agents.size())
    throw FeasibilityError("check_hypotheses: " + std::to_string(agents.size()) + " agent states for " +
                           std::to_string(predictions.agents.size()) + " agents");
  std::vector<std::uint8_t> out;
  out.reserve(predictions.hypothesis_count());
  for (std::size_t a = 0; a < predictions.agents.size(); ++a) {
    const AgentPrediction& p = predictions.agents[a];
    const AgentAtT& at = agents[a];
    const KinematicLimits& limits = options.limits_of(at.vehicle);
    const StationaryAgents* scene = at.known && at.scene < scenes.size() ? &scenes[at.scene] : nullptr;
    for (std::size_t k = 0; k < p.hypotheses(); ++k) {
      const Point* w = predictions.hypothesis(a, k);
      const std::uint8_t* f = waypoint_flags.data() + p.offset + k * p.steps;
      std::uint8_t flags = std::any_of(f, f + p.steps, [](std::uint8_t v) { return v != 0; }) ? kHypothesisOffRoad : 0;
      if (check_kinematics(w, p.steps, at.start, limits, options.kinematics)) flags |= kHypothesisKinematic;
      if (scene && hypothesis_collides(*scene, w, p.steps, at.start.position, at.heading, at.length, at.width, at.skip))
        flags |= kHypothesisCollides;
      out.push_back(flags);
    }
  }
  return out;
}

bool box_contains(const OrientedBox& b, const map::Point& p) {
  const double c = std::cos(b.heading), s = std::sin(b.heading);
  const double dx = p.x - b.centre.x, dy = p.y - b.centre.y;
  return std::abs(dx * c + dy * s) <= 0.5 * b.length && std::abs(-dx * s + dy * c) <= 0.5 * b.width;
}

std::size_t clear_own_place(const PredictionsView& predictions, const std::vector<AgentAtT>& agents,
                            std::vector<std::uint8_t>& flags) {
  if (agents.size() != predictions.agents.size() || flags.size() != predictions.waypoints.size())
    throw FeasibilityError("clear_own_place: " + std::to_string(agents.size()) + " agent states and " +
                           std::to_string(flags.size()) + " flags for " + std::to_string(predictions.agents.size()) +
                           " agents and " + std::to_string(predictions.waypoints.size()) + " waypoints");
  std::size_t cleared = 0;
  for (std::size_t a = 0; a < agents.size(); ++a) {
    const std::vector<OrientedBox>& own = agents[a].own_place;
    const bool off_road = agents[a].off_road;
    if (own.empty() && !off_road) continue;
    cleared += internal::clear_road_where(predictions, a, flags, [&](const map::Point& w, std::uint8_t) {
      return off_road || std::any_of(own.begin(), own.end(), [&](const OrientedBox& b) { return box_contains(b, w); });
    });
  }
  return cleared;
}

FeasibilityReport feasibility_report(const PredictionsView& predictions, const std::vector<std::uint8_t>& waypoint_flags,
                                     const std::vector<std::uint8_t>& hypothesis_flags, const std::vector<std::size_t>& ks,
                                     Unmapped unmapped) {
  if (hypothesis_flags.size() != predictions.hypothesis_count())
    throw FeasibilityError("feasibility_report: " + std::to_string(hypothesis_flags.size()) + " hypothesis flags for " +
                           std::to_string(predictions.hypothesis_count()) + " hypotheses");
  FeasibilityReport r;
  r.agents = predictions.agents.size();
  r.hypotheses = hypothesis_flags.size();
  r.waypoints = predictions.waypoints.size();
  for (std::uint8_t f : waypoint_flags) {
    r.offroad_waypoints += (f & kOffRoad) != 0;
    r.outside_map_waypoints += (f & kOutsideMap) != 0;
    r.obstacle_waypoints += (f & kObstacle) != 0;
  }
  for (std::uint8_t f : hypothesis_flags) {
    r.kinematic_hypotheses += (f & kHypothesisKinematic) != 0;
    r.collision_hypotheses += (f & kHypothesisCollides) != 0;
  }
  std::vector<std::size_t> first(predictions.agents.size() + 1, 0);  // each agent's first hypothesis
  for (std::size_t a = 0; a < predictions.agents.size(); ++a)
    first[a + 1] = first[a] + predictions.agents[a].hypotheses();
  std::vector<std::size_t> top;
  for (std::size_t k : ks) {
    FeasibilityRate rate;
    rate.k = k;
    std::size_t offroad = 0, kinematic = 0, collides = 0;
    for (std::size_t a = 0; a < predictions.agents.size(); ++a) {
      most_confident(predictions.agents[a], k, top);
      rate.k_used = std::max(rate.k_used, top.size());
      for (std::size_t h : top) {
        const std::uint8_t f = hypothesis_flags[first[a] + h];
        offroad += (f & kHypothesisOffRoad) != 0;
        kinematic += (f & kHypothesisKinematic) != 0;
        collides += (f & kHypothesisCollides) != 0;
      }
      rate.hypotheses += top.size();
    }
    const double n = static_cast<double>(std::max<std::size_t>(rate.hypotheses, 1));
    rate.offroad_hypotheses = static_cast<double>(offroad) / n;
    rate.kinematic_rate = static_cast<double>(kinematic) / n;
    rate.collision_rate = static_cast<double>(collides) / n;
    rate.offroad_rate = offroad_rate(predictions, waypoint_flags, k, unmapped).rate;  // eq. 12, unchanged
    r.rates.push_back(rate);
  }
  return r;
}

void feasibility_json(json::Writer& out, const FeasibilityReport& r) {
  out.field("agents", r.agents).field("hypotheses", r.hypotheses).field("waypoints", r.waypoints);
  out.field("offroad_waypoints", r.offroad_waypoints).field("outside_map_waypoints", r.outside_map_waypoints);
  out.field("obstacle_waypoints", r.obstacle_waypoints).field("agents_with_track", r.agents_with_track);
  out.field("stationary_agents", r.stationary_agents).field("kinematic_hypotheses", r.kinematic_hypotheses);
  out.field("collision_hypotheses", r.collision_hypotheses);
  for (const FeasibilityRate& rate : r.rates) {
    const std::string k = std::to_string(rate.k);
    out.field("offroad_rate_" + k, rate.offroad_rate).field("offroad_hypothesis_rate_" + k, rate.offroad_hypotheses);
    out.field("kinematic_rate_" + k, rate.kinematic_rate).field("collision_rate_" + k, rate.collision_rate);
    if (rate.k_used != rate.k) out.field("k_used_" + k, rate.k_used);
  }
}

}  // namespace catf::feasibility
