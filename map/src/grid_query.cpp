// Queries on a built grid index.
//
// In a boundary cell with reference corner s (top-right of its expanded rectangle), the winding
// number of a ring at q follows from its value at s by two straight paths inside the cell:
// s down to t = (s.x, q.y), then t left to q. Only edges meeting the cell can cross them, so
//   w(q) = w(s) - sum up(e, s) + sum [up(e, t) + right(e, q) - right(e, t)]
// over the ring's local edges, where right/up are the perturbed ray crossings of predicates.h.
// The first two terms are the stored base.
#include <algorithm>
#include <thread>
#include <vector>

#include "grid_layout.h"
#include "predicates.h"

namespace catf::map {

using detail::Block;
using detail::CellEdge;
using detail::Record;

bool GridIndex::Impl::query_boundary(const Block& block, std::uint32_t bit, std::uint32_t column, double x,
                                     double y) const {
  const Record* r = &records[run_starts[run_of(block, bit)]];
  const std::uint32_t polygon_count = r->cell.polygon_count;
  ++r;
  const double tx = corner_x[column];  // t = (s.x, q.y)
  for (std::uint32_t p = 0; p < polygon_count; ++p) {
    const detail::PolygonHeader polygon = r->polygon;
    ++r;
    bool outer_inside = polygon.outer_inside != 0;
    bool in_hole = false;
    for (std::uint32_t k = 0; k < polygon.ring_count; ++k) {
      const detail::RingHeader ring = r->ring;
      ++r;
      int w = ring.base;
      for (const Record* end = r + ring.edge_count; r != end; ++r) {
        const CellEdge& e = r->edge;
        if (detail::on_segment(e.ax, e.ay, e.bx, e.by, x, y)) return true;
        w += detail::crossing_up(e.ax, e.ay, e.bx, e.by, tx, y) + detail::crossing_right(e.ax, e.ay, e.bx, e.by, x, y) -
             detail::crossing_right(e.ax, e.ay, e.bx, e.by, tx, y);
      }
      if (ring.is_hole)
        in_hole = in_hole || w != 0;
      else
        outer_inside = w != 0;
    }
    if (polygon.can_cover && outer_inside && !in_hole) return true;
  }
  return false;
}

std::size_t GridIndex::Impl::memory_bytes() const {
  return sizeof(*this) + corner_x.capacity() * sizeof(double) + corner_y.capacity() * sizeof(double) +
         blocks.capacity() * sizeof(Block) + records.capacity() * sizeof(Record) +
         run_starts.capacity() * sizeof(std::uint32_t);
}

void GridIndex::Impl::finish() {
  stats.nx = nx;
  stats.ny = ny;
  stats.cell_size = cell_size;
  stats.extent = {x0, y0, x0 + nx * cell_size, y0 + ny * cell_size};
  stats.map_extent = map_extent;
  stats.boundary_cells = stats.inside_cells = 0;
  stats.boundary_edge_refs = 0;
  for (const Block& b : blocks) {
    stats.boundary_cells += static_cast<std::size_t>(__builtin_popcountll(b.boundary));
    stats.inside_cells += static_cast<std::size_t>(__builtin_popcountll(b.inside));
  }
  stats.outside_cells = static_cast<std::size_t>(nx) * ny - stats.boundary_cells - stats.inside_cells;
  // Walk the runs to count edges (a cheap pass, done once).
  for (std::size_t k = 0; k < records.size();) {
    const Record* r = &records[k];
    const std::size_t next = k + r->cell.record_count;
    const Record* p = r + 1;
    for (std::uint32_t q = 0; q < r->cell.polygon_count; ++q) {
      const std::uint32_t rings = p->polygon.ring_count;
      ++p;
      for (std::uint32_t g = 0; g < rings; ++g) {
        stats.boundary_edge_refs += p->ring.edge_count;
        p += 1 + p->ring.edge_count;
      }
    }
    k = next;
  }
  stats.bytes = memory_bytes();
}

GridIndex::GridIndex(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
GridIndex::GridIndex(GridIndex&&) noexcept = default;
GridIndex& GridIndex::operator=(GridIndex&&) noexcept = default;
GridIndex::~GridIndex() = default;

const GridStats& GridIndex::stats() const { return impl_->stats; }

bool GridIndex::drivable(double x, double y) const { return impl_->query(x, y); }

void GridIndex::drivable(const double* xs, const double* ys, std::size_t n, std::uint8_t* out) const {
  impl_->query_batch(n, [xs, ys](std::size_t k, double& x, double& y) { x = xs[k]; y = ys[k]; }, out);
}

void GridIndex::drivable(const Point* points, std::size_t n, std::uint8_t* out) const {
  impl_->query_batch(n, [points](std::size_t k, double& x, double& y) { x = points[k].x; y = points[k].y; }, out);
}

namespace {

// Runs query(begin, count) over `threads` threads on contiguous parts of [0, n).
template <class Query>
void split_batch(std::size_t n, unsigned threads, const Query& query) {
  if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
  // Below this size a thread costs more than it saves.
  constexpr std::size_t kMinPerThread = 1 << 15;
  threads = static_cast<unsigned>(std::min<std::size_t>(threads, std::max<std::size_t>(1, n / kMinPerThread)));
  if (threads <= 1) {
    query(0, n);
    return;
  }
  std::vector<std::thread> pool;
  const std::size_t chunk = (n + threads - 1) / threads;
  for (unsigned t = 0; t < threads; ++t) {
    const std::size_t begin = t * chunk;
    pool.emplace_back([&query, begin, count = std::min(chunk, n - begin)] { query(begin, count); });
  }
  for (std::thread& thread : pool) thread.join();
}

}  // namespace

void GridIndex::drivable_parallel(const Point* points, std::size_t n, std::uint8_t* out, unsigned threads) const {
  split_batch(n, threads, [&](std::size_t begin, std::size_t count) { drivable(points + begin, count, out + begin); });
}

void GridIndex::drivable_parallel(const double* xs, const double* ys, std::size_t n, std::uint8_t* out,
                                  unsigned threads) const {
  split_batch(n, threads,
              [&](std::size_t begin, std::size_t count) { drivable(xs + begin, ys + begin, count, out + begin); });
}

}  // namespace catf::map
