// Batch queries of the grid index (internal; included by grid_layout.h).
//
// Points go through in chunks, a stage at a time, each stage a loop over the points the one
// before could not answer: their tiles (every point), their blocks (points in mixed tiles),
// their runs' starts and sub-cells (points in boundary cells), the first words of the runs
// (points in sub-cells an edge meets), then the exact test. A
// stage's loads are independent of each other, so the core overlaps their misses by itself,
// and the lists are filled without branches (a mixed tile is a coin toss on mixed ground).
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>

namespace catf::map {

template <typename Get>
void GridIndex::Impl::query_batch(std::size_t n, Get get, std::uint8_t* out) const {
  constexpr std::size_t kChunk = 256;  // a point's place in its chunk fits 8 bits, its cell's bit 6 more
  std::uint32_t edge_at[kChunk];
  std::size_t edge_run[kChunk];
  double x, y;
  if ((groups.size * sizeof(detail::TileGroup) + blocks.size * sizeof(detail::Block)) < (std::size_t{256} << 10)) {
    std::size_t tile;
    std::uint32_t column, bit;
    for (std::size_t k = 0; k < n; ++k) {
      get(k, x, y);
      out[k] = locate(x, y, tile, column, bit) && answer(tile, bit, column, x, y);
    }
    return;
  }
  // The next chunk's tiles are looked up, and its blocks fetched, before this chunk's later
  // stages run, so that those misses overlap this chunk's work.
  struct Mixed {  // a chunk's points in mixed tiles
    std::uint32_t key[kChunk];  // place in the chunk | cell bit << 8
    std::size_t block[kChunk];
    std::size_t count;
  } mixed[2];
  const auto tiles = [&](std::size_t begin, Mixed& m) {
    const std::size_t count = std::min(kChunk, n - begin);
    std::uint8_t* o = out + begin;
    std::size_t found = 0;
    for (std::size_t k = 0; k < count; ++k) {
      get(begin + k, x, y);
      std::size_t tile = 0;
      std::uint32_t column = 0, bit = 0;  // a point outside the grid keeps these and tile 0
      const bool valid = locate(x, y, tile, column, bit);
      const detail::TileGroup& group = groups[tile >> 6];
      const std::uint64_t mask = std::uint64_t{1} << (tile & 63);
      o[k] = valid & ((group.inside & mask) != 0);
      m.key[found] = static_cast<std::uint32_t>(k) | bit << 8;
      m.block[found] = group.first_block + detail::popcount64(group.mixed & (mask - 1));
      found += valid & ((group.mixed & mask) != 0);
    }
    for (std::size_t e = 0; e < found; ++e) __builtin_prefetch(&blocks[m.block[e]]);
    m.count = found;
  };
  tiles(0, mixed[0]);
  for (std::size_t begin = 0, c = 0; begin < n; begin += kChunk, c ^= 1) {
    if (begin + kChunk < n) tiles(begin + kChunk, mixed[c ^ 1]);
    const Mixed& m = mixed[c];
    std::uint8_t* o = out + begin;
    std::size_t edges = 0;
    for (std::size_t e = 0; e < m.count; ++e) {
      const detail::Block& b = blocks[m.block[e]];
      const std::uint32_t at = m.key[e] & 255, bit = m.key[e] >> 8;
      o[at] = (b.inside >> bit) & 1;
      edge_at[edges] = at;
      edge_run[edges] = run_of(b, bit);
      edges += (b.boundary >> bit) & 1;
    }
    std::size_t exact = 0;  // the points whose sub-cell is not decided, compacted in place
    for (std::size_t e = 0; e < edges; ++e) {
      const detail::RunStart r = run_starts[edge_run[e]];
      const std::uint32_t at = edge_at[e];
      get(begin + at, x, y);
      const std::uint32_t state = subcell_state(r.subcells, x, y);
      o[at] = state >> 1;
      edge_at[exact] = at;
      edge_run[exact] = r.word;
      exact += state == 0;
    }
    for (std::size_t e = 0; e < exact; ++e)
      __builtin_prefetch(&vertices[words[detail::first_chain(words.data, edge_run[e])] & detail::kChainVertexMask]);
    for (std::size_t e = 0; e < exact; ++e) {
      get(begin + edge_at[e], x, y);
      std::size_t tile = 0;
      std::uint32_t column = 0, bit = 0;
      locate(x, y, tile, column, bit);  // its column again (valid: it reached a block)
      o[edge_at[e]] = query_run(edge_run[e], column, x, y);
    }
  }
}

}  // namespace catf::map
