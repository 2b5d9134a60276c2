#include "catf/predictor/evaluate.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "catf/feasibility/feasibility.h"
#include "catf/feasibility/losses.h"
#include "catf/feasibility/metrics.h"

namespace catf::predictor {

namespace {

double at(const std::vector<std::size_t>& ks, const std::vector<double>& v, std::size_t k) {
  for (std::size_t i = 0; i < ks.size(); ++i)
    if (ks[i] == k) return v[i];
  return std::numeric_limits<double>::quiet_NaN();
}

}  // namespace

double Metrics::ade(std::size_t k) const { return at(ks, min_ade, k); }
double Metrics::fde(std::size_t k) const { return at(ks, min_fde, k); }
double Metrics::offroad(std::size_t k) const { return at(ks, offroad_rate, k); }

void Metrics::json(catf::json::Writer& out) const {
  out.begin_object();
  feasibility::evaluation_json(out, evaluation, samples);
  out.field("offroad_exact", offroad_exact).field("offroad_count", offroad_count).end_object();
}

std::string Metrics::json() const {
  catf::json::Writer out;
  json(out);
  return out.take();
}

Metrics evaluate(const std::vector<AgentForecast>& forecasts, const Features& truth,
                 const std::vector<const map::GridIndex*>& maps, const std::vector<std::size_t>& ks) {
  if (forecasts.size() != truth.count) throw PredictorError("evaluate: forecasts and features differ in count");
  if (truth.spec.future <= 0) throw PredictorError("evaluate: the features have no future");
  // The feasibility part's evaluation, each agent on its own map; samples keyed by their frame
  // too, since one agent appears at many frames.
  feasibility::Predictions p = to_predictions(forecasts);
  feasibility::GroundTruth g = to_ground_truth(truth);
  for (std::size_t i = 0; i < truth.count; ++i) {
    const std::string key = truth.scene_id[i] + "@" + std::to_string(truth.frame_id[i]) + "#" + std::to_string(i);
    p.agents[i].scene_id = key;
    g.agents[i].scene_id = key;
  }
  std::vector<std::uint16_t> agent_map = truth.map_id;
  agent_map.resize(truth.count, 0);
  for (std::uint16_t m : agent_map)
    if (m >= maps.size() || !maps[m]) throw PredictorError("evaluate: no grid index for map " + std::to_string(m));
  Metrics m;
  m.ks = ks;
  m.samples = truth.count;
  m.evaluation = feasibility::evaluate(feasibility::check_waypoints(maps, agent_map, p), p, g, ks);
  for (const feasibility::MetricsAtK& at : m.evaluation.at_k) {
    m.min_ade.push_back(at.displacement.min_ade);
    m.min_fde.push_back(at.displacement.min_fde);
    m.offroad_rate.push_back(at.offroad.rate);
  }
  m.nll = m.evaluation.neg_multi_log_likelihood;
  // Eq. 7 over every hypothesis, from the exact index (not a metric of the paper's table).
  std::size_t trajectories = 0;
  for (std::size_t i = 0; i < p.agents.size(); ++i) {
    const feasibility::AgentPrediction& a = p.agents[i];
    std::vector<double> lo(a.hypotheses());
    feasibility::offroad_loss_exact(*maps[agent_map[i]], p.waypoints.data() + a.offset, a.hypotheses(), a.steps, lo.data());
    for (double v : lo) {
      m.offroad_exact += v;
      m.offroad_count += std::log(v);
    }
    trajectories += a.hypotheses();
  }
  if (trajectories) {
    m.offroad_exact /= static_cast<double>(trajectories);
    m.offroad_count /= static_cast<double>(trajectories);
  }
  return m;
}

}  // namespace catf::predictor
