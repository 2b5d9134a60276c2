// Metrics of multi-modal predictions: the off-road rate r_o,K (Li & Yu eq. 12), minADE_K and
// minFDE_K (eqs. 10-11) and l5kit's neg_multi_log_likelihood.
//
// "The K most confident hypotheses" of an agent are its hypotheses sorted by confidence,
// descending, ties kept in file order; K is capped by the number the agent has.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "catf/common/json.h"
#include "catf/feasibility/feasibility.h"
#include "catf/feasibility/predictions.h"
#include "catf/map/grid_index.h"

namespace catf::feasibility {

// The indices of the agent's k most confident hypotheses, most confident first (k capped).
void most_confident(const AgentPrediction& agent, std::size_t k, std::vector<std::size_t>& out);

struct AgentOffroad {
  std::size_t hypotheses = 0;  // counted: min(K, given)
  std::size_t waypoints = 0;   // hypotheses x H (less those outside the map under Unmapped::Exclude)
  std::size_t offroad = 0;     // of those, infeasible
  std::size_t outside = 0;     // of the hypotheses' waypoints, outside the map's extent
};

struct OffroadRate {
  std::size_t k = 0;
  std::size_t k_used = 0;  // k, or fewer when no agent has k hypotheses: r_o of the K counted
  std::size_t agents = 0;
  std::size_t hypotheses = 0;          // counted over all agents: sum of min(K, given)
  std::size_t waypoints = 0;           // counted: sum of min(K, given) x H
  std::size_t offroad_waypoints = 0;   // of those, infeasible (not drivable, or hitting an obstacle)
  std::size_t obstacle_waypoints = 0;  // of those, the ones hitting an obstacle
  double rate = 0.0;                   // offroad_waypoints / waypoints; 0 when there are none
  Unmapped unmapped = Unmapped::Count;
  // Waypoints of the counted hypotheses outside the map's extent (counted in `waypoints` and
  // `offroad_waypoints` under Unmapped::Count, left out of both under Exclude), and their
  // fraction of all the counted hypotheses' waypoints.
  std::size_t outside_waypoints = 0;
  double outside_map_rate = 0.0;
  std::vector<AgentOffroad> per_agent;  // in Predictions::agents order
  // Per step (index t is step t+1) over the counted hypotheses of the agents that reach it.
  std::vector<std::size_t> step_waypoints, step_offroad;
};

// r_o,K from per-waypoint flags (check_waypoints): eq. 12, the fraction of the K·H waypoints of
// every agent's K most confident hypotheses that are infeasible, over all agents together.
OffroadRate offroad_rate(const PredictionsView& predictions, const std::vector<std::uint8_t>& flags, std::size_t k,
                         Unmapped unmapped = Unmapped::Count);
// The same, checking the waypoints first. Without obstacles it queries only the counted
// hypotheses, straight from Predictions::waypoints (no buffer the size of all waypoints), with
// the agents split over options.threads threads; with obstacles it checks every waypoint.
OffroadRate offroad_rate(const map::GridIndex& index, const PredictionsView& predictions, std::size_t k,
                         const CheckOptions& options = {});

// Per-agent primitives, l5kit's definitions. `truth` and `avail` have `steps` entries (avail may
// be null: all available); `hypotheses` holds count x steps waypoints, hypothesis-major. The
// error at an unavailable step counts as 0 and still counts in the mean over steps, as in l5kit.
double displacement_error_mean(const Point* hypothesis, const Point* truth, const std::uint8_t* avail,
                               std::size_t steps);   // ADE of one hypothesis
// FDE: at the truth's last available step (l5kit's final_displacement takes the last step
// whatever its availability, 0 when the truth ends early; catf measures where the truth ends).
// 0 when no step is available.
double displacement_error_final(const Point* hypothesis, const Point* truth, const std::uint8_t* avail,
                                std::size_t steps);
// -log sum_k c_k exp(-1/2 sum_t avail_t |p_kt - g_t|^2), with log-sum-exp; c_k = 0 contributes nothing.
double neg_multi_log_likelihood(const Point* hypotheses, const double* confidences, std::size_t count,
                                const Point* truth, const std::uint8_t* avail, std::size_t steps);

// For each prediction agent, its index in truth. Throws FeasibilityError naming both files if an
// agent of either has no counterpart in the other, or their H differ.
std::vector<std::size_t> match_truth(const PredictionsView& predictions, const GroundTruthView& truth);

struct DisplacementMetrics {
  std::size_t k = 0;
  std::size_t agents = 0;
  double min_ade = 0.0;  // mean over agents of min over the K most confident of ADE
  double min_fde = 0.0;
};

DisplacementMetrics displacement_metrics(const PredictionsView& predictions, const GroundTruthView& truth,
                                         const std::vector<std::size_t>& match, std::size_t k);
// Mean over agents of neg_multi_log_likelihood over all of each agent's hypotheses.
// NaN (JSON null) for ranked_only predictions: a rank is no likelihood.
double mean_neg_multi_log_likelihood(const PredictionsView& predictions, const GroundTruthView& truth,
                                     const std::vector<std::size_t>& match);

// Everything `catf metrics` prints: for each K, r_o,K, minADE_K and minFDE_K; and the NLL.
struct MetricsAtK {
  OffroadRate offroad;
  DisplacementMetrics displacement;
};
struct Evaluation {
  std::size_t agents = 0, hypotheses = 0;
  std::vector<MetricsAtK> at_k;
  double neg_multi_log_likelihood = 0.0;
};
Evaluation evaluate(const map::GridIndex& index, const PredictionsView& predictions, const GroundTruthView& truth,
                    const std::vector<std::size_t>& ks = {1, 3, 6}, const CheckOptions& options = {});
// The metrics' one JSON form, written into the object open in `out`: "samples":N,"minADE_1":..,
// "minADE_3":..,.., "minFDE_K":..,"offroad_rate_K":..,"outside_map_rate_K":..,"outside_map_rate":..
// (the largest K's), "nll":.. (json::Writer's numbers: shortest round trip, null when not finite).
void evaluation_json(json::Writer& out, const Evaluation& e, std::size_t samples);

// The same from the waypoints' flags (check_waypoints, on one map or several).
Evaluation evaluate(const std::vector<std::uint8_t>& flags, const PredictionsView& predictions,
                    const GroundTruthView& truth,
                    const std::vector<std::size_t>& ks = {1, 3, 6}, Unmapped unmapped = Unmapped::Count);

}  // namespace catf::feasibility
