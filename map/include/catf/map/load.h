// Loading a drivable map from Lanelet2 OSM, Argoverse 2 JSON, CommonRoad XML or GeoJSON.
#pragma once

#include <string>

#include "catf/map/drivable_map.h"
#include "catf/map/error.h"

namespace catf::map {

enum class MapFormat { Auto, Lanelet2, Argoverse2, CommonRoad, GeoJson };

struct LoadOptions {
  MapFormat format = MapFormat::Auto;
  // Origin of the local frame for formats in latitude/longitude (Lanelet2 OSM; GeoJSON when
  // origin_set, see docs/design.md). Default 0,0: the INTERACTION dataset's convention.
  double origin_lat = 0.0;
  double origin_lon = 0.0;
  bool origin_set = false;
  // Skip malformed elements (missing references, short bounds or rings) with a warning
  // instead of failing the whole load.
  bool lenient = false;
};

// "lanelet2"|"osm", "argoverse2"|"av2", "commonroad", "geojson"; throws MapError otherwise.
MapFormat parse_format(const std::string& name);
const char* format_name(MapFormat format);

// Picks the format by extension, then by content.
MapFormat detect_format(const std::string& path, const std::string& text);

// Reads the file and dispatches. Throws MapError naming the file and the element on bad input,
// and on a map with no drivable polygon.
DrivableMap load_map(const std::string& path, const LoadOptions& options = {});

// The individual loaders work on text already in memory (`name` is used in messages).
DrivableMap load_lanelet2(const std::string& text, const std::string& name, const LoadOptions& options);
DrivableMap load_argoverse2(const std::string& text, const std::string& name, const LoadOptions& options);
DrivableMap load_commonroad(const std::string& text, const std::string& name, const LoadOptions& options);
DrivableMap load_geojson(const std::string& text, const std::string& name, const LoadOptions& options);

}  // namespace catf::map
