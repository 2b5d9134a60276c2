// GridIndex::nearest_drivable: the nearest point of the drivable area's boundary, from the edges
// that the boundary cells around a point already list (grid_layout.h). A point outside the
// closed union of the polygons is nearest to a point of its boundary, which lies on some edge,
// and every such edge is listed by the cells it meets.
#include <algorithm>
#include <cmath>
#include <tuple>
#include <utility>
#include <vector>

#include "grid_layout.h"

namespace catf::map {

namespace {

// The point of segment ab nearest to p, and its squared distance.
double nearest_on_segment(const Point& a, const Point& b, double px, double py, Point& c) {
  const double dx = b.x - a.x, dy = b.y - a.y, len2 = dx * dx + dy * dy;
  const double t = len2 > 0.0 ? std::clamp(((px - a.x) * dx + (py - a.y) * dy) / len2, 0.0, 1.0) : 0.0;
  c = t == 1.0 ? b : Point{a.x + t * dx, a.y + t * dy};  // a vertex exactly, where it is one
  return (c.x - px) * (c.x - px) + (c.y - py) * (c.y - py);
}

// Calls f(nearest point, squared distance) for each edge that a boundary cell within r (in x and
// in y) of (x, y) lists, once per such cell, tile by tile: a tile without a boundary cell costs
// one lookup (cells are often a decimetre).
template <typename F>
void for_each_edge_near(const GridIndex::Impl& g, double x, double y, double r, F f) {
  const double fi0 = std::floor((x - r - g.x0) * g.inv_cell_size), fi1 = std::floor((x + r - g.x0) * g.inv_cell_size);
  const double fj0 = std::floor((y - r - g.y0) * g.inv_cell_size), fj1 = std::floor((y + r - g.y0) * g.inv_cell_size);
  if (fi1 < 0.0 || fj1 < 0.0 || fi0 >= g.nx || fj0 >= g.ny) return;
  const auto i0 = static_cast<std::uint32_t>(std::max(fi0, 0.0)), i1 = static_cast<std::uint32_t>(std::min<double>(fi1, g.nx - 1));
  const auto j0 = static_cast<std::uint32_t>(std::max(fj0, 0.0)), j1 = static_cast<std::uint32_t>(std::min<double>(fj1, g.ny - 1));
  constexpr std::uint32_t shift = detail::kBlockShift, mask = detail::kBlockMask;
  for (std::uint32_t tj = j0 >> shift; tj <= j1 >> shift; ++tj)
    for (std::uint32_t ti = i0 >> shift; ti <= i1 >> shift; ++ti) {
      bool inside;
      const detail::Block* block = g.block_of(static_cast<std::size_t>(tj) * g.bx + ti, inside);
      if (!block || !block->boundary) continue;  // no edges in this tile
      for (std::uint32_t j = std::max(j0, tj << shift); j <= std::min(j1, (tj << shift) | mask); ++j)
        for (std::uint32_t i = std::max(i0, ti << shift); i <= std::min(i1, (ti << shift) | mask); ++i) {
          const std::uint32_t bit = (j & mask) << shift | (i & mask);
          if (!((block->boundary >> bit) & 1)) continue;
          detail::for_each_chain(&g.words[g.run_starts[GridIndex::Impl::run_of(*block, bit)].word], [&](std::uint32_t chain) {
            const Point* v = &g.vertices[chain & detail::kChainVertexMask];
            for (const Point* end = v + (chain >> detail::kChainShift) + 1; v != end; ++v) {
              Point c;
              const double d2 = nearest_on_segment(v[0], v[1], x, y, c);
              f(c, d2);
            }
          });
        }
    }
}

// The edge point `nearest` (squared distance d2 from (x, y)) into `out` if the exact test
// confirms it; rounding may leave it a hair outside, so then up to 1 mm on along the way from
// (x, y), into the road.
bool confirm(const GridIndex& index, double x, double y, const Point& nearest, double d2, Point& out) {
  const double d = std::sqrt(d2);
  for (const double step : {0.0, 1e-7, 1e-5, 1e-3}) {
    const Point c = d > 0.0 ? Point{nearest.x + step * (nearest.x - x) / d, nearest.y + step * (nearest.y - y) / d} : nearest;
    if (index.drivable(c.x, c.y)) {
      out = c;
      return true;
    }
  }
  return false;
}

// Each edge's nearest point within m of (x, y), nearest first, until one is confirmed. An edge of
// a polygon without area is drivable too, but rounding keeps most of its points from the exact
// test's confirmation: then the next nearest edge's point is the answer.
bool nearest_confirmed(const GridIndex& index, const GridIndex::Impl& g, double x, double y, double m, Point& out) {
  std::vector<std::pair<double, Point>> candidates;
  for_each_edge_near(g, x, y, m, [&](const Point& c, double d2) {
    if (d2 <= m * m) candidates.emplace_back(d2, c);
  });
  // An edge that meets several cells gives the same point once per cell: once is enough.
  const auto key = [](const std::pair<double, Point>& a) { return std::make_tuple(a.first, a.second.x, a.second.y); };
  std::sort(candidates.begin(), candidates.end(), [&](const auto& a, const auto& b) { return key(a) < key(b); });
  candidates.erase(std::unique(candidates.begin(), candidates.end(), [&](const auto& a, const auto& b) { return key(a) == key(b); }),
                   candidates.end());
  for (const auto& [d2, c] : candidates)
    if (confirm(index, x, y, c, d2, out)) return true;
  return false;
}

}  // namespace

bool GridIndex::nearest_drivable(double x, double y, double max_distance, Point& out) const {
  if (!std::isfinite(x) || !std::isfinite(y) || !(max_distance >= 0.0)) return false;
  if (drivable(x, y)) {
    out = {x, y};
    return true;
  }
  const double m = std::min(max_distance, 1e9);  // keeps the cell range finite
  // Every edge within r of the point meets a cell within r of it: a nearest point found at most
  // r away is the nearest. Most points snapped lie close to the road, so the square starts
  // small and doubles.
  for (double r = std::min(m, std::max(0.5, 2.0 * impl_->cell_size));; r = std::min(m, 2.0 * r)) {
    double best = r * r;
    bool found = false;
    Point nearest;
    for_each_edge_near(*impl_, x, y, r, [&](const Point& c, double d2) {
      if (d2 <= best) best = d2, nearest = c, found = true;
    });
    if (found) return confirm(*this, x, y, nearest, best, out) || nearest_confirmed(*this, *impl_, x, y, m, out);
    if (r >= m) return false;
  }
}

}  // namespace catf::map
