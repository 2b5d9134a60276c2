// Metrics by how the agent moves, beside the paper's over every sample (evaluate.h): moving,
// parked and parked off the mapped road, and how well the most confident hypothesis's
// confidence is calibrated. Onboard perception sees mostly parked cars, and a predictor that lets
// them drift, or pulls a car parked in a lot onto the road, fails there first.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "catf/feasibility/predictions.h"
#include "catf/map/grid_index.h"
#include "catf/predictor/features.h"

namespace catf::predictor {

// Parked: slower than kParkedSpeed at t (the track's own velocity) and, truly, within
// kParkedDisplacement of where it was at the horizon's last step. Off the map: its position at t
// is not drivable on its map.
inline constexpr double kParkedSpeed = 0.5;         // m/s
inline constexpr double kParkedDisplacement = 1.0;  // m
inline constexpr double kStayRadius = 2.0;          // m: a parked car's top hypothesis "stays" ending within it

struct GroupMetrics {
  std::size_t samples = 0;
  double min_ade_1 = 0.0, min_ade_6 = 0.0, min_fde_1 = 0.0, min_fde_6 = 0.0;
  double offroad_rate_3 = 0.0;  // eq. 12 over the 3 most confident (outside the extent counts)
  double stay_rate = 0.0;       // most confident hypothesis ends within kStayRadius of the position at t
  double drift_m = 0.0;         // mean distance of its end from the position at t
};

struct ReliabilityBin {
  std::size_t samples = 0;
  double confidence = 0.0;  // mean confidence of the most confident hypothesis
  double closest = 0.0;     // share whose most confident hypothesis has the lowest ADE of the K
};

struct AgentMetrics {
  // Off-map parked cars are among the parked too, off-map moving ones among the moving: a car
  // driving through a lot or a driveway that the map lacks.
  GroupMetrics moving, parked, parked_off_map, moving_off_map;
  // The most confident hypothesis's confidence against how often it is the closest, in
  // kReliabilityBins equal bins of [0, 1]; ECE = sum over bins of samples / all x |confidence - closest|.
  std::vector<ReliabilityBin> reliability;
  double confidence_ece = 0.0;
};
inline constexpr int kReliabilityBins = 10;

// `predictions` are for the agents of `features` in order (map frame, as Predictor::predict and
// to_predictions give them), maps[m] the index of map id m.
AgentMetrics agent_metrics(const Features& features, const feasibility::Predictions& predictions,
                           const std::vector<const map::GridIndex*>& maps);

// Per sample: 1 when its most confident hypothesis has the lowest ADE of them all over the
// available future steps (what confidence_ece counts), 0 when not, -1 without a future step.
std::vector<std::int8_t> top_is_closest(const Features& features, const feasibility::Predictions& predictions);

}  // namespace catf::predictor
