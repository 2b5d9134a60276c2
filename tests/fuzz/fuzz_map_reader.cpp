// libFuzzer target for one map reader, chosen at compile time by CATF_FUZZ_READER
// (load_lanelet2, load_argoverse2, load_commonroad, load_geojson). Malformed input must end in
// MapError; anything else (a crash, another exception, a sanitizer report) is a finding.
// A map that loads is also indexed and queried, so odd geometry reaches the grid index.
#include <cstddef>
#include <cstdint>
#include <string>

#include "catf/map/grid_index.h"
#include "catf/map/load.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  catf::map::LoadOptions options;
  options.lenient = size % 2 == 0;  // exercise both modes
  try {
    const catf::map::DrivableMap map = catf::map::CATF_FUZZ_READER(text, "fuzz-input", options);
    if (map.polygons.empty()) return 0;
    catf::map::GridOptions grid;
    grid.max_cells = std::size_t{1} << 16;  // keep each run fast
    const catf::map::GridIndex index = catf::map::GridIndex::build(map, grid);
    const catf::map::Box box = index.stats().extent;
    for (int k = 0; k <= 16; ++k) {
      const double t = k / 16.0;
      const double x = box.min_x + t * box.width(), y = box.min_y + (1 - t) * box.height();
      if (index.drivable(x, y) != catf::map::drivable_exact(map, x, y)) __builtin_trap();
    }
    for (const catf::map::Point& p : map.polygons.front().outer)
      if (!index.drivable(p.x, p.y)) __builtin_trap();  // vertices are drivable by definition
  } catch (const catf::Error&) {
  }
  return 0;
}
