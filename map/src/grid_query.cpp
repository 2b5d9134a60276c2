// Queries on a built grid index.
//
// In a boundary cell with reference corner s (top-right of its expanded rectangle), the winding
// number of a ring at q follows from its value at s by two straight paths inside the cell:
// s down to t = (s.x, q.y), then t left to q. Only edges meeting the cell can cross them, so
//   w(q) = w(s) - sum up(e, s) + sum [up(e, t) + right(e, q) - right(e, t)]
// over the ring's local edges, where right/up are the perturbed ray crossings of predicates.h.
// The first two terms are the stored base. The edges of a ring in the cell are chains of
// consecutive vertices of the shared vertex array (grid_layout.h).
#include <algorithm>
#include <thread>
#include <vector>

#include "grid_layout.h"
#include "predicates.h"

namespace catf::map {

using detail::Block;

namespace {

// The winding number change of the chain at `chain` from t = (tx, y) to q = (x, y) plus its
// upward crossings from s down to t (detail::edge_winding); sets `on_edge` when q lies on one
// of its edges.
int chain_winding(const Point* vertices, std::uint32_t chain, double tx, double x, double y, bool& on_edge) {
  int w = 0;
  const Point* v = &vertices[chain & detail::kChainVertexMask];
  for (const Point* end = v + (chain >> detail::kChainShift) + 1; v != end; ++v) {
    w += detail::edge_winding(v[0].x, v[0].y, v[1].x, v[1].y, tx, x, y, on_edge);
    if (on_edge) return 0;
  }
  return w;
}

}  // namespace

bool detail::run_answer(const std::uint32_t* w, const Point* vertices, double tx, double x, double y) {
  if (*w & detail::kSimpleRun) {  // one polygon, one ring, one chain
    const std::uint32_t head = w[0];
    bool on_edge = false;
    const auto base = static_cast<std::int32_t>(head << 4) >> 4;  // 28-bit signed
    const int winding = base + chain_winding(vertices, w[1], tx, x, y, on_edge);
    if (on_edge) return true;
    const bool is_hole = (head >> 28) & 1;
    const bool outer_inside = is_hole ? ((head >> 29) & 1) : winding != 0;
    const bool in_hole = is_hole && winding != 0;
    return ((head >> 30) & 1) && outer_inside && !in_hole;
  }
  const std::uint32_t polygon_count = *w++;
  for (std::uint32_t p = 0; p < polygon_count; ++p) {
    const std::uint32_t polygon = *w++;
    bool outer_inside = (polygon >> 30) & 1;
    bool in_hole = false;
    for (std::uint32_t k = polygon & detail::kRingCountMask; k > 0; --k) {
      int winding = static_cast<std::int32_t>(*w++);
      const std::uint32_t ring = *w++;
      for (std::uint32_t c = ring >> 1; c > 0; --c) {
        bool on_edge = false;
        winding += chain_winding(vertices, *w++, tx, x, y, on_edge);
        if (on_edge) return true;
      }
      if (ring & 1)
        in_hole = in_hole || winding != 0;
      else
        outer_inside = winding != 0;
    }
    if ((polygon >> 31) && outer_inside && !in_hole) return true;
  }
  return false;
}

void GridIndex::Impl::bind_owned() {
  using detail::View;
  corner_x = View<double>::of(owned.corner_x);
  corner_y = View<double>::of(owned.corner_y);
  groups = View<detail::TileGroup>::of(owned.groups);
  blocks = View<Block>::of(owned.blocks);
  run_starts = View<detail::RunStart>::of(owned.run_starts);
  words = View<std::uint32_t>::of(owned.words);
  vertices = View<Point>::of(owned.vertices);
}

// What the queries read (a loaded index's views cover its mapped file).
std::size_t GridIndex::Impl::memory_bytes() const {
  return sizeof(*this) + (corner_x.size + corner_y.size) * sizeof(double) + groups.size * sizeof(detail::TileGroup) +
         blocks.size * sizeof(Block) + run_starts.size * sizeof(detail::RunStart) + words.size * sizeof(std::uint32_t) +
         vertices.size * sizeof(Point);
}

std::size_t GridIndex::Impl::count_edge_refs() const {
  std::size_t refs = 0;
  for (std::size_t r = 0; r < run_starts.size; ++r)
    detail::for_each_chain(&words[run_starts[r].word],
                           [&](std::uint32_t chain) { refs += (chain >> detail::kChainShift) + 1; });
  return refs;
}

void GridIndex::Impl::finish() {
  stats.nx = nx;
  stats.ny = ny;
  stats.cell_size = cell_size;
  stats.extent = {x0, y0, x0 + nx * cell_size, y0 + ny * cell_size};
  stats.map_extent = map_extent;
  stats.boundary_cells = stats.inside_cells = 0;
  for (std::size_t k = 0; k < groups.size; ++k)  // only whole tiles are all inside
    stats.inside_cells += 64 * static_cast<std::size_t>(__builtin_popcountll(groups[k].inside));
  for (std::size_t k = 0; k < blocks.size; ++k) {
    const Block& b = blocks[k];
    stats.boundary_cells += static_cast<std::size_t>(__builtin_popcountll(b.boundary));
    stats.inside_cells += static_cast<std::size_t>(__builtin_popcountll(b.inside));
  }
  stats.outside_cells = static_cast<std::size_t>(nx) * ny - stats.boundary_cells - stats.inside_cells;
  stats.decided_subcells = 0;
  for (std::size_t r = 0; r < run_starts.size; ++r) {
    const std::uint32_t s = run_starts[r].subcells;
    stats.decided_subcells += static_cast<std::size_t>(__builtin_popcount((s | s >> 1) & 0x55555555u));
  }
  stats.tiles = static_cast<std::size_t>(bx) * by;
  stats.blocks = blocks.size;
  stats.bytes = memory_bytes();
}

detail::BatchChunk* detail::batch_ring() {
  thread_local BatchChunk ring[kBatchStages];
  return ring;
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
