// Internals of the raster: the cached map layer (OpenCV image) and its lane-boundary edges.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "catf/dataset/raster.h"

namespace catf::dataset {

struct LaneEdge {
  double ax, ay, bx, by;
  bool shared;  // the same edge (either direction) appears in another ring: a lane divider or seam
};

struct MapLayer::Impl {
  cv::Mat image;            // CV_8UC3, R G B
  double x0 = 0.0, y1 = 0.0;  // map coordinates of the centre of pixel (0, 0): x grows right, y up
  double resolution = 0.25;
  bool coarsened = false;
  double build_ms = 0.0;
  MapLayerOptions options;
  std::vector<LaneEdge> edges;
  map::Box mapped;          // the map's extent; pixels beyond it have the unmapped colour
};

}  // namespace catf::dataset
