// Exact drivability queries over a uniform grid.
//
// Each cell is inside, outside or boundary. Tiles of 8 x 8 cells that are all inside or all
// outside answer with one load, other cells with two; a boundary cell keeps references to the
// edges that touch it and the winding numbers at a reference corner, so a query there evaluates
// a few exact orientation predicates. Memory grows with the boundary's length, not the extent. The answer equals the exact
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

// The cell-size rule is in docs/design.md ("Cell size").
struct GridOptions {
  // Cell edge in metres; 0 picks it: the mean length of the boundary edges (those not shared by
  // two lanes) divided by cells_per_edge, made finer until the grid has min_cells cells, then
  // coarser until the boundary crosses at most max_cells cells and the grid has at most
  // max_cells_per_boundary_cell x (cells the boundary crosses, plus edges) cells. A cell_size
  // given that breaks either limit is refused.
  double cell_size = 0.0;
  double cells_per_edge = 8.0;
  std::size_t min_cells = std::size_t{1} << 20;
  std::size_t max_cells = std::size_t{1} << 24;
  std::size_t max_cells_per_boundary_cell = 256;
  // Called now and then during long builds with a stage name and the fraction done.
  std::function<void(const char* stage, double fraction)> progress;
};

struct GridStats {
  std::size_t nx = 0, ny = 0;
  double cell_size = 0.0;
  Box extent;      // the grid's extent (the map's, padded by one cell)
  Box map_extent;  // the map's extent: the bounding box of its drivable polygons
  std::size_t inside_cells = 0, outside_cells = 0, boundary_cells = 0;
  std::size_t boundary_edge_refs = 0;  // edges referenced over all boundary cells
  // Of the boundary cells' 4 x 4 sub-cells, those no edge meets: answered without the exact test.
  std::size_t decided_subcells = 0;
  std::size_t tiles = 0, blocks = 0;   // 8 x 8 tiles, and those with a block (mixed)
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
  // Does the file begin as an index file does (its magic)? False for a missing or short file.
  static bool is_index_file(const std::string& path);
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

  // The drivable point nearest to (x, y) within `max_distance` metres, into `out` ((x, y) itself
  // when drivable); false when there is none that near, or for a non-finite point. Found on the
  // edges of the boundary cells around the point, so its distance is exact to rounding; where
  // the exact test does not confirm that point, it moves up to 1 mm on, into the road. (Where
  // only an edge of a polygon without area is that near, few of its points are confirmed: the
  // next nearest edge's is the answer.) Distances over 1e9 m count as 1e9.
  bool nearest_drivable(double x, double y, double max_distance, Point& out) const;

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
