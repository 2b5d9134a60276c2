// The grid's geometry: the cell-size rule (docs/design.md, "Cell size") and the cell corners (internal).
#pragma once

#include <cstddef>

#include "grid_layout.h"

namespace catf::map::detail {

// What the rule measures of the edges that can make boundary cells (those not shared by two lanes).
struct BoundaryMeasure {
  double length = 0.0;     // sum of their lengths
  double l1_length = 0.0;  // sum of |dx| + |dy|: about the cells of size 1 they cross
  std::size_t edges = 0;
};

// Chooses the cell size and sets the grid geometry of `g` over `box`; throws MapError when a
// requested cell size breaks a limit or the coordinates are too large for the cells.
void lay_out_grid(const Box& box, const BoundaryMeasure& boundary, const GridOptions& options, GridIndex::Impl& g);

}  // namespace catf::map::detail
