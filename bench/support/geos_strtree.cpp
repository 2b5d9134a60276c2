#include "support/geos_strtree.h"

#include <geos_c.h>

#include <chrono>
#include <stdexcept>

namespace catf::bench {
namespace {

// What the tree's query callback needs: the point, and whether a candidate covers it yet.
struct Probe {
  GEOSContextHandle_t ctx;
  const GEOSGeometry* point;
  bool covered;
};

void visit(void* item, void* user) {
  Probe& probe = *static_cast<Probe*>(user);
  if (probe.covered) return;
  probe.covered = GEOSPreparedCovers_r(probe.ctx, static_cast<const GEOSPreparedGeometry*>(item), probe.point) == 1;
}

}  // namespace

GeosStrtreeReference::GeosStrtreeReference(const catf::map::DrivableMap& map) : ctx_(GEOS_init_r()) {
  GEOSContext_setErrorMessageHandler_r(ctx_, on_error, &error_);
  const auto start = std::chrono::steady_clock::now();
  try {
    polygons_ = valid_polygons(ctx_, map, error_, invalid_polygons);
    tree_ = GEOSSTRtree_create_r(ctx_, 10);
    if (!tree_) throw std::runtime_error("GEOS STRtree failed: " + error_);
    prepared_.reserve(polygons_.size());
    for (GEOSGeometry* g : polygons_) {
      const GEOSPreparedGeometry* p = GEOSPrepare_r(ctx_, g);
      if (!p) throw std::runtime_error("GEOS Prepare failed: " + error_);
      prepared_.push_back(p);
      GEOSSTRtree_insert_r(ctx_, tree_, g, const_cast<GEOSPreparedGeometry*>(p));
    }
    std::uint8_t first;
    const double x = map.polygons.front().outer.front().x, y = map.polygons.front().outer.front().y;
    covers(&x, &y, 1, &first);  // builds the tree
  } catch (...) {
    release();
    throw;
  }
  build_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

GeosStrtreeReference::~GeosStrtreeReference() { release(); }

void GeosStrtreeReference::release() {
  if (!ctx_) return;
  if (tree_) GEOSSTRtree_destroy_r(ctx_, tree_);
  for (const GEOSPreparedGeometry* p : prepared_) GEOSPreparedGeom_destroy_r(ctx_, p);
  for (GEOSGeometry* g : polygons_) GEOSGeom_destroy_r(ctx_, g);
  GEOS_finish_r(ctx_);
  ctx_ = nullptr;
}

void GeosStrtreeReference::covers(const double* xs, const double* ys, std::size_t n, std::uint8_t* out) const {
  for (std::size_t i = 0; i < n; ++i) {
    GEOSGeometry* point = GEOSGeom_createPointFromXY_r(ctx_, xs[i], ys[i]);
    if (!point) throw std::runtime_error("GEOS point failed: " + error_);
    Probe probe{ctx_, point, false};
    GEOSSTRtree_query_r(ctx_, tree_, point, visit, &probe);
    GEOSGeom_destroy_r(ctx_, point);
    out[i] = probe.covered;
  }
}

}  // namespace catf::bench
