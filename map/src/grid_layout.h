// The in-memory layout of a built grid index (internal); docs/design.md, "The grid index".
//
// Two levels: two bits per tile of 8 x 8 cells say "all outside", "all inside" or "mixed",
// and a mixed tile's Block (found by counting the mixed tiles before it in its group of 64)
// describes its cells. The tile bits are 0.4 bytes per 64 cells, small enough to stay in cache,
// so a query far from an edge reads one cached word, near one a 32-byte block too. A boundary cell then reads a short run of u32 words whose edges are references into one
// shared array of ring vertices. Queries read plain arrays through the views below, which point
// either into vectors owned by the index (built) or into a mapped file (loaded).
#pragma once

#include <algorithm>
#include <cstdint>
#include <memory>
#include <vector>

#include "catf/map/grid_index.h"
#include "huge_page_allocator.h"

namespace catf::map {
namespace detail {

// 64 consecutive tiles (row-major over the tiles): bit t & 63 of a tile t is set in `mixed`
// if it has a block, else in `inside` if all its cells are inside. Its block is
// blocks[first_block + the mixed tiles before it in the group].
struct TileGroup {
  std::uint64_t mixed;
  std::uint64_t inside;
  std::uint64_t first_block;
};
static_assert(sizeof(TileGroup) == 24, "tile groups are 24 bytes");

// Bit (row % 8) * 8 + (column % 8) of a block describes one cell: set in `boundary` for a
// boundary cell, else set in `inside` for an inside cell.
struct Block {
  std::uint64_t inside;
  std::uint64_t boundary;
  std::uint64_t first_run;  // index in `run_starts` of the block's first boundary cell
  std::uint64_t unused;     // keeps blocks 32 bytes, two to a cache line
};
static_assert(sizeof(Block) == 32, "blocks are 32 bytes");

// The k-th boundary cell of a block, in bit order, is run_starts[block.first_run + k]: where its
// run of words starts, and the states of its 4 x 4 sub-cells, two bits each (bit 2 * (row * 4 +
// column) on): 0 when an edge bounding the drivable area meets the sub-cell's rectangle grown by
// the margin (the run's exact test decides), 1 all outside, 2 all inside. Most points in a
// boundary cell are answered there, without reading the run.
struct RunStart {
  std::uint32_t word;
  std::uint32_t subcells;
};
static_assert(sizeof(RunStart) == 8, "run starts are 8 bytes");
constexpr std::uint32_t kSubcellShift = 2;  // 4 x 4 sub-cells
constexpr std::uint32_t kSubcells = std::uint32_t{1} << kSubcellShift;

// A boundary cell's run of words:
//   polygon count
//   per polygon with edges in the cell: ring count | outer_inside << 30 | can_cover << 31
//     per ring of it with edges in the cell: base (i32), chain count << 1 | is_hole
//       per chain: first vertex | (edges - 1) << kChainShift
// A chain is edges (v[k], v[k+1]) for consecutive k of the shared vertex array, in which every
// ring is stored with its first vertex repeated at the end. `outer_inside` is the outer ring's
// verdict when it has no edge here; `can_cover` is false when a ring without edges here rules
// the polygon out. base = the ring's winding number at the cell's reference corner s, minus the
// upward-ray crossings at s of its edges in the cell (see grid_query.cpp).
constexpr std::uint32_t kChainShift = 27;
constexpr std::uint32_t kChainVertexMask = (std::uint32_t{1} << kChainShift) - 1;
constexpr std::uint32_t kMaxChainEdges = std::uint32_t{1} << (32 - kChainShift);
constexpr std::uint32_t kRingCountMask = (std::uint32_t{1} << 30) - 1;
// Most boundary cells hold one chain of one ring of one polygon: such a run is two words,
//   kSimpleRun | can_cover << 30 | outer_inside << 29 | is_hole << 28 | base (28-bit signed), chain
// (a polygon count never has bit 31 set).
constexpr std::uint32_t kSimpleRun = std::uint32_t{1} << 31;
constexpr std::int32_t kSimpleBaseLimit = std::int32_t{1} << 27;
// The answer of the run at w for q = (x, y) in its cell, whose t is (tx, y) (grid_query.cpp).
bool run_answer(const std::uint32_t* w, const Point* vertices, double tx, double x, double y);

// Calls f(chain word) for each chain of the run at w, in its order.
template <typename F>
void for_each_chain(const std::uint32_t* w, F f) {
  if (*w & kSimpleRun) {
    f(w[1]);
    return;
  }
  for (std::uint32_t p = *w++; p > 0; --p)
    for (std::uint32_t k = *w++ & kRingCountMask; k > 0; --k) {
      ++w;  // the ring's base winding number
      for (std::uint32_t c = *w++ >> 1; c > 0; --c) f(*w++);
    }
}

// The word of a run's first chain.
inline std::size_t first_chain(const std::uint32_t* words, std::size_t run) {
  return run + ((words[run] & kSimpleRun) ? 1 : 4);
}

// Set bits of v. The build does not assume the POPCNT instruction, and GCC's fallback is a
// library call: this is a dozen inline operations.
inline std::uint32_t popcount64(std::uint64_t v) {
#ifdef __POPCNT__
  return static_cast<std::uint32_t>(__builtin_popcountll(v));
#else
  v = v - ((v >> 1) & 0x5555555555555555ull);
  v = (v & 0x3333333333333333ull) + ((v >> 2) & 0x3333333333333333ull);
  v = (v + (v >> 4)) & 0x0f0f0f0f0f0f0f0full;
  return static_cast<std::uint32_t>((v * 0x0101010101010101ull) >> 56);
#endif
}

constexpr std::uint32_t kBlockShift = 3;  // 8 x 8 cells
constexpr std::uint32_t kBlockMask = 7;

// The batch query's chunks (grid_batch.h). A chunk's points still to be answered: key = place
// in the chunk | (i4 & 31) << kBatchPlaceBits | (j4 & 31) << (kBatchPlaceBits + 5) (the low
// bits of the quarter-cell coordinates: the cell in its tile and the sub-cell in its cell), and
// the index the next stage reads (tile, block, run start, word). Chunks of 2048 points measured
// 1.1-1.3x those of 128 on the large maps: a step's prefetches (at most about 320 KB) still fit
// a 1 MiB L2 cache, and chunks of 4096 did not gain (docs/benchmarks.md).
constexpr std::uint32_t kBatchPlaceBits = 11;
static_assert(kBatchPlaceBits + 10 <= 32, "a key's place and low bits fit 32 bits");
constexpr std::size_t kBatchChunk = std::size_t{1} << kBatchPlaceBits;
constexpr std::size_t kBatchStages = 6;
struct BatchChunk {
  std::size_t begin, count;
  std::uint32_t key[kBatchChunk];
  std::uint32_t index[kBatchChunk];

  static std::uint32_t key_of(std::size_t place, std::uint64_t i4, std::uint64_t j4) {
    return static_cast<std::uint32_t>(place | (i4 & 31) << kBatchPlaceBits | (j4 & 31) << (kBatchPlaceBits + 5));
  }
  static std::uint32_t place(std::uint32_t key) { return key & (kBatchChunk - 1); }
  static std::uint32_t low_i4(std::uint32_t key) { return key >> kBatchPlaceBits & 31; }
  static std::uint32_t low_j4(std::uint32_t key) { return key >> (kBatchPlaceBits + 5); }
};
// This thread's ring of kBatchStages chunks (96 KiB, more than every caller's thread should have
// to give on its stack), reused by each batch it runs.
BatchChunk* batch_ring();

// A read-only array: into an owned vector or a mapped file.
template <typename T>
struct View {
  const T* data = nullptr;
  std::size_t size = 0;
  const T& operator[](std::size_t k) const { return data[k]; }
  template <typename V>
  static View of(const V& v) { return {v.data(), v.size()}; }
};

// The arrays of an index a build owns (a loaded index reads its mapped file instead).
struct Storage {
  std::vector<double> corner_x, corner_y;
  std::vector<TileGroup, HugePageAllocator<TileGroup>> groups;
  std::vector<Block, HugePageAllocator<Block>> blocks;
  std::vector<RunStart, HugePageAllocator<RunStart>> run_starts;
  std::vector<std::uint32_t, HugePageAllocator<std::uint32_t>> words;
  std::vector<Point, HugePageAllocator<Point>> vertices;
};

}  // namespace detail

struct GridIndex::Impl {
  // Grid geometry. Cell (i, j) covers [x0 + i*cs, x0 + (i+1)*cs) x [y0 + j*cs, ...); its
  // expanded rectangle grows by `margin` on each side (far more than any rounding of the
  // cell lookup), and every edge meeting the expanded rectangle is local to the cell.
  double x0 = 0.0, y0 = 0.0, cell_size = 1.0, inv_cell_size = 1.0, margin = 0.0;
  Box map_extent;  // the bounding box of the polygons' vertices
  std::uint32_t nx = 0, ny = 0;  // cells
  std::uint32_t bx = 0, by = 0;  // tiles: ceil(nx / 8), ceil(ny / 8)
  detail::View<double> corner_x;  // per column: x of the expanded rectangle's right side
  detail::View<double> corner_y;  // per row: y of the expanded rectangle's top side
  detail::View<detail::TileGroup> groups;  // ceil(bx * by / 64)
  detail::View<detail::Block> blocks;
  detail::View<detail::RunStart> run_starts;  // per boundary cell, block by block, in bit order
  detail::View<std::uint32_t> words;
  detail::View<Point> vertices;
  detail::Storage owned;                 // a built index's arrays
  std::shared_ptr<const void> mapping;   // a loaded index's file
  GridStats stats;

  // Points the views at `owned`.
  void bind_owned();
  // The answer in the boundary cell of `column` whose run starts at words[word].
  bool query_run(std::size_t word, std::uint32_t column, double x, double y) const {
    return detail::run_answer(&words[word], vertices.data, corner_x[column], x, y);
  }
  std::size_t memory_bytes() const;
  // Fills the cell counts and the size in stats from the arrays (not boundary_edge_refs).
  void finish();
  // Edges over all boundary runs (a walk over every run).
  std::size_t count_edge_refs() const;

  // Finds the sub-cell (RunStart) of a point: quarter-cell coordinates i4, j4 whose cell is
  // (i4 >> 2, j4 >> 2). Scaling by 4 is exact, so this is the cell and sub-cell that
  // (x - x0) / cell_size decides, and the margin covers its rounding. A copy in locals keeps the
  // batch's loops from reloading the fields after every byte they write.
  struct Locator {
    double x0, y0, scale, nx4, ny4;
    bool operator()(double x, double y, std::uint64_t& i4, std::uint64_t& j4) const {
      const double fx = (x - x0) * scale, fy = (y - y0) * scale;
      // Written so that NaN fails the test.
      if (!(fx >= 0.0 && fy >= 0.0 && fx < nx4 && fy < ny4)) return false;
      // Below 2^34 here: the signed conversion is one instruction, the unsigned one is not.
      i4 = static_cast<std::uint64_t>(static_cast<std::int64_t>(fx));
      j4 = static_cast<std::uint64_t>(static_cast<std::int64_t>(fy));
      return true;
    }
  };
  Locator locator() const {
    constexpr double k = detail::kSubcells;
    return {x0, y0, inv_cell_size * k, static_cast<double>(nx) * k, static_cast<double>(ny) * k};
  }
  // From quarter-cell coordinates: the cell's tile, its bit in the tile's block, and the shift
  // of its sub-cell's state in RunStart::subcells.
  std::size_t tile_of(std::uint64_t i4, std::uint64_t j4) const {
    constexpr std::uint32_t shift = detail::kSubcellShift + detail::kBlockShift;
    return static_cast<std::size_t>(j4 >> shift) * bx + static_cast<std::size_t>(i4 >> shift);
  }
  static std::uint32_t bit_of(std::uint64_t i4, std::uint64_t j4) {
    const auto c = [](std::uint64_t q) { return static_cast<std::uint32_t>(q >> detail::kSubcellShift) & detail::kBlockMask; };
    return c(j4) << detail::kBlockShift | c(i4);
  }
  static std::uint32_t subcell_shift(std::uint64_t i4, std::uint64_t j4) {
    constexpr std::uint32_t mask = detail::kSubcells - 1;
    return 2 * ((static_cast<std::uint32_t>(j4) & mask) * detail::kSubcells + (static_cast<std::uint32_t>(i4) & mask));
  }

  bool query(double x, double y) const {
    std::uint64_t i4, j4;
    return locator()(x, y, i4, j4) && answer(i4, j4, x, y);
  }

  // The block of a mixed tile; else null, with `inside` the whole tile's state.
  const detail::Block* block_of(std::size_t tile, bool& inside) const {
    const detail::TileGroup& g = groups[tile >> 6];
    const std::uint64_t mask = std::uint64_t{1} << (tile & 63);
    inside = g.inside & mask;
    if (!(g.mixed & mask)) return nullptr;
    return &blocks[g.first_block + detail::popcount64(g.mixed & (mask - 1))];
  }

  // The answer at (x, y), in the grid at quarter cell (i4, j4).
  bool answer(std::uint64_t i4, std::uint64_t j4, double x, double y) const {
    bool inside;
    const detail::Block* block = block_of(tile_of(i4, j4), inside);
    if (!block) return inside;
    const std::uint32_t bit = bit_of(i4, j4);
    if (!((block->boundary >> bit) & 1)) return (block->inside >> bit) & 1;
    const detail::RunStart r = run_starts[run_of(*block, bit)];
    const std::uint32_t state = (r.subcells >> subcell_shift(i4, j4)) & 3;
    return state ? state == 2 : query_run(r.word, static_cast<std::uint32_t>(i4 >> detail::kSubcellShift), x, y);
  }

  // Index in run_starts of the boundary cell at `bit` of the block.
  static std::size_t run_of(const detail::Block& block, std::uint32_t bit) {
    return block.first_run + detail::popcount64(block.boundary & ((std::uint64_t{1} << bit) - 1));
  }

  template <typename Get>
  void query_batch(std::size_t n, Get get, std::uint8_t* out) const;
};

}  // namespace catf::map

#include "grid_batch.h"
