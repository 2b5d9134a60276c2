// The in-memory layout of a built grid index (internal). Plain arrays, so that save/load is a
// straight copy, and laid out for few cache misses: a query in an inside or outside cell reads
// one 32-byte block; a query in a boundary cell then reads one contiguous run of records.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

#include "catf/map/grid_index.h"
#include "huge_page_allocator.h"

namespace catf::map {
namespace detail {

// Cells are grouped in blocks of 8 x 8. Bit (row % 8) * 8 + (column % 8) of a block describes
// one cell: set in `boundary` for a boundary cell, else set in `inside` for an inside cell.
struct Block {
  std::uint64_t inside;
  std::uint64_t boundary;
  std::uint64_t first_run;  // index in `run_starts` of the block's first boundary cell
  std::uint64_t unused;     // keeps blocks 32 bytes, two to a cache line
};

// Every record is 32 bytes. A boundary cell is a run of records: a CellHeader, then per polygon
// with edges in the cell a PolygonHeader, then per ring of it with edges in the cell a
// RingHeader followed by the ring's edges. The k-th boundary cell of a block (in bit order)
// starts at records[run_starts[block.first_run + k]].
struct CellHeader {
  std::uint32_t record_count;  // records in this cell's run, this header included
  std::uint32_t polygon_count;
  std::uint32_t unused[6];
};

// Rings of the polygon without edges in the cell keep their winding number over the whole
// cell: `outer_inside` is the outer ring's verdict when it has no edge here, and `can_cover`
// is false when a ring without edges here rules the polygon out (outer ring not winding, or a
// hole winding); then only the polygon's edges count.
struct PolygonHeader {
  std::uint32_t ring_count;
  std::uint32_t outer_inside;
  std::uint32_t can_cover;
  std::uint32_t unused[5];
};

// base = the ring's winding number at the cell's reference corner s, minus the upward-ray
// crossings at s of its edges in the cell (see grid_query.cpp).
struct RingHeader {
  std::int32_t base;
  std::uint32_t edge_count;
  std::uint32_t is_hole;
  std::uint32_t unused[5];
};

struct CellEdge {
  double ax, ay, bx, by;
};

union Record {
  CellHeader cell;
  PolygonHeader polygon;
  RingHeader ring;
  CellEdge edge;
};
static_assert(sizeof(Record) == 32 && sizeof(Block) == 32, "records and blocks are 32 bytes");

constexpr std::uint32_t kBlockShift = 3;  // 8 x 8 cells
constexpr std::uint32_t kBlockMask = 7;

}  // namespace detail

struct GridIndex::Impl {
  // Grid geometry. Cell (i, j) covers [x0 + i*cs, x0 + (i+1)*cs) x [y0 + j*cs, ...); its
  // expanded rectangle grows by `margin` on each side (far more than any rounding of the
  // cell lookup), and every edge meeting the expanded rectangle is local to the cell.
  double x0 = 0.0, y0 = 0.0, cell_size = 1.0, inv_cell_size = 1.0, margin = 0.0;
  Box map_extent;  // the bounding box of the polygons' vertices
  std::uint32_t nx = 0, ny = 0;  // cells
  std::uint32_t bx = 0, by = 0;  // blocks: ceil(nx / 8), ceil(ny / 8)
  std::vector<double> corner_x;  // per column: x of the expanded rectangle's right side
  std::vector<double> corner_y;  // per row: y of the expanded rectangle's top side
  std::vector<detail::Block, detail::HugePageAllocator<detail::Block>> blocks;
  std::vector<detail::Record, detail::HugePageAllocator<detail::Record>> records;
  std::vector<std::uint32_t> run_starts;  // per boundary cell, block by block, in bit order
  GridStats stats;

  bool query_boundary(const detail::Block& block, std::uint32_t bit, std::uint32_t column, double x, double y) const;
  std::size_t memory_bytes() const;
  // Fills the cell counts and the size in stats from the arrays.
  void finish();

  // The block holding (x, y) and the cell's column and bit in it; nullptr outside the grid.
  const detail::Block* locate(double x, double y, std::uint32_t& column, std::uint32_t& bit) const {
    const double fx = (x - x0) * inv_cell_size;
    const double fy = (y - y0) * inv_cell_size;
    // Written so that NaN fails the test.
    if (!(fx >= 0.0 && fy >= 0.0 && fx < static_cast<double>(nx) && fy < static_cast<double>(ny))) return nullptr;
    const auto i = static_cast<std::uint32_t>(fx);
    const auto j = static_cast<std::uint32_t>(fy);
    column = i;
    bit = ((j & detail::kBlockMask) << detail::kBlockShift) | (i & detail::kBlockMask);
    return &blocks[static_cast<std::size_t>(j >> detail::kBlockShift) * bx + (i >> detail::kBlockShift)];
  }

  bool query(double x, double y) const {
    std::uint32_t column, bit;
    const detail::Block* block = locate(x, y, column, bit);
    return answer(block, bit, column, x, y);
  }

  bool answer(const detail::Block* block, std::uint32_t bit, std::uint32_t column, double x, double y) const {
    if (!block) return false;
    if ((block->boundary >> bit) & 1) return query_boundary(*block, bit, column, x, y);
    return (block->inside >> bit) & 1;
  }

  // Index in run_starts of the boundary cell at `bit` of the block.
  static std::size_t run_of(const detail::Block& block, std::uint32_t bit) {
    return block.first_run + static_cast<std::size_t>(__builtin_popcountll(block.boundary & ((std::uint64_t{1} << bit) - 1)));
  }

  // Batch queries. On a grid too big for the caches, the memory a query will read is fetched
  // ahead in a pipeline over the coming points: the cell's block kAhead points early, then for
  // a boundary cell its entry in run_starts, then its records. Get(k, x, y) reads point k.
  template <typename Get>
  void query_batch(std::size_t n, Get get, std::uint8_t* out) const {
    double x, y;
    std::uint32_t column, bit;
    if (blocks.size() * sizeof(detail::Block) < (std::size_t{1} << 20)) {
      for (std::size_t k = 0; k < n; ++k) {
        get(k, x, y);
        const detail::Block* block = locate(x, y, column, bit);  // sets column and bit
        out[k] = answer(block, bit, column, x, y);
      }
      return;
    }
    constexpr std::size_t kAhead = 24, kRing = 32;  // kRing: a power of two above kAhead
    struct Located {
      const detail::Block* block;
      std::uint32_t column, bit;
    } ring[kRing];
    auto boundary = [](const Located& l) { return l.block && ((l.block->boundary >> l.bit) & 1); };
    auto stage = [&](std::size_t k) {
      get(k, x, y);
      Located& l = ring[k & (kRing - 1)];
      l.block = locate(x, y, l.column, l.bit);
      if (l.block) __builtin_prefetch(l.block);
    };
    for (std::size_t k = 0; k < std::min(n, kAhead); ++k) stage(k);
    for (std::size_t k = 0; k < n; ++k) {
      if (k + kAhead < n) stage(k + kAhead);
      if (k + 2 * kAhead / 3 < n) {
        const Located& l = ring[(k + 2 * kAhead / 3) & (kRing - 1)];
        if (boundary(l)) __builtin_prefetch(&run_starts[run_of(*l.block, l.bit)]);
      }
      if (k + kAhead / 3 < n) {
        const Located& l = ring[(k + kAhead / 3) & (kRing - 1)];
        if (boundary(l)) {
          const detail::Record* run = &records[run_starts[run_of(*l.block, l.bit)]];
          __builtin_prefetch(run);
          __builtin_prefetch(reinterpret_cast<const char*>(run) + 64);
          __builtin_prefetch(reinterpret_cast<const char*>(run) + 128);
        }
      }
      const Located& l = ring[k & (kRing - 1)];
      get(k, x, y);
      out[k] = answer(l.block, l.bit, l.column, x, y);
    }
  }
};

}  // namespace catf::map
