// The one evaluation of forecasts against the features' futures, for catf eval, catf calibrate,
// training's validation and Python's Predictor.evaluate: the paper's minADE_K, minFDE_K (eqs.
// 10-11), the off-road rate r_o,K (eq. 12, exact from the grid index) and l5kit's NLL, computed
// by the feasibility part (feasibility::evaluate), each agent on its own map; optionally after
// the hypothesis filter, and with the report by agent (moving, parked, parked off the map, the
// confidences' reliability, kinematic rates) that catf eval prints.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "catf/common/json.h"
#include "catf/feasibility/feasibility.h"
#include "catf/feasibility/filter.h"
#include "catf/feasibility/metrics.h"
#include "catf/feasibility/plausibility.h"
#include "catf/map/grid_index.h"
#include "catf/predictor/agent_metrics.h"
#include "catf/predictor/features.h"
#include "catf/predictor/predictor.h"
#include "catf/predictor/sample_source.h"

namespace catf::predictor {

struct EvaluateOptions {
  std::vector<std::size_t> ks = {1, 3, 6};  // capped by the hypotheses given
  const feasibility::FilterOptions* filter = nullptr;  // reweight the hypotheses first (catf eval --filter)
  feasibility::CheckOptions checks;                    // how waypoints outside a map's extent count
  // The report by agent (AgentMetrics, kinematic rates, the positions' plausibility); training's
  // validation, run every epoch, leaves it out.
  bool by_agent = true;
  // Where the features came from: with it, the agents that stand still at t in its recordings
  // (for 10 s, or off the road) are obstacles for the collision checks, the report's and the
  // filter's (where its collision weight asks). Its recordings are read again for that.
  const SampleSource* source = nullptr;
  // ModelConfig::confidence_adapt for this evaluation: < 0 the model's (evaluate(model, ...);
  // off for forecasts given), 0 off.
  double confidence_adapt = -1.0;
};

struct Metrics {
  std::size_t samples = 0;
  std::vector<std::size_t> ks;
  std::vector<double> min_ade, min_fde, offroad_rate;  // one per k, after the filter
  double nll = 0.0;
  // L_o of eq. 7 over every hypothesis: the mean over trajectories of exp(off-road steps), and
  // the mean count of off-road steps itself (eq. 7's mean is dominated by a few trajectories far
  // off the road: one with 25 off-road steps weighs e^25).
  double offroad_exact = 0.0, offroad_count = 0.0;
  feasibility::Evaluation evaluation;  // everything the feasibility part computed, after the filter
  feasibility::Evaluation before;      // the same before it (== evaluation without a filter)
  // With EvaluateOptions::by_agent, after the filter: moving, parked and parked-off-map samples;
  // the fraction of the K = 1, 3, 6 most confident hypotheses that break a kinematic limit from
  // each sample's state at t; the samples' positions at t against their maps.
  AgentMetrics agents;
  feasibility::FeasibilityReport kinematics;  // and, with EvaluateOptions::source, collision rates
  bool collisions_checked = false;            // a source was given and some agent matched a track
  feasibility::Plausibility plausible;

  double ade(std::size_t k) const;  // the value at k (NaN when k was not asked for)
  double fde(std::size_t k) const;
  double offroad(std::size_t k) const;
  // Training's summary: {feasibility::evaluation_json, "offroad_exact":..,"offroad_count":..}, as
  // a value into `out` or alone.
  void json(catf::json::Writer& out) const;
  std::string json() const;
  // catf eval --json's fields, written into the object open in `out`: "samples":..,"minADE_1":..,
  // .., "nll":.. (evaluation_json), the groups' "{moving,parked,parked_off_map,moving_off_map}_
  // {samples,minADE_1,minADE_6,minFDE_1,minFDE_6,offroad_rate_3,stay_rate,drift_m}",
  // "confidence_ece", "confidence_reliability", "kinematic_rate_K", "collision_rate_K" (null
  // unless collisions_checked) and the plausibility's shares.
  void report_json(catf::json::Writer& out) const;
};

struct Evaluation {
  Metrics metrics;
  // The forecasts' first `future` steps of the features' spec (filtered when asked), and the
  // features' futures; each sample named RECORDING@FRAME (a benchmark case: its case's scene, as
  // a submission names it), so that catf metrics matches them one to one.
  feasibility::Predictions predictions;
  feasibility::GroundTruth truth;
  double predict_s = 0.0;  // the model's time (evaluate(model, ...) only)
};

// forecasts[i] is for the agent i of `features` (same order, as Predictor::predict returns them);
// maps[m] is the index of map id m. Throws PredictorError on a count mismatch, features without
// a future, or a map id without an index.
Evaluation evaluate(const std::vector<AgentForecast>& forecasts, const Features& features,
                    const std::vector<const map::GridIndex*>& maps, const EvaluateOptions& options = {});
// The model's forecasts of the features, evaluated.
Evaluation evaluate(const Predictor& model, const Features& features, const std::vector<const map::GridIndex*>& maps,
                    const EvaluateOptions& options = {});

}  // namespace catf::predictor
