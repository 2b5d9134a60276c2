// Stopped agents (internal): how fast an agent moves by its history, and the weight of its "stay"
// hypothesis (ModelConfig::stay_probabilities). No libtorch: plain arrays of the features' layout.
#pragma once

#include <cstddef>
#include <vector>

#include "catf/predictor/config.h"
#include "catf/predictor/features.h"

namespace catf::predictor::internal {

// An agent's speed at t as its observed history shows it: the distance from its oldest observed
// state to t (the agent frame's origin) over that time. A few centimetres of position jitter,
// or a velocity whose sign flipped with the heading, barely move it; |v| at t when t is its only
// observed state. `states`: tokens x kStateSize (features.h), t last.
double history_speed(const float* states, int tokens, double dt);

// The bin of kStayBinEnds a speed falls in, or -1 when it is at the last end or faster.
int stay_bin(double speed);

// The entry of ModelConfig::stay_probabilities for a speed and place: the speed's bin, among the
// second kStayBinEnds.size() entries when the agent is off the road; -1 when it moves.
int stay_entry(double speed, bool off_road);

// The speed class of ModelConfig::top_confidences (kConfidenceSpeedEnds).
int speed_class(double speed);

// history_speed of each of `agents` agents (history: agents x tokens x kStateSize).
std::vector<double> history_speeds(const float* history, std::size_t agents, int tokens, double dt);

// Each agent's stay weight from its history speed: its entry of stay_probabilities, 0 when it
// moves or the model has none. `off_road`: one per agent, or null (on the road).
std::vector<double> stay_weights(const std::vector<double>& speeds, const std::uint8_t* off_road, const ModelConfig& c);

// Did the agent stay put: every available future step within `radius` metres of where it was at t?
bool stayed(const Features& f, std::size_t i, double radius = 1.0);

// A copy of the features with every observed history position moved by Gaussian noise of
// `sigma` metres per axis (drawn from `seed`), as onboard perception's jitter moves them; the
// present stays the origin of the agent frame, so only the past moves.
Features with_jitter(const Features& f, double sigma, std::uint64_t seed);

// ModelConfig::stay_probabilities measured on features with futures: per speed bin, on the road
// and off it (Features::off_road), the share of the agents that stayed, Laplace-smoothed (a bin
// without samples gets 0.5).
std::vector<double> measure_stay_probabilities(const Features& f, double dt);

}  // namespace catf::predictor::internal
