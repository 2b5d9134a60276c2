// The page of catf view (and catf demo): a map, one recording's tracks, predictions and ground
// truth as one self-contained HTML file (cli/view/viewer.html with its data in it).
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "catf/dataset/tracks.h"
#include "catf/feasibility/predictions.h"
#include "catf/map/drivable_map.h"
#include "catf/map/grid_index.h"

namespace catf::cli {

struct ViewInputs {
  const map::GridIndex* index = nullptr;       // off-road waypoints, the extent without agents
  const map::DrivableMap* map = nullptr;       // the polygons drawn (none without it)
  const dataset::Recording* recording = nullptr;
  const feasibility::Predictions* predictions = nullptr;
  const feasibility::GroundTruth* truth = nullptr;
  // The local frame of predictions and truth whose scene id has no @FRAME, and the slider's
  // start; without it such predictions are drawn at every frame.
  std::optional<std::int64_t> frame;
};

struct ViewPage {
  std::string html;
  std::size_t polygons = 0, vertices = 0, tracks = 0, agents = 0;
};

// Only the polygons within 50 m of the agents and predictions are kept (the whole map without
// any), vertices closer than 0.1 m to the last kept one dropped, coordinates to 1 cm.
ViewPage view_page(const ViewInputs& inputs);

}  // namespace catf::cli
