// Recordings as the feasibility report's inputs: each predicted agent's state at t, and the
// agents that are stationary at t as obstacles (catf/feasibility/report.h).
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "catf/dataset/tracks.h"
#include "catf/feasibility/report.h"
#include "catf/map/grid_index.h"

namespace catf::dataset {

struct FeasibilityInputs {
  std::vector<feasibility::AgentAtT> agents;         // one per predicted agent
  std::vector<feasibility::StationaryAgents> scenes;  // one per (recording, frame) predicted
  std::size_t agents_with_track = 0;
  std::size_t stationary_agents = 0;  // over all scenes
};

// A footprint for tracks without extents (length or width 0): a mid-size car, metres.
inline constexpr double kDefaultLength = 4.5, kDefaultWidth = 1.8;
// An agent's own place (AgentAtT::own_place): its footprints over this many seconds up to t.
inline constexpr double kOwnPlaceSeconds = 1.0;

// Which agents at t are obstacles for the others: slower than `stationary_speed` (m/s) and either
// so for the last `stationary_for` seconds (observed at every frame) or off the map's road.
// A queue's cars are no obstacles for each other: an agent itself slower than `stationary_speed`
// at t skips the obstacles on the road of the queue it stands in (AgentAtT::skip;
// StationaryAgents::in_line_with: within `queue_lateral` m of its axis, each within `queue_gap`
// m of the next), since they move before or after it does. Without this, a queue that stood
// `stationary_for` seconds and then moves up collides in the recorded futures
// (docs/feasibility.md). queue_lateral 0 turns it off.
struct ObstacleOptions {
  double stationary_speed = 0.5;
  double stationary_for = 10.0;
  double queue_lateral = 1.5;
  double queue_gap = 20.0;
};

// A scene id "RECORDING@FRAME" split at its last '@' (FRAME an integer, the file's frame number),
// or none when it is not of that form.
struct SceneFrame {
  std::string recording;
  std::int64_t frame = 0;
};
std::optional<SceneFrame> split_scene_frame(const std::string& scene);

// Matches each predicted agent to a track at t. A prediction's scene_id is "RECORDING@FRAME"
// (catf eval --pred-out: FRAME the file's frame number, RECORDING a recording's scene_id or the
// tail of its file's path), or a recording's scene_id, at `frame_id` (the file's frame number;
// DataError when it is needed and not given). Agents without a track at t stay unknown (road
// test only). `index` (may be null) tells which stationary agents stand off the road.
FeasibilityInputs feasibility_inputs(const feasibility::PredictionsView& predictions,
                                     const std::vector<Recording>& recordings,
                                     std::optional<std::int64_t> frame_id = std::nullopt,
                                     const map::GridIndex* index = nullptr, const ObstacleOptions& obstacles = {});

}  // namespace catf::dataset
