// r_o,K (eq. 12), minADE_K / minFDE_K (eqs. 10-11) and l5kit's neg_multi_log_likelihood.
#include "catf/feasibility/metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <thread>
#include <unordered_map>


namespace catf::feasibility {

void most_confident(const AgentPrediction& agent, std::size_t k, std::vector<std::size_t>& out) {
  const std::size_t n = agent.hypotheses();
  out.resize(n);
  std::iota(out.begin(), out.end(), std::size_t{0});
  std::stable_sort(out.begin(), out.end(),
                   [&](std::size_t a, std::size_t b) { return agent.confidences[a] > agent.confidences[b]; });
  out.resize(std::min(k, n));
}

// A rate with its per-agent and per-step tallies sized and zeroed.
OffroadRate empty_rate(const PredictionsView& predictions, std::size_t k, Unmapped unmapped) {
  OffroadRate r;
  r.k = k;
  r.unmapped = unmapped;
  r.agents = predictions.agents.size();
  for (const AgentPrediction& a : predictions.agents) r.k_used = std::max(r.k_used, std::min(k, a.hypotheses()));
  r.per_agent.resize(r.agents);
  r.step_waypoints.assign(predictions.max_steps(), 0);
  r.step_offroad.assign(predictions.max_steps(), 0);
  return r;
}

namespace {

// Tallies of a part of the agents; the per-step ones are merged by the caller.
struct Tally {
  std::vector<std::size_t> step_waypoints, step_offroad;
  std::size_t hypotheses = 0, waypoints = 0, offroad = 0, obstacle = 0, outside = 0, all_waypoints = 0;
  explicit Tally(std::size_t steps) : step_waypoints(steps, 0), step_offroad(steps, 0) {}
};

// One counted hypothesis' waypoint flags (check_waypoints' bits) into its agent and the tally.
void tally_hypothesis(const std::uint8_t* f, std::size_t steps, Unmapped unmapped, AgentOffroad& pa, Tally& t) {
  for (std::size_t s = 0; s < steps; ++s) {
    const bool outside = (f[s] & kOutsideMap) != 0;
    pa.outside += outside;
    if (outside && unmapped == Unmapped::Exclude) continue;
    const bool bad = f[s] != 0;
    ++pa.waypoints;
    pa.offroad += bad;
    ++t.step_waypoints[s];
    t.step_offroad[s] += bad;
    t.obstacle += (f[s] & kObstacle) != 0;
  }
}

void finish_agent(const AgentPrediction& agent, const AgentOffroad& pa, Tally& t) {
  t.hypotheses += pa.hypotheses;
  t.waypoints += pa.waypoints;
  t.offroad += pa.offroad;
  t.outside += pa.outside;
  t.all_waypoints += pa.hypotheses * agent.steps;
}

void merge(OffroadRate& r, const Tally& t) {
  r.hypotheses += t.hypotheses;
  r.waypoints += t.waypoints;
  r.offroad_waypoints += t.offroad;
  r.obstacle_waypoints += t.obstacle;
  r.outside_waypoints += t.outside;
  for (std::size_t s = 0; s < t.step_waypoints.size(); ++s) {
    r.step_waypoints[s] += t.step_waypoints[s];
    r.step_offroad[s] += t.step_offroad[s];
  }
}

void finish_rate(OffroadRate& r, std::size_t all_waypoints) {
  r.rate = r.waypoints ? static_cast<double>(r.offroad_waypoints) / static_cast<double>(r.waypoints) : 0.0;
  r.outside_map_rate = all_waypoints ? static_cast<double>(r.outside_waypoints) / static_cast<double>(all_waypoints) : 0.0;
}

}  // namespace

OffroadRate offroad_rate(const PredictionsView& predictions, const std::vector<std::uint8_t>& flags, std::size_t k,
                         Unmapped unmapped) {
  if (flags.size() != predictions.waypoints.size())
    throw FeasibilityError("offroad_rate: " + std::to_string(flags.size()) + " flags for " +
                           std::to_string(predictions.waypoints.size()) + " waypoints");
  OffroadRate r = empty_rate(predictions, k, unmapped);
  Tally tally(r.step_waypoints.size());
  std::vector<std::size_t> top;
  for (std::size_t a = 0; a < r.agents; ++a) {
    const AgentPrediction& agent = predictions.agents[a];
    most_confident(agent, k, top);
    AgentOffroad& pa = r.per_agent[a];
    pa.hypotheses = top.size();
    for (std::size_t h : top) tally_hypothesis(flags.data() + agent.offset + h * agent.steps, agent.steps, unmapped, pa, tally);
    finish_agent(agent, pa, tally);
  }
  merge(r, tally);
  finish_rate(r, tally.all_waypoints);
  return r;
}

namespace {

// Without obstacles: query only the counted hypotheses, straight from Predictions::waypoints into
// a small reused buffer, and tally as we go (no buffer the size of all waypoints). Agents
// [first, last) write their own per_agent entries.
void tally_range(const map::GridIndex& index, const PredictionsView& predictions, std::size_t k, std::size_t first,
                 std::size_t last, OffroadRate& r, Tally& tally) {
  std::vector<std::size_t> top;
  std::vector<std::uint8_t> flags(predictions.max_steps());
  const map::Box& extent = index.stats().map_extent;
  for (std::size_t a = first; a < last; ++a) {
    const AgentPrediction& agent = predictions.agents[a];
    most_confident(agent, k, top);
    AgentOffroad& pa = r.per_agent[a];
    pa.hypotheses = top.size();
    for (std::size_t h : top) {
      const Point* w = predictions.waypoints.data() + agent.offset + h * agent.steps;
      index.drivable(w, agent.steps, flags.data());
      for (std::size_t t = 0; t < agent.steps; ++t)
        flags[t] = flags[t] ? 0 : (extent.contains(w[t].x, w[t].y) ? kOffRoad : kOffRoad | kOutsideMap);
      tally_hypothesis(flags.data(), agent.steps, r.unmapped, pa, tally);
    }
    finish_agent(agent, pa, tally);
  }
}

}  // namespace

OffroadRate offroad_rate(const map::GridIndex& index, const PredictionsView& predictions, std::size_t k,
                         const CheckOptions& options) {
  if (options.obstacles && options.obstacles->stats().columns > 0)
    return offroad_rate(predictions, check_waypoints(index, predictions, options), k, options.unmapped);
  OffroadRate r = empty_rate(predictions, k, options.unmapped);
  const std::size_t h_max = r.step_waypoints.size();
  unsigned threads = options.threads ? options.threads : std::max(1u, std::thread::hardware_concurrency());
  threads = static_cast<unsigned>(std::min<std::size_t>(threads, std::max<std::size_t>(1, r.agents / 64)));
  std::vector<Tally> parts(threads, Tally(h_max));
  auto work = [&](unsigned i) {
    tally_range(index, predictions, k, r.agents * i / threads, r.agents * (i + 1) / threads, r, parts[i]);
  };
  if (threads == 1) {
    work(0);
  } else {
    std::vector<std::thread> pool;
    for (unsigned i = 1; i < threads; ++i) pool.emplace_back(work, i);
    work(0);
    for (std::thread& t : pool) t.join();
  }
  std::size_t all_waypoints = 0;
  for (const Tally& part : parts) {
    merge(r, part);
    all_waypoints += part.all_waypoints;
  }
  finish_rate(r, all_waypoints);
  return r;
}

namespace {

double step_error(const Point& p, const Point& g, const std::uint8_t* avail, std::size_t t) {
  // l5kit multiplies the difference by the availability before squaring.
  const double a = avail ? static_cast<double>(avail[t]) : 1.0;
  const double dx = (g.x - p.x) * a, dy = (g.y - p.y) * a;
  return dx * dx + dy * dy;
}

}  // namespace

double displacement_error_mean(const Point* hypothesis, const Point* truth, const std::uint8_t* avail,
                               std::size_t steps) {
  if (steps == 0) return 0.0;
  double sum = 0.0;
  for (std::size_t t = 0; t < steps; ++t) sum += std::sqrt(step_error(hypothesis[t], truth[t], avail, t));
  return sum / static_cast<double>(steps);
}

double displacement_error_final(const Point* hypothesis, const Point* truth, const std::uint8_t* avail,
                                std::size_t steps) {
  std::size_t last = steps;
  while (last > 0 && avail && !avail[last - 1]) --last;
  if (last == 0) return 0.0;
  return std::sqrt(step_error(hypothesis[last - 1], truth[last - 1], avail, last - 1));
}

double neg_multi_log_likelihood(const Point* hypotheses, const double* confidences, std::size_t count,
                                const Point* truth, const std::uint8_t* avail, std::size_t steps) {
  // error_k = log c_k - 1/2 sum_t |(g_t - p_kt) avail_t|^2; nll = -logsumexp_k error_k.
  double max_value = -std::numeric_limits<double>::infinity();
  std::vector<double> e(count);
  for (std::size_t k = 0; k < count; ++k) {
    double sq = 0.0;
    for (std::size_t t = 0; t < steps; ++t) sq += step_error(hypotheses[k * steps + t], truth[t], avail, t);
    e[k] = (confidences[k] > 0.0 ? std::log(confidences[k]) : -std::numeric_limits<double>::infinity()) - 0.5 * sq;
    max_value = std::max(max_value, e[k]);
  }
  if (!std::isfinite(max_value)) return std::numeric_limits<double>::infinity();
  double sum = 0.0;
  for (double v : e) sum += std::exp(v - max_value);
  return -std::log(sum) - max_value;
}

std::vector<std::size_t> match_truth(const PredictionsView& predictions, const GroundTruthView& truth) {
  std::unordered_map<std::string, std::size_t> by_key;
  by_key.reserve(truth.agents.size());
  for (std::size_t i = 0; i < truth.agents.size(); ++i)
    by_key.emplace(truth.agents[i].scene_id + '\x1f' + truth.agents[i].agent_id, i);
  std::vector<std::size_t> match(predictions.agents.size());
  std::vector<std::uint8_t> used(truth.agents.size(), 0);
  for (std::size_t a = 0; a < predictions.agents.size(); ++a) {
    const AgentPrediction& p = predictions.agents[a];
    auto it = by_key.find(p.scene_id + '\x1f' + p.agent_id);
    if (it == by_key.end())
      throw FeasibilityError(predictions.source + ": line " + std::to_string(p.line) + ": scene '" + p.scene_id +
                             "' agent '" + p.agent_id + "' has no ground truth in " + truth.source);
    const AgentTruth& g = truth.agents[it->second];
    if (g.steps != p.steps)
      throw FeasibilityError(predictions.source + ": line " + std::to_string(p.line) + ": scene '" + p.scene_id +
                             "' agent '" + p.agent_id + "' has " + std::to_string(p.steps) + " steps but " +
                             std::to_string(g.steps) + " in " + truth.source + " (line " + std::to_string(g.line) +
                             ")");
    match[a] = it->second;
    used[it->second] = 1;
  }
  for (std::size_t i = 0; i < truth.agents.size(); ++i)
    if (!used[i])
      throw FeasibilityError(truth.source + ": line " + std::to_string(truth.agents[i].line) + ": scene '" +
                             truth.agents[i].scene_id + "' agent '" + truth.agents[i].agent_id +
                             "' has no prediction in " + predictions.source);
  return match;
}

DisplacementMetrics displacement_metrics(const PredictionsView& predictions, const GroundTruthView& truth,
                                         const std::vector<std::size_t>& match, std::size_t k) {
  DisplacementMetrics m;
  m.k = k;
  m.agents = predictions.agents.size();
  std::vector<std::size_t> top;
  double ade_sum = 0.0, fde_sum = 0.0;
  for (std::size_t a = 0; a < m.agents; ++a) {
    const AgentPrediction& p = predictions.agents[a];
    const AgentTruth& g = truth.agents[match[a]];
    const Point* gt = truth.waypoints.data() + g.offset;
    const std::uint8_t* avail = truth.avail.data() + g.offset;
    most_confident(p, k, top);
    double best_ade = std::numeric_limits<double>::infinity(), best_fde = best_ade;
    for (std::size_t h : top) {
      const Point* w = predictions.hypothesis(a, h);
      best_ade = std::min(best_ade, displacement_error_mean(w, gt, avail, p.steps));
      best_fde = std::min(best_fde, displacement_error_final(w, gt, avail, p.steps));
    }
    if (!top.empty()) {
      ade_sum += best_ade;
      fde_sum += best_fde;
    }
  }
  if (m.agents) {
    m.min_ade = ade_sum / static_cast<double>(m.agents);
    m.min_fde = fde_sum / static_cast<double>(m.agents);
  }
  return m;
}

double mean_neg_multi_log_likelihood(const PredictionsView& predictions, const GroundTruthView& truth,
                                     const std::vector<std::size_t>& match) {
  if (predictions.agents.empty()) return 0.0;
  if (predictions.ranked_only) return std::numeric_limits<double>::quiet_NaN();  // no likelihood in a rank
  double sum = 0.0;
  for (std::size_t a = 0; a < predictions.agents.size(); ++a) {
    const AgentPrediction& p = predictions.agents[a];
    const AgentTruth& g = truth.agents[match[a]];
    sum += neg_multi_log_likelihood(predictions.waypoints.data() + p.offset, p.confidences.data(), p.hypotheses(),
                                    truth.waypoints.data() + g.offset, truth.avail.data() + g.offset, p.steps);
  }
  return sum / static_cast<double>(predictions.agents.size());
}

Evaluation evaluate(const map::GridIndex& index, const PredictionsView& predictions, const GroundTruthView& truth,
                    const std::vector<std::size_t>& ks, const CheckOptions& options) {
  return evaluate(check_waypoints(index, predictions, options), predictions, truth, ks, options.unmapped);
}

void evaluation_json(json::Writer& out, const Evaluation& e, std::size_t samples) {
  out.field("samples", samples);
  for (const MetricsAtK& m : e.at_k) out.field("minADE_" + std::to_string(m.displacement.k), m.displacement.min_ade);
  for (const MetricsAtK& m : e.at_k) out.field("minFDE_" + std::to_string(m.displacement.k), m.displacement.min_fde);
  for (const MetricsAtK& m : e.at_k) out.field("offroad_rate_" + std::to_string(m.displacement.k), m.offroad.rate);
  for (const MetricsAtK& m : e.at_k)
    out.field("outside_map_rate_" + std::to_string(m.displacement.k), m.offroad.outside_map_rate);
  if (!e.at_k.empty()) out.field("outside_map_rate", e.at_k.back().offroad.outside_map_rate);
  out.field("nll", e.neg_multi_log_likelihood);
}

Evaluation evaluate(const std::vector<std::uint8_t>& flags, const PredictionsView& predictions,
                    const GroundTruthView& truth,
                    const std::vector<std::size_t>& ks, Unmapped unmapped) {
  const std::vector<std::size_t> match = match_truth(predictions, truth);
  Evaluation e;
  e.agents = predictions.agents.size();
  e.hypotheses = predictions.hypothesis_count();
  for (std::size_t k : ks)
    e.at_k.push_back(
        {offroad_rate(predictions, flags, k, unmapped), displacement_metrics(predictions, truth, match, k)});
  e.neg_multi_log_likelihood = mean_neg_multi_log_likelihood(predictions, truth, match);
  return e;
}

}  // namespace catf::feasibility
