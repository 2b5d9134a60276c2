// The agents stationary at t as obstacles for an evaluation's collision checks (internal):
// catf feasibility's inputs (dataset/feasibility_inputs.h) built from the source's recordings,
// since a sample's features hold 1 s of history and an obstacle has stood still for 10 s.
#pragma once

#include <vector>

#include "catf/feasibility/predictions.h"
#include "catf/feasibility/report.h"
#include "catf/map/grid_index.h"
#include "catf/predictor/sample_source.h"

namespace catf::predictor::internal {

// Into `agents` (one per predicted agent, as predictor::agents_at_t gives them from the
// features): each agent that a track matches at t as catf feasibility sees it (its box's real
// extents, its own place, its scene and the stationary boxes its collision test skips).
// Returns the scenes' stationary agents; scene 0 is empty, for the agents no recording matched
// (their collision test finds nothing). Predictions are named RECORDING@FRAME, as evaluate
// names them.
std::vector<feasibility::StationaryAgents> stationary_scenes(const SampleSource& source,
                                                             const feasibility::Predictions& predictions,
                                                             const std::vector<const map::GridIndex*>& maps,
                                                             std::vector<feasibility::AgentAtT>& agents);

}  // namespace catf::predictor::internal
