// Exact drivability queries over a uniform grid.
//
// Each cell is inside, outside or boundary. Inside and outside cells answer with one load;
// a boundary cell keeps the edges that touch it and the winding numbers at a reference corner,
// so a query there evaluates a few exact orientation predicates. The answer equals the exact
// closed-union answer (catf::map::drivable_exact) for every finite double input.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "catf/map/drivable_map.h"
#include "catf/map/error.h"

namespace catf::map {

struct GridOptions {
  // Cell edge in metres; 0 picks it by the rule in docs/design.md ("Cell size"):
  // the cell count is about cells_per_edge x the number of edges, within [min_cells, max_cells].
  double cell_size = 0.0;
  double cells_per_edge = 256.0;
  std::size_t min_cells = std::size_t{1} << 16;
  std::size_t max_cells = std::size_t{1} << 24;
  // Called now and then during long builds with a stage name and the fraction done.
  std::function<void(const char* stage, double fraction)> progress;
};

struct GridStats {
  std::size_t nx = 0, ny = 0;
  double cell_size = 0.0;
  Box extent;      // the grid's extent (the map's, padded by one cell)
  Box map_extent;  // the map's extent: the bounding box of its drivable polygons
  std::size_t inside_cells = 0, outside_cells = 0, boundary_cells = 0;
  std::size_t boundary_edge_refs = 0;  // edges stored over all boundary cells
  std::size_t polygons = 0, edges = 0;
  std::size_t bytes = 0;               // memory held by the index
  double build_ms = 0.0;
};

class GridIndex {
 public:
  // Builds the index; throws MapError on an empty map or one with no finite extent.
  static GridIndex build(const DrivableMap& map, const GridOptions& options = {});

  // Loads an index saved with save(); throws MapError naming the file on a bad magic, version,
  // size or checksum.
  static GridIndex load(const std::string& path);
  // The same on the bytes of such a file already in memory (`name` is used in messages).
  static GridIndex load_from_memory(const std::string& bytes, const std::string& name);
  // Writes atomically (temporary file, then rename).
  void save(const std::string& path) const;

  // Is (x, y) drivable? Points outside the grid and non-finite points are not.
  bool drivable(double x, double y) const;

  // Batch queries: out[i] = 1 if point i is drivable, else 0. No allocation per point.
  void drivable(const double* xs, const double* ys, std::size_t n, std::uint8_t* out) const;
  void drivable(const Point* points, std::size_t n, std::uint8_t* out) const;
  // Splits the batch over `threads` threads (0: hardware concurrency).
  void drivable_parallel(const Point* points, std::size_t n, std::uint8_t* out, unsigned threads = 0) const;
  void drivable_parallel(const double* xs, const double* ys, std::size_t n, std::uint8_t* out,
                         unsigned threads = 0) const;

  const GridStats& stats() const;

  GridIndex(GridIndex&&) noexcept;
  GridIndex& operator=(GridIndex&&) noexcept;
  ~GridIndex();

  struct Impl;

 private:
  explicit GridIndex(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// The definition, evaluated by brute force over every polygon with exact predicates: (x, y) is
// drivable iff it lies on an edge of some ring, or some polygon's outer ring winds around it
// (nonzero) while none of that polygon's holes does.
bool drivable_exact(const DrivableMap& map, double x, double y);

}  // namespace catf::map
