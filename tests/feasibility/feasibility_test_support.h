// Small maps and helpers shared by the feasibility tests.
#pragma once

#include <gtest/gtest.h>

#include <sys/wait.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "catf/map/grid_index.h"
#include "catf/map/load.h"
#include "test_support.h"

namespace catf::test {

// The square [0, 10] x [0, 10], drivable (edges included).
inline map::DrivableMap square_map() {
  const std::string text =
      R"({"type":"FeatureCollection","features":[{"type":"Feature","properties":{},"geometry":)"
      R"({"type":"Polygon","coordinates":[[[0,0],[10,0],[10,10],[0,10],[0,0]]]}}]})";
  return map::load_geojson(text, "square.geojson", {});
}

// The square, plus [20, 40] x [0, 20] with the hole [25, 35] x [5, 15]: disjoint polygons, so every
// edge is a boundary of the drivable area.
inline map::DrivableMap two_polygon_map() {
  const std::string text =
      R"({"type":"FeatureCollection","features":[)"
      R"({"type":"Feature","properties":{},"geometry":{"type":"Polygon","coordinates":[[[0,0],[10,0],[10,10],[0,10],[0,0]]]}},)"
      R"({"type":"Feature","properties":{},"geometry":{"type":"Polygon","coordinates":[)"
      R"([[20,0],[40,0],[40,20],[20,20],[20,0]],[[25,5],[25,15],[35,15],[35,5],[25,5]]]}}]})";
  return map::load_geojson(text, "two.geojson", {});
}

}  // namespace catf::test
