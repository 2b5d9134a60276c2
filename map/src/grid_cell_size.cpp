// The cell-size rule. Memory is about (cells the boundary crosses) x (a run of words) plus one
// u32 per 64 cells of extent; query time is about the share of points landing in boundary
// cells, which shrinks with the cell. So the cell follows the boundary's edges (a few cells per
// edge keeps each boundary cell to one or two edges), and the extent only bounds how coarse a
// sparse map's cells must become for the tile array to stay in proportion to the boundary.
#include "grid_cell_size.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "catf/map/error.h"

namespace catf::map::detail {
namespace {

struct Limits {
  double crossed;  // cells the boundary crosses (estimate)
  double cells;    // nx * ny
  bool fits(const GridOptions& o, std::size_t edges) const {
    const double cap = std::max(static_cast<double>(o.min_cells),
                                static_cast<double>(o.max_cells_per_boundary_cell) * (crossed + edges));
    return crossed <= static_cast<double>(o.max_cells) && cells <= cap;
  }
};

Limits limits_at(double cs, const Box& box, const BoundaryMeasure& b) {
  return {b.l1_length / cs, (std::ceil(box.width() / cs) + 2.0) * (std::ceil(box.height() / cs) + 2.0)};
}

double automatic_cell(const Box& box, const BoundaryMeasure& b, const GridOptions& o) {
  // The area counts as at least (longer side)^2 / 64: a map of no area (collinear or sliver
  // rings) would otherwise get cells of nanometres, millions of them along a few edges.
  const double side = std::max(box.width(), box.height());
  const double area = std::max({box.width() * box.height(), side * side / 64.0, 1e-12});
  double cs = b.edges ? b.length / static_cast<double>(b.edges) / o.cells_per_edge : 0.0;
  const double fine = std::sqrt(area / static_cast<double>(o.min_cells));  // small maps: at least min_cells
  if (!(cs > 0.0) || !std::isfinite(cs) || cs > fine) cs = fine;
  for (int k = 0; !limits_at(cs, box, b).fits(o, b.edges); ++k) {
    if (k == 4000) throw MapError("no cell size fits the grid's limits for this map");  // 1.05^4000: never for finite maps
    cs *= 1.05;
  }
  return cs;
}

}  // namespace

void lay_out_grid(const Box& box, const BoundaryMeasure& boundary, const GridOptions& options, GridIndex::Impl& g) {
  double cs = options.cell_size;
  if (!(cs >= 0.0) || !std::isfinite(cs)) throw MapError("cell size must be a finite positive number");
  if (!(options.cells_per_edge > 0.0) || options.min_cells == 0 || options.max_cells == 0 ||
      options.max_cells_per_boundary_cell == 0)
    throw MapError("grid options: cells_per_edge, min_cells, max_cells and max_cells_per_boundary_cell must be positive");
  const double w = box.width(), h = box.height();
  const double magnitude = std::max({std::fabs(box.min_x), std::fabs(box.max_x), std::fabs(box.min_y),
                                     std::fabs(box.max_y), w, h});
  // Sums of edge lengths overflow to infinity for coordinates near the double range's end.
  if (!std::isfinite(magnitude) || !std::isfinite(boundary.length) || !std::isfinite(boundary.l1_length))
    throw MapError("map coordinates (up to " + std::to_string(magnitude) +
                   " m, their edges' lengths overflowing) are too large; move the map's origin closer");
  if (cs == 0.0) {
    cs = automatic_cell(box, boundary, options);
  } else if (const Limits l = limits_at(cs, box, boundary); !l.fits(options, boundary.edges)) {
    throw MapError("cell size " + std::to_string(cs) + " m gives " + std::to_string(l.cells) + " cells of which the boundary crosses about " +
                   std::to_string(l.crossed) + ", more than the limits (max_cells " + std::to_string(options.max_cells) +
                   ", max_cells_per_boundary_cell " + std::to_string(options.max_cells_per_boundary_cell) + ")");
  }
  // Cell lookups must round far less than the cell margin (1e-3 cells).
  if (magnitude / cs > 1e9)
    throw MapError("map coordinates (up to " + std::to_string(magnitude) + " m) are too large for cells of " +
                   std::to_string(cs) + " m; move the map's origin closer or use larger cells");
  g.nx = static_cast<std::uint32_t>(std::ceil(w / cs) + 2.0);
  g.ny = static_cast<std::uint32_t>(std::ceil(h / cs) + 2.0);
  g.bx = (g.nx + kBlockMask) >> kBlockShift;
  g.by = (g.ny + kBlockMask) >> kBlockShift;
  g.cell_size = cs;
  g.inv_cell_size = 1.0 / cs;
  g.margin = cs * 1e-3;
  g.x0 = box.min_x - cs;  // one empty cell of padding on each side
  g.y0 = box.min_y - cs;
  g.owned.corner_x.resize(g.nx);
  g.owned.corner_y.resize(g.ny);
  for (std::uint32_t i = 0; i < g.nx; ++i) g.owned.corner_x[i] = (g.x0 + (i + 1) * cs) + g.margin;
  for (std::uint32_t j = 0; j < g.ny; ++j) g.owned.corner_y[j] = (g.y0 + (j + 1) * cs) + g.margin;
  g.corner_x = View<double>::of(g.owned.corner_x);
  g.corner_y = View<double>::of(g.owned.corner_y);
}

}  // namespace catf::map::detail
