// GeoJSON: Polygon and MultiPolygon geometries of a FeatureCollection, a Feature or a bare
// geometry. Positions are local x, y metres, or [lon, lat] projected with UtmProjector when
// options.origin_set.
#include <cmath>
#include <cstdio>
#include <optional>

#include "catf/map/load.h"
#include "catf/map/projection.h"
#include "loader_util.h"

namespace catf::map {
namespace {

using detail::ElementError;
using nlohmann::json;

struct Context {
  DrivableMap& map;
  const LoadOptions& options;
  std::optional<UtmProjector> projector;  // set when positions are lon/lat
};

Ring read_ring(Context& ctx, const json& positions, const std::string& where) {
  if (!positions.is_array()) throw ElementError(where + " is not an array of positions");
  Ring ring;
  for (const json& pos : positions) {
    const std::string at = where + " position " + std::to_string(ring.size());
    if (!pos.is_array() || pos.size() < 2 || !pos[0].is_number() || !pos[1].is_number())
      throw ElementError(at + " is not an array of at least two numbers");
    const double a = pos[0].get<double>(), b = pos[1].get<double>();
    if (!std::isfinite(a) || !std::isfinite(b)) throw MapError(ctx.map.report.file + ": " + at + " is not finite");
    if (!ctx.projector) {
      ring.push_back({a, b});
      continue;
    }
    try {
      ring.push_back(ctx.projector->forward(b, a));
    } catch (const MapError& e) {
      throw MapError(ctx.map.report.file + ": " + at + ": " + e.what());
    }
  }
  return ring;
}

void add_polygon_coordinates(Context& ctx, const json& rings, const std::string& element) {
  detail::per_element(ctx.map, ctx.options, [&] {
    if (!rings.is_array() || rings.empty()) throw ElementError(element + ": coordinates are not an array of rings");
    Polygon polygon{read_ring(ctx, rings[0], element + " ring 0"), {}, element};
    for (std::size_t r = 1; r < rings.size(); ++r)
      polygon.holes.push_back(read_ring(ctx, rings[r], element + " ring " + std::to_string(r)));
    detail::add_element_polygon(ctx.map, std::move(polygon));
  });
}

// The string member `key` of an object, or "" when absent or not a string.
std::string string_member(const json& j, const char* key) {
  if (!j.is_object()) return {};
  const auto it = j.find(key);
  return it != j.end() && it->is_string() ? it->get<std::string>() : std::string();
}

void add_geometry(Context& ctx, const json& geometry, std::size_t feature) {
  const std::string element = "geojson feature " + std::to_string(feature);
  if (geometry.is_null()) {
    ctx.map.report.skipped.push_back(element + ": has no geometry");
    return;
  }
  const std::string type = string_member(geometry, "type");
  const json* coordinates = nullptr;
  detail::per_element(ctx.map, ctx.options, [&] {
    if (type.empty()) throw ElementError(element + ": geometry has no type");
    if (type != "Polygon" && type != "MultiPolygon") {
      ctx.map.report.skipped.push_back(element + ": geometry type " + type + " is not a polygon");
      return;
    }
    const auto it = geometry.find("coordinates");
    if (it == geometry.end() || !it->is_array()) throw ElementError(element + ": " + type + " has no coordinates array");
    coordinates = &*it;
  });
  if (!coordinates) return;
  if (type == "Polygon") {
    add_polygon_coordinates(ctx, *coordinates, element + " polygon 0");
    return;
  }
  for (std::size_t k = 0; k < coordinates->size(); ++k)
    add_polygon_coordinates(ctx, (*coordinates)[k], element + " polygon " + std::to_string(k));
}

void add_feature(Context& ctx, const json& feature, std::size_t index) {
  const json* geometry = nullptr;
  detail::per_element(ctx.map, ctx.options, [&] {
    const std::string element = "geojson feature " + std::to_string(index);
    if (string_member(feature, "type") != "Feature") throw ElementError(element + ": is not a Feature object");
    const auto it = feature.find("geometry");
    if (it == feature.end()) throw ElementError(element + ": has no geometry member");
    geometry = &*it;
  });
  if (geometry) add_geometry(ctx, *geometry, index);
}

// GeoJSON (RFC 7946) is longitude/latitude by definition; catf reads it as metres unless an
// origin is given. Coordinates all within +-180 / +-90 and spanning under 2 units both ways look
// like degrees (no metric road map is 2 m across): say so, since the map would be near-empty.
void warn_if_lon_lat(DrivableMap& map) {
  Box box;
  for (const Polygon& p : map.polygons)
    for (const Point& v : p.outer) box.expand(v);
  if (box.empty() || box.min_x < -180.0 || box.max_x > 180.0 || box.min_y < -90.0 || box.max_y > 90.0) return;
  if (box.width() >= 2.0 || box.height() >= 2.0) return;
  char extent[96];
  std::snprintf(extent, sizeof extent, "%.6g x %.6g", box.width(), box.height());
  map.report.warnings.push_back(map.report.file + ": the coordinates look like longitude/latitude (all within " +
                                "+-180/+-90, the map spans " + extent + " units) but no --origin was given, so " +
                                "they are read as metres; give --origin LAT,LON to project them");
}

}  // namespace

DrivableMap load_geojson(const std::string& text, const std::string& name, const LoadOptions& options) {
  DrivableMap map = detail::start_map(name, MapFormat::GeoJson);
  const json doc = detail::parse_json(text, name);
  Context ctx{map, options, std::nullopt};
  if (options.origin_set) {
    try {
      ctx.projector.emplace(options.origin_lat, options.origin_lon);
    } catch (const MapError& e) {
      throw MapError(name + ": " + e.what());
    }
  }
  const std::string kind = string_member(doc, "type");
  if (kind.empty()) throw MapError(name + ": the top level is not a GeoJSON object with a type");
  if (kind == "FeatureCollection") {
    const auto features = doc.find("features");
    if (features == doc.end() || !features->is_array()) throw MapError(name + ": FeatureCollection has no features array");
    for (std::size_t i = 0; i < features->size(); ++i) add_feature(ctx, (*features)[i], i);
  } else if (kind == "Feature") {
    add_feature(ctx, doc, 0);
  } else {
    add_geometry(ctx, doc, 0);  // a bare geometry
  }
  if (!options.origin_set) warn_if_lon_lat(map);
  return map;
}

}  // namespace catf::map
