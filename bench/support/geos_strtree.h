// The second GEOS reference for map_bench: every polygon prepared on its own, found through an
// STRtree of their envelopes (what a GEOS user does without computing a union).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "support/geos_reference.h"

typedef struct GEOSSTRtree_t GEOSSTRtree;

namespace catf::bench {

class GeosStrtreeReference {
 public:
  // Throws std::runtime_error with GEOS's message if a GEOS call fails.
  explicit GeosStrtreeReference(const catf::map::DrivableMap& map);
  ~GeosStrtreeReference();
  GeosStrtreeReference(const GeosStrtreeReference&) = delete;
  GeosStrtreeReference& operator=(const GeosStrtreeReference&) = delete;

  // out[i] = 1 if some polygon covers point i (closed, as in catf).
  void covers(const double* xs, const double* ys, std::size_t n, std::uint8_t* out) const;

  double build_ms = 0.0;  // polygons, MakeValid, GEOSPrepare_r and the tree (built by one query)
  std::size_t invalid_polygons = 0;

 private:
  void release();
  GEOSContextHandle_t ctx_ = nullptr;
  std::vector<GEOSGeometry*> polygons_;
  std::vector<const GEOSPreparedGeometry*> prepared_;
  GEOSSTRtree* tree_ = nullptr;
  std::string error_;
};

}  // namespace catf::bench
