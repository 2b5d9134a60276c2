// The hypothesis filter: c'_k proportional to c_k exp(-lambda f_k), optional hard drop and top-K.
#include "catf/feasibility/filter.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "road_flags.h"

namespace catf::feasibility {

namespace {

// Divides by the sum; all zero (hard filtering kept only hypotheses of confidence 0) becomes uniform.
void renormalise(std::vector<double>& c) {
  double sum = 0.0;
  for (double v : c) sum += v;
  for (double& v : c) v = sum > 0.0 ? v / sum : 1.0 / static_cast<double>(c.size());
}

void check_lambda(const FilterOptions& options) {
  if (!std::isfinite(options.lambda) || options.lambda < 0.0)
    throw FeasibilityError("filter: lambda must be a finite number >= 0");
  if (!std::isfinite(options.kinematic) || options.kinematic < 0.0 || !std::isfinite(options.collision) ||
      options.collision < 0.0)
    throw FeasibilityError("filter: the kinematic and collision weights must be finite numbers >= 0");
  if (!std::isfinite(options.protect_first) || options.protect_first < 0.0)
    throw FeasibilityError("filter: protect_first must be a finite number >= 0");
  if (!std::isfinite(options.snap) || options.snap < 0.0)
    throw FeasibilityError("filter: snap must be a finite number of metres >= 0");
}

// The log-space penalty of the other checks for a hypothesis with these HypothesisFlag bits.
double check_penalty(std::uint8_t bits, const FilterOptions& o) {
  return ((bits & kHypothesisKinematic) ? o.kinematic : 0.0) + ((bits & kHypothesisCollides) ? o.collision : 0.0);
}

// f_k of each hypothesis into `fraction`; returns how many have an infeasible waypoint.
std::size_t infeasible_fractions(const AgentPrediction& agent, const std::uint8_t* flags,
                                 std::vector<double>& fraction) {
  fraction.assign(agent.hypotheses(), 0.0);
  std::size_t infeasible = 0;
  for (std::size_t k = 0; k < agent.hypotheses(); ++k) {
    const std::uint8_t* f = flags + k * agent.steps;
    std::size_t bad = 0;
    for (std::size_t t = 0; t < agent.steps; ++t) bad += f[t] != 0;
    fraction[k] = agent.steps ? static_cast<double>(bad) / static_cast<double>(agent.steps) : 0.0;
    infeasible += bad > 0;
  }
  return infeasible;
}

}  // namespace

void filter_agent(const AgentPrediction& agent, const std::uint8_t* flags, const FilterOptions& options,
                  AgentFilter& out, FilterReport& rep, const std::uint8_t* hypothesis_flags) {
  check_lambda(options);
  const std::size_t n = agent.hypotheses();
  rep.hypotheses_in += n;
  std::vector<double>& fraction = out.fraction_;
  std::size_t infeasible = infeasible_fractions(agent, flags, fraction);
  // penalty_[k]: the other checks' share of log c'_k; a penalised hypothesis is infeasible too.
  std::vector<double>& penalty = out.penalty_;
  penalty.assign(n, 0.0);
  if (hypothesis_flags)
    for (std::size_t k = 0; k < n; ++k) {
      penalty[k] = check_penalty(hypothesis_flags[k], options);
      infeasible += penalty[k] > 0.0 && fraction[k] == 0.0;
    }
  rep.infeasible_hypotheses += infeasible;
  const bool all_infeasible = n > 0 && infeasible == n;
  rep.agents_all_infeasible += all_infeasible;
  // A protected first hypothesis counts as on the road (options.protect_first).
  const std::size_t old_top = internal::most_confident_index(agent);
  if (n > 0 && fraction[old_top] < options.protect_first && penalty[old_top] == 0.0) fraction[old_top] = 0.0;

  std::vector<std::size_t>& kept = out.kept_;
  kept.clear();
  for (std::size_t k = 0; k < n; ++k)
    if (!options.hard || all_infeasible || (fraction[k] == 0.0 && penalty[k] == 0.0)) kept.push_back(k);
  // Reweight in log space: log c_k - lambda f_k, minus the largest, then exp and normalise.
  std::vector<double>& logw = out.logw_;
  logw.assign(kept.size(), 0.0);
  double top = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < kept.size(); ++i) {
    const double c = agent.confidences[kept[i]];
    logw[i] = c > 0.0 ? std::log(c) - options.lambda * fraction[kept[i]] - penalty[kept[i]]
                      : -std::numeric_limits<double>::infinity();
    top = std::max(top, logw[i]);
  }
  std::vector<double>& weight = out.weight_;
  weight.assign(kept.size(), 0.0);
  for (std::size_t i = 0; i < kept.size(); ++i) weight[i] = std::isfinite(top) ? std::exp(logw[i] - top) : 0.0;
  renormalise(weight);
  std::vector<std::size_t>& order = out.rank_;
  order.resize(kept.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t u, std::size_t v) { return weight[u] > weight[v]; });
  if (options.keep > 0 && order.size() > options.keep) order.resize(options.keep);

  out.order.clear();
  out.confidences.clear();
  for (std::size_t i : order) {
    out.order.push_back(kept[i]);
    out.confidences.push_back(weight[i]);
  }
  renormalise(out.confidences);
  // The most confident hypothesis changed if the new first is not the old first.
  if (n > 0 && !out.order.empty()) rep.agents_reordered += out.order[0] != old_top;
  rep.hypotheses_out += out.order.size();
}

Predictions filter_predictions(const Predictions& in, const std::vector<std::uint8_t>& flags,
                               const FilterOptions& options, FilterReport* report,
                               const std::vector<std::uint8_t>* hypothesis_flags) {
  if (flags.size() != in.waypoints.size())
    throw FeasibilityError("filter: " + std::to_string(flags.size()) + " flags for " +
                           std::to_string(in.waypoints.size()) + " waypoints");
  if (hypothesis_flags && hypothesis_flags->size() != in.hypothesis_count())
    throw FeasibilityError("filter: " + std::to_string(hypothesis_flags->size()) + " hypothesis flags for " +
                           std::to_string(in.hypothesis_count()) + " hypotheses");
  std::size_t first_hypothesis = 0;
  check_lambda(options);
  FilterReport rep;
  Predictions out;
  out.format = in.format;
  out.source = in.source;
  out.l5kit_modes = in.l5kit_modes;
  out.l5kit_absolute = in.l5kit_absolute;
  out.agents.reserve(in.agents.size());
  out.waypoints.reserve(in.waypoints.size());
  AgentFilter kept;
  for (std::size_t a = 0; a < in.agents.size(); ++a) {
    const AgentPrediction& agent = in.agents[a];
    filter_agent(agent, flags.data() + agent.offset, options, kept, rep,
                 hypothesis_flags ? hypothesis_flags->data() + first_hypothesis : nullptr);
    first_hypothesis += agent.hypotheses();
    AgentPrediction o;
    o.scene_id = agent.scene_id;
    o.agent_id = agent.agent_id;
    o.steps = agent.steps;
    o.origin = agent.origin;
    o.has_origin = agent.has_origin;
    o.line = agent.line;
    o.offset = out.waypoints.size();
    o.confidences = kept.confidences;
    for (std::size_t i = 0; i < kept.order.size(); ++i) {
      o.modes.push_back(static_cast<int>(i));
      const Point* w = in.hypothesis(a, kept.order[i]);
      out.waypoints.insert(out.waypoints.end(), w, w + agent.steps);
    }
    out.agents.push_back(std::move(o));
  }
  rep.agents = in.agents.size();
  if (report) *report = rep;
  return out;
}

std::size_t clear_near_road(const FilterContext& context, const PredictionsView& predictions, double tolerance,
                            std::vector<std::uint8_t>& flags) {
  if (!(tolerance > 0.0)) return 0;
  if (context.maps.empty()) throw FeasibilityError("filter: no map to measure the tolerance on");
  const double h = std::sqrt(0.5);
  const double ring[8][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}, {h, h}, {h, -h}, {-h, h}, {-h, -h}};  // unit directions
  std::size_t cleared = 0;
  for (std::size_t a = 0; a < predictions.agents.size(); ++a) {
    const map::GridIndex& index = internal::map_of(context, a);
    cleared += internal::clear_road_where(predictions, a, flags, [&](const Point& w, std::uint8_t f) {
      if (f & kObstacle) return false;  // infeasible anyway: spare the queries
      for (double r : {tolerance, 0.5 * tolerance})
        for (const auto& u : ring)
          if (index.drivable(w.x + r * u[0], w.y + r * u[1])) return true;
      return false;
    });
  }
  return cleared;
}

namespace {

// The hypotheses' check flags, or none when the options weigh no check or no agent is known.
std::vector<std::uint8_t> weighed_checks(const Predictions& p, const std::vector<std::uint8_t>& flags,
                                         const FilterContext& context, const FilterOptions& options) {
  if (context.agents.empty() || (options.kinematic == 0.0 && options.collision == 0.0)) return {};
  return check_hypotheses(p, flags, context.agents, context.scenes, context.checks);
}

// Does hypothesis k of agent p have a waypoint in `after` with an obstacle bit that `before`
// lacks?
bool gained_obstacle(const AgentPrediction& p, std::size_t k, const std::vector<std::uint8_t>& before,
                     const std::vector<std::uint8_t>& after) {
  for (std::size_t i = p.offset + k * p.steps; i < p.offset + (k + 1) * p.steps; ++i)
    if ((after[i] & kObstacle) && !(before[i] & kObstacle)) return true;
  return false;
}

// Snaps (snap_to_road) and puts back the own waypoints and flags of each hypothesis that the
// move made worse: onto an obstacle of the layer, or breaking a check the options weigh that it
// passed. Returns false when nothing moved (`snapped` and its flags are then unset).
bool snap_unless_worse(const Predictions& original, const std::vector<std::uint8_t>& original_flags,
                       const FilterContext& context, const FilterOptions& options, Predictions& snapped,
                       std::vector<std::uint8_t>& snapped_flags, std::vector<std::uint8_t>& snapped_checks) {
  snapped = original;
  snapped_flags = original_flags;
  if (snap_to_road(context, original, options.snap, snapped_flags, snapped.waypoints.data()) == 0) return false;
  if (context.checks.road.obstacles) {  // the moved footprints against the layer
    const std::vector<std::uint8_t> moved =
        context.agent_map.empty() ? check_waypoints(*context.maps[0], snapped, context.checks.road)
                                  : check_waypoints(context.maps, context.agent_map, snapped, context.checks.road);
    for (std::size_t i = 0; i < moved.size(); ++i) snapped_flags[i] |= moved[i] & kObstacle;
  }
  const std::vector<std::uint8_t> before = weighed_checks(original, original_flags, context, options);
  snapped_checks = weighed_checks(snapped, snapped_flags, context, options);
  const std::uint8_t weighed = static_cast<std::uint8_t>((options.kinematic > 0.0 ? kHypothesisKinematic : 0) |
                                                         (options.collision > 0.0 ? kHypothesisCollides : 0));
  std::size_t h = 0;
  for (const AgentPrediction& p : original.agents)
    for (std::size_t k = 0; k < p.hypotheses(); ++k, ++h) {
      const bool worse_check = !before.empty() && (snapped_checks[h] & weighed & ~before[h]);
      if (!worse_check && !gained_obstacle(p, k, original_flags, snapped_flags)) continue;
      const std::size_t begin = p.offset + k * p.steps;
      std::copy_n(original.waypoints.begin() + begin, p.steps, snapped.waypoints.begin() + begin);
      std::copy_n(original_flags.begin() + begin, p.steps, snapped_flags.begin() + begin);
      if (!before.empty()) snapped_checks[h] = before[h];
    }
  return true;
}

}  // namespace

Predictions filter_with_checks(const Predictions& predictions, std::vector<std::uint8_t> flags,
                               const FilterContext& context, const FilterOptions& options, FilterReport* report) {
  check_lambda(options);
  clear_near_road(context, predictions, options.tolerance, flags);
  if (!context.agents.empty()) clear_own_place(predictions, context.agents, flags);
  Predictions snapped;
  std::vector<std::uint8_t> snapped_flags, snapped_checks;
  if (options.snap > 0.0 && !context.maps.empty() &&
      snap_unless_worse(predictions, flags, context, options, snapped, snapped_flags, snapped_checks))
    return filter_predictions(snapped, snapped_flags, options, report, snapped_checks.empty() ? nullptr : &snapped_checks);
  const std::vector<std::uint8_t> checks = weighed_checks(predictions, flags, context, options);
  return filter_predictions(predictions, flags, options, report, checks.empty() ? nullptr : &checks);
}

}  // namespace catf::feasibility
