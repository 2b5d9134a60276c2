// The map-only demo (`catf demo --map FILE`): load a map (the bundled town by default), index it,
// answer queries along a drive, and draw the drivable area as text.
#include <unistd.h>

#include <cstdio>
#include <filesystem>

#include "catf/map/error.h"
#include "commands.h"
#include "map_source.h"

namespace catf::cli {
// The map-only demo (also what `catf demo --map FILE` runs).
int map_demo(const std::vector<std::string>& argv) {
  std::vector<std::string> with_map = argv;
  Args probe(argv, kMapFlags, kMapSwitches);
  if (!probe.has("--map")) {
    with_map.push_back("--map");
    with_map.push_back(bundled("maps/demo_town.geojson"));
  }
  const Args args(with_map, kMapFlags, kMapSwitches);
  const OpenedMap opened = open_map(args);
  const map::GridStats& s = opened.index.stats();
  std::printf("map %s: %zu polygons, %zu x %zu cells of %.3f m (%zu boundary), built in %.1f ms\n\n",
              args.get("--map").c_str(), s.polygons, s.nx, s.ny, s.cell_size, s.boundary_cells, s.build_ms);

  // The drivable area as text, one character per block of the extent.
  const int cols = 100, rows = 40;
  const map::Box e = s.extent;
  for (int r = 0; r < rows; ++r) {
    std::string line;
    for (int c = 0; c < cols; ++c) {
      const double x = e.min_x + (c + 0.5) * e.width() / cols;
      const double y = e.max_y - (r + 0.5) * e.height() / rows;
      line += opened.index.drivable(x, y) ? '#' : '.';
    }
    std::printf("  %s\n", line.c_str());
  }
  // A drive across the map: which waypoints leave the road?
  const int steps = 21;
  std::printf("\nwaypoints on a straight drive from the lower left to the upper right corner:\n  x,y,drivable\n");
  for (int k = 0; k < steps; ++k) {
    const double t = static_cast<double>(k) / (steps - 1);
    const double x = e.min_x + t * e.width(), y = e.min_y + t * e.height();
    std::printf("  %.2f,%.2f,%d\n", x, y, opened.index.drivable(x, y) ? 1 : 0);
  }
  return 0;
}


}  // namespace catf::cli
