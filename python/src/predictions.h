// Predictions held in numpy: (N, K, T, 2) trajectories read in place as the waypoints of N agents
// with K hypotheses of T steps each, and (N, K) confidences; what offroad_rate, filter and
// metrics hand to catf::feasibility as a PredictionsView.
#pragma once

#include <vector>

#include "arrays.h"
#include "catf/feasibility/feasibility.h"
#include "catf/feasibility/predictions.h"

namespace catf::python {

struct ArrayPredictions {
  Doubles trajectories, confidences;  // held: the view points into them
  std::size_t agents = 0, hypotheses = 0, steps = 0;
  std::vector<feasibility::AgentPrediction> meta;

  feasibility::PredictionsView view() const;
};

// Checks shapes, finite coordinates, finite confidences >= 0 (ValueError otherwise). With ids,
// agent i is named str(i) (for matching ground truth).
ArrayPredictions array_predictions(const py::handle& trajectories, const py::handle& confidences, bool ids = false);

// "count" | "exclude" (ValueError otherwise).
feasibility::Unmapped unmapped_policy(const std::string& name);

}  // namespace catf::python
