// Batch queries of the grid index (internal; included by grid_layout.h).
//
// Points go through in chunks, a stage at a time, each stage a loop over the points the one
// before could not answer: their tiles (every point), their blocks (points in mixed tiles),
// their runs' starts and first words (points in boundary cells), then the exact test. A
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
  std::uint32_t mixed_key[kChunk], edge_at[kChunk];
  std::size_t mixed_block[kChunk], edge_run[kChunk];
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
  for (std::size_t begin = 0; begin < n; begin += kChunk) {
    const std::size_t count = std::min(kChunk, n - begin);
    std::uint8_t* o = out + begin;
    std::size_t mixed = 0;
    for (std::size_t k = 0; k < count; ++k) {
      get(begin + k, x, y);
      std::size_t tile = 0;
      std::uint32_t column = 0, bit = 0;  // a point outside the grid keeps these and tile 0
      const bool valid = locate(x, y, tile, column, bit);
      const detail::TileGroup& group = groups[tile >> 6];
      const std::uint64_t mask = std::uint64_t{1} << (tile & 63);
      o[k] = valid & ((group.inside & mask) != 0);
      mixed_key[mixed] = static_cast<std::uint32_t>(k) | bit << 8;
      mixed_block[mixed] = group.first_block + detail::popcount64(group.mixed & (mask - 1));
      mixed += valid & ((group.mixed & mask) != 0);
    }
    std::size_t edges = 0;
    for (std::size_t e = 0; e < mixed; ++e) {
      const detail::Block& b = blocks[mixed_block[e]];
      const std::uint32_t at = mixed_key[e] & 255, bit = mixed_key[e] >> 8;
      o[at] = (b.inside >> bit) & 1;
      edge_at[edges] = at;
      edge_run[edges] = run_of(b, bit);
      edges += (b.boundary >> bit) & 1;
    }
    for (std::size_t e = 0; e < edges; ++e) edge_run[e] = run_starts[edge_run[e]];
    for (std::size_t e = 0; e < edges; ++e)
      __builtin_prefetch(&vertices[words[detail::first_chain(words.data, edge_run[e])] & detail::kChainVertexMask]);
    for (std::size_t e = 0; e < edges; ++e) {
      get(begin + edge_at[e], x, y);
      std::size_t tile = 0;
      std::uint32_t column = 0, bit = 0;
      locate(x, y, tile, column, bit);  // its column again (valid: it reached a block)
      o[edge_at[e]] = query_run(edge_run[e], column, x, y);
    }
  }
}

}  // namespace catf::map
