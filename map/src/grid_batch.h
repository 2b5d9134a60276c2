// Batch queries of the grid index (internal; included by grid_layout.h).
//
// Points go through in chunks, and each chunk through six stages, each a loop over the points
// the stage before could not answer: locate the cell (every point), read its tile's group word,
// its block (points in mixed tiles), its run start and sub-cells (points in boundary cells), the
// run's first chain (points in sub-cells an edge meets), and the exact test. Chunks move through
// the stages one step apart, like a pipeline, and each stage fetches what the next stage of
// its chunk reads a step later, so a cache miss has a step's work of the other chunks to hide
// behind (the large maps' arrays are far beyond the caches, and a miss on the 2-core VM costs
// about 500 cycles). Within a step the late stages go first, so the few prefetches they issue
// are not queued behind the many of the early ones. Within a stage the loads are independent,
// and the lists are compacted without branches (a mixed tile is a coin toss on mixed ground).
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>

namespace catf::map {

// One function of about 120 lines, over the library's 80 (issue 39), kept whole as the hot loop
// that rule leaves alone: its steps are already named (the six stage lambdas, a short loop each,
// and the pipeline's driver at the end), and as lambdas of one instantiation they share the point
// getter, the answers and the locator by reference and inline into the driver's switch. Split
// into one member function per stage it measured slower: 0.967x (0.960-0.981) on uniform points
// of the 29 km2 tiled Argoverse map and 0.947x (0.90-1.06) on the 102 km2 city, five alternating
// runs of map_bench each, the 2-core EPYC VM, 2026-12-24 (docs/benchmarks.md).
template <typename Get>
void GridIndex::Impl::query_batch(std::size_t n, Get get, std::uint8_t* out) const {
  double x, y;
  std::uint64_t i4, j4;  // quarter-cell coordinates (Locator)
  const Locator locate = locator();
  // Tile groups and blocks within 64 KiB (the smallest maps): the plain loop is faster for
  // uniform points there, the stages for trajectories. The stages keep their indexes in 32 bits
  // (a larger grid, impossible in practice, takes the plain loop too).
  const bool small = (groups.size * sizeof(detail::TileGroup) + blocks.size * sizeof(detail::Block)) < (std::size_t{64} << 10);
  if (small || std::max(groups.size * 64, run_starts.size) > 0xffffffffu) {
    for (std::size_t k = 0; k < n; ++k) {  // all in cache: a point at a time
      get(k, x, y);
      out[k] = locate(x, y, i4, j4) && answer(i4, j4, x, y);
    }
    return;
  }
  using detail::BatchChunk;
  constexpr std::size_t kChunk = detail::kBatchChunk, kStages = detail::kBatchStages;
  BatchChunk* const ring = detail::batch_ring();
  const auto locate_all = [&](BatchChunk& c) {
    std::size_t found = 0;
    std::memset(out + c.begin, 0, c.count);
    for (std::size_t k = 0; k < c.count; ++k) {
      get(c.begin + k, x, y);
      i4 = j4 = 0;  // a point outside the grid keeps these, and is dropped
      const bool valid = locate(x, y, i4, j4);
      const std::size_t tile = tile_of(i4, j4);
      __builtin_prefetch(&groups[tile >> 6]);
      c.key[found] = BatchChunk::key_of(k, i4, j4);
      c.index[found] = static_cast<std::uint32_t>(tile);
      found += valid;
    }
    c.count = found;
  };
  const auto read_tiles = [&](BatchChunk& c) {
    std::size_t found = 0;
    for (std::size_t e = 0; e < c.count; ++e) {
      const std::size_t t = c.index[e];
      const detail::TileGroup& g = groups[t >> 6];
      const std::uint64_t mask = std::uint64_t{1} << (t & 63);
      out[c.begin + BatchChunk::place(c.key[e])] = (g.inside & mask) != 0;
      c.key[found] = c.key[e];
      c.index[found] = static_cast<std::uint32_t>(g.first_block + detail::popcount64(g.mixed & (mask - 1)));
      found += (g.mixed & mask) != 0;
    }
    c.count = found;
    for (std::size_t e = 0; e < found; ++e) __builtin_prefetch(&blocks[c.index[e]]);
  };
  const auto read_blocks = [&](BatchChunk& c) {
    std::size_t found = 0;
    for (std::size_t e = 0; e < c.count; ++e) {
      const detail::Block& b = blocks[c.index[e]];
      const std::uint32_t b_bit = bit_of(BatchChunk::low_i4(c.key[e]), BatchChunk::low_j4(c.key[e]));
      out[c.begin + BatchChunk::place(c.key[e])] = (b.inside >> b_bit) & 1;
      c.key[found] = c.key[e];
      c.index[found] = static_cast<std::uint32_t>(run_of(b, b_bit));
      found += (b.boundary >> b_bit) & 1;
    }
    c.count = found;
    for (std::size_t e = 0; e < found; ++e) __builtin_prefetch(&run_starts[c.index[e]]);
  };
  const auto read_runs = [&](BatchChunk& c) {
    std::size_t found = 0;  // the points whose sub-cell is not decided
    for (std::size_t e = 0; e < c.count; ++e) {
      const detail::RunStart r = run_starts[c.index[e]];
      const std::uint32_t at = BatchChunk::place(c.key[e]);
      const std::uint32_t state = (r.subcells >> subcell_shift(BatchChunk::low_i4(c.key[e]), BatchChunk::low_j4(c.key[e]))) & 3;
      out[c.begin + at] = state >> 1;
      c.key[found] = c.key[e];
      c.index[found] = r.word;
      found += state == 0;
    }
    c.count = found;
    for (std::size_t e = 0; e < found; ++e) __builtin_prefetch(&words[c.index[e]]);
  };
  // The first chain's first and last vertices (often in the next line) are loaded, not
  // prefetched: on the large maps the exact stage still stalled on prefetched vertices, and
  // loading them in this short loop measured 1.04-1.10x along trajectories (docs/benchmarks.md).
  double touched = 0.0;
  const auto read_words = [&](BatchChunk& c) {
    for (std::size_t e = 0; e < c.count; ++e) {
      const std::uint32_t chain = words[detail::first_chain(words.data, c.index[e])];
      const Point* v = &vertices[chain & detail::kChainVertexMask];
      touched += v[0].x + v[(chain >> detail::kChainShift) + 1].y;
    }
  };
  const auto exact = [&](BatchChunk& c) {
    for (std::size_t e = 0; e < c.count; ++e) {
      const std::uint32_t at = BatchChunk::place(c.key[e]);
      get(c.begin + at, x, y);
      locate(x, y, i4, j4);  // its column again (valid: it reached a block)
      out[c.begin + at] = query_run(c.index[e], static_cast<std::uint32_t>(i4 >> detail::kSubcellShift), x, y);
    }
  };
  const std::size_t chunks = (n + kChunk - 1) / kChunk;
  for (std::size_t step = 0; step + 1 < chunks + kStages; ++step) {
    for (std::size_t s = kStages; s-- > 0;) {  // stage s works on chunk step - s, late stages first
      if (step < s || step - s >= chunks) continue;
      const std::size_t chunk = step - s;
      BatchChunk& c = ring[chunk % kStages];
      switch (s) {
        case 0:
          c.begin = chunk * kChunk;
          c.count = std::min(kChunk, n - c.begin);
          locate_all(c);
          break;
        case 1: read_tiles(c); break;
        case 2: read_blocks(c); break;
        case 3: read_runs(c); break;
        case 4: read_words(c); break;
        default: exact(c); break;
      }
    }
  }
  volatile double keep = touched;  // keeps the loads
  (void)keep;
}

}  // namespace catf::map
