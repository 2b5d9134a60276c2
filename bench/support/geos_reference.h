// The GEOS reference for map_bench: the union of all polygons, prepared, queried with covers
// (closed: boundary points count, as in catf).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "catf/map/drivable_map.h"

typedef struct GEOSContextHandle_HS* GEOSContextHandle_t;
typedef struct GEOSGeom_t GEOSGeometry;
typedef struct GEOSPrepGeom_t GEOSPreparedGeometry;

namespace catf::bench {

// GEOS's error handler for a context: stores the message in the std::string at `user`.
void on_error(const char* message, void* user);

// One GEOS polygon per map polygon, invalid ones (self-intersecting rings) through MakeValid
// (counted in `invalid`); the caller owns them. `error` is the context's last message.
std::vector<GEOSGeometry*> valid_polygons(GEOSContextHandle_t ctx, const catf::map::DrivableMap& map,
                                          const std::string& error, std::size_t& invalid);

class GeosReference {
 public:
  // Throws std::runtime_error with GEOS's message if a GEOS call fails.
  explicit GeosReference(const catf::map::DrivableMap& map);
  ~GeosReference();
  GeosReference(const GeosReference&) = delete;
  GeosReference& operator=(const GeosReference&) = delete;

  // One point geometry per query, as a GEOS user would do it; out[i] = 1 if covered.
  void covers(const double* xs, const double* ys, std::size_t n, std::uint8_t* out) const;

  double union_ms = 0.0;    // per-polygon construction, MakeValid and GEOSUnaryUnion_r
  double prepare_ms = 0.0;  // GEOSPrepare_r plus the first query, which builds the lazy index
  std::size_t invalid_polygons = 0;  // repaired with GEOSMakeValid_r

 private:
  GEOSGeometry* check(GEOSGeometry* g, const char* what) const;
  void release();
  GEOSContextHandle_t ctx_ = nullptr;
  GEOSGeometry* union_ = nullptr;
  const GEOSPreparedGeometry* prepared_ = nullptr;
  std::string error_;  // last message from GEOS's error handler
};

}  // namespace catf::bench
