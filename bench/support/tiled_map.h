// City-sized maps from a small real one: copies of a map laid side by side (map_bench).
#pragma once

#include "catf/map/drivable_map.h"

namespace catf::bench {

// nx x ny copies of `map`, each shifted by whole multiples of its extent's width and height, so
// neighbouring copies touch along the extent's sides. Polygon ids get a "@i,j" suffix.
catf::map::DrivableMap tile_map(const catf::map::DrivableMap& map, int nx, int ny);

}  // namespace catf::bench
