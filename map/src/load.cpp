#include "catf/map/load.h"

#include <algorithm>

#include "catf/common/file_io.h"
#include "catf/map/error.h"

namespace catf::map {
namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace

MapFormat parse_format(const std::string& name) {
  const std::string n = lower(name);
  if (n == "lanelet2" || n == "osm") return MapFormat::Lanelet2;
  if (n == "argoverse2" || n == "av2") return MapFormat::Argoverse2;
  if (n == "commonroad") return MapFormat::CommonRoad;
  if (n == "geojson") return MapFormat::GeoJson;
  if (n == "auto") return MapFormat::Auto;
  throw MapError("unknown map format '" + name + "' (use lanelet2, argoverse2, commonroad or geojson)");
}

const char* format_name(MapFormat format) {
  switch (format) {
    case MapFormat::Lanelet2: return "lanelet2";
    case MapFormat::Argoverse2: return "argoverse2";
    case MapFormat::CommonRoad: return "commonroad";
    case MapFormat::GeoJson: return "geojson";
    case MapFormat::Auto: break;
  }
  return "auto";
}

MapFormat detect_format(const std::string& path, const std::string& text) {
  std::string p = lower(path);
  if (ends_with(p, ".gz")) p.resize(p.size() - 3);  // read_file has decompressed it
  if (ends_with(p, ".osm")) return MapFormat::Lanelet2;
  if (ends_with(p, ".geojson")) return MapFormat::GeoJson;
  const std::string head = text.substr(0, 4096);
  if (ends_with(p, ".xml") || head.find('<') != std::string::npos) {
    if (head.find("<osm") != std::string::npos) return MapFormat::Lanelet2;
    if (head.find("<commonRoad") != std::string::npos) return MapFormat::CommonRoad;
  }
  if (ends_with(p, ".json") || head.find('{') != std::string::npos) {
    if (text.find("\"drivable_areas\"") != std::string::npos) return MapFormat::Argoverse2;
    if (text.find("\"FeatureCollection\"") != std::string::npos || text.find("\"Feature\"") != std::string::npos ||
        text.find("\"Polygon\"") != std::string::npos || text.find("\"MultiPolygon\"") != std::string::npos)
      return MapFormat::GeoJson;
  }
  throw MapError(path + ": cannot tell the map format from the name or content (use --format)");
}

DrivableMap load_map(const std::string& path, const LoadOptions& options) {
  const std::string text = read_file_as<MapError>(path, text_input("map", false));
  const MapFormat format = options.format == MapFormat::Auto ? detect_format(path, text) : options.format;
  DrivableMap map;
  switch (format) {
    case MapFormat::Lanelet2: map = load_lanelet2(text, path, options); break;
    case MapFormat::Argoverse2: map = load_argoverse2(text, path, options); break;
    case MapFormat::CommonRoad: map = load_commonroad(text, path, options); break;
    case MapFormat::GeoJson: map = load_geojson(text, path, options); break;
    case MapFormat::Auto: break;
  }
  if (map.polygons.empty()) throw MapError(path + ": the map has no drivable polygon");
  return map;
}

}  // namespace catf::map
