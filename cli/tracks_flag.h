// Reading what --tracks names (with --tracks-format), checked against the map it is used with.
#pragma once


#include <string>
#include <vector>

#include "args.h"
#include "catf/dataset/feasibility_inputs.h"
#include "catf/dataset/readers.h"
#include "catf/dataset/tracks.h"
#include "catf/feasibility/plausibility.h"
#include "catf/feasibility/report.h"
#include "catf/map/grid_index.h"

namespace catf::cli {

// --tracks-format (Auto when absent); an unknown name is a UsageError.
dataset::TrackFormat tracks_format_flag(const Args& args);

// Reads --tracks. With an index, checks the observed positions against it (feasibility/
// plausibility.h) and warns on stderr (the command goes on) when too many lie outside the map's
// extent or off its road: the tracks are probably from another map or in another frame. The
// counts go to `check` when given.
std::vector<dataset::Recording> read_tracks_flag(const Args& args, const map::GridIndex* index,
                                                feasibility::Plausibility* check = nullptr);

// With --tracks (and --frame, for predictions whose scene_id has no @FRAME): each predicted
// agent's state at t, own place and the stationary agents (catf/dataset/feasibility_inputs.h);
// a warning when no agent has a track at t. Without --tracks: every agent unknown.
dataset::FeasibilityInputs tracks_inputs(const Args& args, const feasibility::Predictions& predictions,
                                         const map::GridIndex& index, const dataset::ObstacleOptions& obstacles = {});

// The road (options.road), kinematic and collision checks of the predictions against --tracks
// (tracks_inputs), as catf feasibility reports them for K = 1, 3, 6.
feasibility::FeasibilityReport feasibility_checks(const Args& args, const feasibility::Predictions& predictions,
                                                  const map::GridIndex& index,
                                                  const feasibility::FeasibilityOptions& options,
                                                  const dataset::ObstacleOptions& obstacles = {});

}  // namespace catf::cli

