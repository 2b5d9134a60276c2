// The paper's metrics of forecasts against the features' futures: minADE_K, minFDE_K (eqs. 10-11),
// the off-road rate r_o,K (eq. 12, exact from the grid index) and l5kit's NLL, computed by the
// feasibility part (feasibility::evaluate, the one evaluation path), each agent on its own map.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "catf/feasibility/metrics.h"
#include "catf/map/grid_index.h"
#include "catf/predictor/features.h"
#include "catf/predictor/predictor.h"

namespace catf::predictor {

struct Metrics {
  std::size_t samples = 0;
  std::vector<std::size_t> ks;
  std::vector<double> min_ade, min_fde, offroad_rate;  // one per k
  double nll = 0.0;
  // L_o of eq. 7 over every hypothesis: the mean over trajectories of exp(off-road steps), and
  // the mean count of off-road steps itself (eq. 7's mean is dominated by a few trajectories far
  // off the road: one with 25 off-road steps weighs e^25).
  double offroad_exact = 0.0, offroad_count = 0.0;
  feasibility::Evaluation evaluation;  // everything the feasibility part computed

  double ade(std::size_t k) const;  // the value at k (NaN when k was not asked for)
  double fde(std::size_t k) const;
  double offroad(std::size_t k) const;
  // {feasibility::evaluation_json, "offroad_exact":..,"offroad_count":..}, as a value into `out`
  // or alone.
  void json(catf::json::Writer& out) const;
  std::string json() const;
};

// forecasts[i] is for the agent i of `truth` (same order, as Predictor::predict returns them);
// maps[m] is the index of map id m. ks are capped by the hypotheses given.
Metrics evaluate(const std::vector<AgentForecast>& forecasts, const Features& truth,
                 const std::vector<const map::GridIndex*>& maps, const std::vector<std::size_t>& ks = {1, 3, 6});

}  // namespace catf::predictor
