#include "support/geos_reference.h"

#include <geos_c.h>

#include <chrono>
#include <cstdio>
#include <stdexcept>
#include <vector>

namespace catf::bench {
namespace {

double ms_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

void on_error(const char* message, void* user) { *static_cast<std::string*>(user) = message; }

std::vector<GEOSGeometry*> valid_polygons(GEOSContextHandle_t ctx, const catf::map::DrivableMap& map,
                                          const std::string& error, std::size_t& invalid) {
  auto check = [&](GEOSGeometry* g, const char* what) {
    if (!g) throw std::runtime_error(std::string("GEOS ") + what + " failed: " + error);
    return g;
  };
  // Our rings are stored open; GEOS wants them closed.
  auto ring = [&](const catf::map::Ring& r) {
    std::vector<double> xy;
    xy.reserve(2 * r.size() + 2);
    for (const auto& p : r) xy.insert(xy.end(), {p.x, p.y});
    xy.insert(xy.end(), {r.front().x, r.front().y});
    GEOSCoordSequence* seq = GEOSCoordSeq_copyFromBuffer_r(ctx, xy.data(), r.size() + 1, 0, 0);
    if (!seq) throw std::runtime_error("GEOS coordinate sequence failed: " + error);
    return check(GEOSGeom_createLinearRing_r(ctx, seq), "linear ring");
  };
  std::vector<GEOSGeometry*> parts;
  parts.reserve(map.polygons.size());
  try {
    for (const auto& polygon : map.polygons) {
      std::vector<GEOSGeometry*> rings;  // shell, then holes; owned by the polygon once made
      GEOSGeometry* g = nullptr;
      try {
        rings.push_back(ring(polygon.outer));
        for (const auto& h : polygon.holes) rings.push_back(ring(h));
        g = check(GEOSGeom_createPolygon_r(ctx, rings[0], rings.data() + 1, static_cast<unsigned>(rings.size() - 1)),
                  "polygon");
      } catch (...) {
        for (GEOSGeometry* r : rings) GEOSGeom_destroy_r(ctx, r);
        throw;
      }
      // Only invalid input (self-intersecting rings) pays for MakeValid.
      if (GEOSisValid_r(ctx, g) != 1) {
        if (++invalid <= 3) {
          char* why = GEOSisValidReason_r(ctx, g);
          std::fprintf(stderr, "  GEOS: %s is invalid (%s); using MakeValid\n", polygon.id.c_str(), why ? why : "?");
          GEOSFree_r(ctx, why);
        }
        GEOSGeometry* valid = GEOSMakeValid_r(ctx, g);
        GEOSGeom_destroy_r(ctx, g);
        g = check(valid, "MakeValid");
      }
      parts.push_back(g);
    }
  } catch (...) {
    for (GEOSGeometry* g : parts) GEOSGeom_destroy_r(ctx, g);
    throw;
  }
  return parts;
}

GEOSGeometry* GeosReference::check(GEOSGeometry* g, const char* what) const {
  if (!g) throw std::runtime_error(std::string("GEOS ") + what + " failed: " + error_);
  return g;
}

GeosReference::GeosReference(const catf::map::DrivableMap& map) : ctx_(GEOS_init_r()) {
  GEOSContext_setErrorMessageHandler_r(ctx_, on_error, &error_);
  try {
    const auto start = std::chrono::steady_clock::now();
    std::vector<GEOSGeometry*> parts = valid_polygons(ctx_, map, error_, invalid_polygons);
    // A collection, not a multipolygon: MakeValid may return lines or collections. It takes
    // ownership of the parts.
    GEOSGeometry* all = check(GEOSGeom_createCollection_r(ctx_, GEOS_GEOMETRYCOLLECTION, parts.data(),
                                                          static_cast<unsigned>(parts.size())),
                              "collection");
    union_ = GEOSUnaryUnion_r(ctx_, all);
    GEOSGeom_destroy_r(ctx_, all);
    check(union_, "UnaryUnion");
    // Prepared covers on a GeometryCollection falls back to an unindexed relate (hundreds of
    // queries per second), so keep the polygonal parts; leftover lines from MakeValid are
    // zero-area slivers, which only matter for points exactly on them.
    if (GEOSGeomTypeId_r(ctx_, union_) == GEOS_GEOMETRYCOLLECTION) {
      std::vector<GEOSGeometry*> polygons;
      int dropped = 0;
      for (int i = 0; i < GEOSGetNumGeometries_r(ctx_, union_); ++i) {
        const GEOSGeometry* part = GEOSGetGeometryN_r(ctx_, union_, i);
        const int type = GEOSGeomTypeId_r(ctx_, part);
        if (type == GEOS_POLYGON) polygons.push_back(GEOSGeom_clone_r(ctx_, part));
        else if (type == GEOS_MULTIPOLYGON)
          for (int k = 0; k < GEOSGetNumGeometries_r(ctx_, part); ++k)
            polygons.push_back(GEOSGeom_clone_r(ctx_, GEOSGetGeometryN_r(ctx_, part, k)));
        else ++dropped;
      }
      std::fprintf(stderr, "  GEOS: union is a collection; dropped %d non-polygonal parts\n", dropped);
      GEOSGeom_destroy_r(ctx_, union_);
      union_ = check(GEOSGeom_createCollection_r(ctx_, GEOS_MULTIPOLYGON, polygons.data(),
                                                 static_cast<unsigned>(polygons.size())),
                     "multipolygon");
    }
    union_ms = ms_since(start);

    const auto prep = std::chrono::steady_clock::now();
    prepared_ = GEOSPrepare_r(ctx_, union_);
    if (!prepared_) throw std::runtime_error("GEOS Prepare failed: " + error_);
    std::uint8_t first;
    const double x = map.polygons.front().outer.front().x, y = map.polygons.front().outer.front().y;
    covers(&x, &y, 1, &first);
    prepare_ms = ms_since(prep);
  } catch (...) {
    release();
    throw;
  }
}

GeosReference::~GeosReference() { release(); }

void GeosReference::release() {
  if (!ctx_) return;
  if (prepared_) GEOSPreparedGeom_destroy_r(ctx_, prepared_);
  if (union_) GEOSGeom_destroy_r(ctx_, union_);
  GEOS_finish_r(ctx_);
  prepared_ = nullptr;
  union_ = nullptr;
  ctx_ = nullptr;
}

void GeosReference::covers(const double* xs, const double* ys, std::size_t n, std::uint8_t* out) const {
  for (std::size_t i = 0; i < n; ++i) {
    GEOSGeometry* point = GEOSGeom_createPointFromXY_r(ctx_, xs[i], ys[i]);
    if (!point) throw std::runtime_error("GEOS point failed: " + error_);
    const char r = GEOSPreparedCovers_r(ctx_, prepared_, point);
    GEOSGeom_destroy_r(ctx_, point);
    if (r == 2) throw std::runtime_error("GEOS PreparedCovers failed: " + error_);
    out[i] = r == 1;
  }
}

}  // namespace catf::bench
