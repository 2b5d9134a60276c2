// Choosing a model's K outputs from its M hypotheses by coverage (ModelConfig::mode_selection),
// with the stay hypothesis of stopped agents and per-agent confidences (internal, libtorch).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "nn/net.h"

namespace catf::predictor::internal {

struct CoverageOptions {
  std::vector<double> caps;              // per agent: D's cap in metres (<= 0: none)
  double temperature = 1.0;              // p = softmax(logits / temperature)
  std::vector<double> stay;              // per agent: the stay hypothesis's weight (empty or 0: none)
  std::vector<double> rank_confidences;  // empty: linear in the rank
  std::string confidences = "rank";      // ModelConfig::confidences
  std::vector<double> top_confidences;   // for "calibrated"
  std::vector<int> speed_class;          // per agent, for "calibrated" (stationary.h)
  std::vector<char> median;              // per agent: the first output is the mixture's median (empty: none)
};

// The options a model's configuration gives the agents of a batch: caps (merge_radius, or
// coverage_cap_moving for an agent moving at stationary_speed or faster at t), stay weights
// (stationary.h) and the confidences.
CoverageOptions coverage_options(const Batch& b, const ModelConfig& c);

// The K outputs of the M hypotheses, plus for an agent with a stay weight w the stay hypothesis
// (every waypoint at the origin) weighing w while the model's own weigh (1 - w) p: greedily, the
// hypothesis that most lowers sum_j p_j min_chosen D(chosen, j), D the mean displacement between
// two hypotheses capped at the agent's cap and p the softmax of the logits. The first output is
// so the best single guess under the mixture; for an agent flagged in options.median it is
// instead the mixture's per-step geometric median (weighted_median_trajectory), taken first, the
// others chosen around it. Confidences as options.confidences says; the mass
// of an output is the mixture's weight on the hypotheses nearest to it (uncapped D, ties to the
// earlier output). Returns (B, K, H, 2) in the order chosen and log-confidences (B, K).
NetOutput select_modes_by_coverage(const NetOutput& all, std::int64_t k, const CoverageOptions& options);
// One cap for every agent, or one per agent (caps.size() == B); rank confidences.
NetOutput select_modes_by_coverage(const NetOutput& all, std::int64_t k, double cap,
                                   const std::vector<double>& rank_confidences);
NetOutput select_modes_by_coverage(const NetOutput& all, std::int64_t k, const std::vector<double>& caps,
                                   const std::vector<double>& rank_confidences);
// At each of the H steps, the geometric median of the n hypotheses t (n x H x 2) under weights w
// (Weiszfeld's iterations from the weighted mean): out (H x 2).
void weighted_median_trajectory(const float* t, const std::vector<double>& w, std::int64_t n, std::int64_t H, float* out);
// Per agent of the batch: does it move at stationary_speed or faster at t?
std::vector<char> moving_at_t(const Batch& b, const ModelConfig& c);
// Each agent's coverage cap (coverage_options' caps), from moving_at_t's flags.
std::vector<double> coverage_caps(const std::vector<char>& moving, const ModelConfig& c);

// The confidences of K outputs of masses m (summing to 1) under options (rank, mass, calibrated),
// for an agent of speed class `speed_class`.
void output_confidences(const std::vector<double>& mass, const CoverageOptions& options, int speed_class, float* out);

}  // namespace catf::predictor::internal
