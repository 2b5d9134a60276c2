#include "catf/predictor/evaluate.h"

#include <chrono>
#include <cmath>
#include <limits>
#include <unordered_set>

#include "catf/feasibility/interpret.h"
#include "catf/feasibility/losses.h"
#include "catf/feasibility/report.h"
#include "obstacles.h"
#include "online_confidence.h"

namespace catf::predictor {

namespace {

double at(const std::vector<std::size_t>& ks, const std::vector<double>& v, std::size_t k) {
  for (std::size_t i = 0; i < ks.size(); ++i)
    if (ks[i] == k) return v[i];
  return std::numeric_limits<double>::quiet_NaN();
}

// One agent appears in many samples: each sample is named by its frame too (RECORDING@FRAME),
// so that predictions and truth match one to one. A benchmark case's agent is sampled once, at
// frame 10: it is named by its case's scene, as a submission names it. A name that repeats (a
// recording listed twice) gets "#ROW" so that every sample still has its own.
void name_samples(const Features& f, feasibility::Predictions& p, feasibility::GroundTruth& g) {
  std::unordered_set<std::string> seen;
  for (std::size_t i = 0; i < f.count; ++i) {
    const std::string& scene = f.scene_id[i];
    const bool is_case = f.frame_id[i] == feasibility::kCasePresentFrame && !feasibility::case_of_scene(scene).empty();
    std::string key = is_case ? scene.substr(scene.rfind('/') + 1) : scene + "@" + std::to_string(f.frame_id[i]);
    if (!seen.insert(key + '\x1f' + f.agent_id[i]).second) key += "#" + std::to_string(i);
    p.agents[i].scene_id = key;
    g.agents[i].scene_id = key;
  }
}

// Eq. 7 over every hypothesis, from the exact index (not a metric of the paper's table).
void offroad_loss(const feasibility::Predictions& p, const std::vector<std::uint16_t>& agent_map,
                  const std::vector<const map::GridIndex*>& maps, Metrics& m) {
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
}

// The report by agent, after the filter; collisions with `scenes`' stationary agents (none
// without a source: the features hold 1 s of history, not the 10 s that makes a stopped car an
// obstacle).
void by_agent(const Features& f, const Evaluation& e, const std::vector<std::uint16_t>& agent_map,
              const std::vector<const map::GridIndex*>& maps, const std::vector<feasibility::AgentAtT>& at_t,
              const std::vector<feasibility::StationaryAgents>& scenes, Metrics& m) {
  m.agents = agent_metrics(f, e.predictions, maps);
  const std::vector<std::uint8_t> none(e.predictions.waypoints.size(), 0);  // the road is evaluate's
  const std::vector<std::uint8_t> h = feasibility::check_hypotheses(e.predictions, none, at_t, scenes, {});
  m.kinematics = feasibility::feasibility_report(e.predictions, none, h, {1, 3, 6});
  std::vector<std::vector<map::Point>> positions(maps.size());  // the samples' positions, by map
  for (std::size_t i = 0; i < f.count; ++i) positions[agent_map[i]].push_back({f.pose[3 * i], f.pose[3 * i + 1]});
  for (std::size_t k = 0; k < maps.size(); ++k)
    if (!positions[k].empty()) m.plausible += feasibility::plausibility(*maps[k], positions[k]);
}

}  // namespace

double Metrics::ade(std::size_t k) const { return at(ks, min_ade, k); }
double Metrics::fde(std::size_t k) const { return at(ks, min_fde, k); }
double Metrics::offroad(std::size_t k) const { return at(ks, offroad_rate, k); }

Evaluation evaluate(const std::vector<AgentForecast>& forecasts, const Features& features,
                    const std::vector<const map::GridIndex*>& maps, const EvaluateOptions& options) {
  if (forecasts.size() != features.count) throw PredictorError("evaluate: forecasts and features differ in count");
  if (features.spec.future <= 0) throw PredictorError("evaluate: the features have no future");
  std::vector<std::uint16_t> agent_map = features.map_id;
  agent_map.resize(features.count, 0);
  for (std::uint16_t m : agent_map)
    if (m >= maps.size() || !maps[m]) throw PredictorError("evaluate: no grid index for map " + std::to_string(m));
  Evaluation e;
  // The first H steps of each hypothesis, H the features' horizon (--future may shorten it).
  e.predictions = feasibility::first_steps(to_predictions(forecasts), static_cast<std::size_t>(features.spec.future));
  e.truth = to_ground_truth(features);
  name_samples(features, e.predictions, e.truth);
  internal::adapt_confidences(features, e.predictions, options.confidence_adapt);
  Metrics& m = e.metrics;
  m.ks = options.ks;
  m.samples = features.count;
  const std::vector<std::uint8_t> flags = feasibility::check_waypoints(maps, agent_map, e.predictions, options.checks);
  m.before = feasibility::evaluate(flags, e.predictions, e.truth, m.ks, options.checks.unmapped);
  m.evaluation = m.before;
  const bool checks = options.filter || options.by_agent;
  std::vector<feasibility::AgentAtT> at_t = checks ? agents_at_t(features) : std::vector<feasibility::AgentAtT>{};
  std::vector<feasibility::StationaryAgents> scenes;
  if (checks && options.source) scenes = internal::stationary_scenes(*options.source, e.predictions, maps, at_t);
  m.collisions_checked = scenes.size() > 1;  // some agent matched a track (scene 0 is none)
  if (options.filter) {
    feasibility::FilterContext context;
    context.maps = maps;
    context.agent_map = agent_map;
    context.agents = at_t;
    context.scenes = scenes;
    e.predictions = feasibility::filter_with_checks(e.predictions, flags, context, *options.filter);
    const std::vector<std::uint8_t> after = feasibility::check_waypoints(maps, agent_map, e.predictions, options.checks);
    m.evaluation = feasibility::evaluate(after, e.predictions, e.truth, m.ks, options.checks.unmapped);
  }
  for (const feasibility::MetricsAtK& k : m.evaluation.at_k) {
    m.min_ade.push_back(k.displacement.min_ade);
    m.min_fde.push_back(k.displacement.min_fde);
    m.offroad_rate.push_back(k.offroad.rate);
  }
  m.nll = m.evaluation.neg_multi_log_likelihood;
  offroad_loss(e.predictions, agent_map, maps, m);
  if (options.by_agent) by_agent(features, e, agent_map, maps, at_t, scenes, m);
  return e;
}

Evaluation evaluate(const Predictor& model, const Features& features, const std::vector<const map::GridIndex*>& maps,
                    const EvaluateOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const std::vector<AgentForecast> forecasts = model.predict(features);
  const double predict_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EvaluateOptions o = options;
  if (o.confidence_adapt < 0.0) o.confidence_adapt = model.config().confidence_adapt;
  Evaluation e = evaluate(forecasts, features, maps, o);
  e.predict_s = predict_s;
  return e;
}

}  // namespace catf::predictor
