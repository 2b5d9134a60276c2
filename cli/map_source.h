// Opening what --map names: a map file in any supported format, or a saved index.
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "args.h"
#include "catf/map/grid_index.h"
#include "catf/map/load.h"

namespace catf::cli {

struct OpenedMap {
  std::optional<map::DrivableMap> map;  // absent when --map named a saved index
  map::GridIndex index;
  double load_ms = 0.0;
};

// Flags understood: --map, --format (or --map-format), --origin LAT,LON, --lenient, --cell-size.
inline const std::set<std::string> kMapFlags = {"--map", "--format", "--map-format", "--origin", "--cell-size"};
// The predictions formats that catf predict's --format takes; any other --format value is the map's.
inline bool is_output_format(const std::string& value) { return value == "long" || value == "interpret"; }
inline const std::set<std::string> kMapSwitches = {"--lenient"};

map::LoadOptions load_options(const Args& args);
map::GridOptions grid_options(const Args& args);
OpenedMap open_map(const Args& args);

// Path of a file in the bundled data folder (data/ beside the source tree for a build,
// share/catf/data for an install); throws MapError when it is absent.
std::string bundled(const std::string& relative);

}  // namespace catf::cli
