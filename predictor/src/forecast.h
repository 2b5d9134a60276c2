// Torch-free helpers shared by inference, training and the constant-velocity baseline.
#pragma once

#include <cstddef>
#include <vector>

#include "catf/predictor/features.h"
#include "catf/predictor/predictor.h"

namespace catf::predictor::internal {

// Agent-frame hypotheses (count x K x H x 2) and confidences (count x K) -> map-frame forecasts
// of the agents `rows` of f (all when rows is null).
std::vector<AgentForecast> forecasts_from(const Features& f, const std::vector<float>& xy, const std::vector<float>& conf,
                                          std::size_t modes, std::size_t steps,
                                          const std::vector<std::size_t>* rows = nullptr);

// The constant-velocity baseline in the agent frame: the last step's displacement repeated.
void constant_velocity(const Features& f, std::size_t steps, std::vector<float>& xy, std::vector<float>& conf);

// ModelConfig::rank_confidences from agent-frame hypotheses in their rank order (count x K x H x
// 2) and f's futures: for each rank t, (1 + the samples whose rank-t hypothesis has the lowest
// mean displacement over the available steps) / (samples + K), then made non-increasing by
// pooling adjacent violators. Throws PredictorError when no sample has a future step.
std::vector<double> rank_confidences(const Features& f, const std::vector<float>& xy, std::size_t modes, std::size_t steps);

// Which of sample i's `modes` hypotheses (agent frame, modes x steps x 2 at xy) has the lowest
// mean displacement from its future over the available steps; `modes` when none is available.
std::size_t closest_hypothesis(const Features& f, std::size_t i, const float* xy, std::size_t modes, std::size_t steps);

// ModelConfig::top_confidences from outputs in their rank order and their masses (count x K,
// ModelConfig::confidences "mass"): per speed class (the history speed, steps of dt seconds), in
// kConfidenceBins equal bins of the first output's mass, (1 + the samples whose first output is
// the closest) / (samples + 2), made non-decreasing in the mass.
std::vector<double> top_confidences(const Features& f, const std::vector<float>& xy, const std::vector<float>& mass,
                                    std::size_t modes, std::size_t steps, double dt);

}  // namespace catf::predictor::internal
