// Batch queries of the grid index (internal; included by grid_layout.h).
//
// On a grid too big for the caches, the memory a query will read is fetched ahead in a
// pipeline over the coming points, one dependent step per stage: the tile's group, its block, the
// cell's entry in run_starts, its words, and the vertices of its first chain. Each stage runs
// kStep points after the one before, so each load has had kStep queries' time to arrive.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>

namespace catf::map {

template <typename Get>
void GridIndex::Impl::query_batch(std::size_t n, Get get, std::uint8_t* out) const {
  double x, y;
  std::size_t tile;
  std::uint32_t column, bit;
  // Tile groups and blocks that fit well within L2 need no pipeline (nor a grid without blocks,
  // which the pipeline reads).
  if ((groups.size * sizeof(detail::TileGroup) + blocks.size * sizeof(detail::Block)) < (std::size_t{256} << 10) ||
      blocks.size == 0) {
    for (std::size_t k = 0; k < n; ++k) {
      get(k, x, y);
      out[k] = locate(x, y, tile, column, bit) && answer(tile, bit, column, x, y);
    }
    return;
  }
  constexpr std::size_t kStep = 20, kAhead = kStep * 5, kRing = 128;  // five stages; kRing > kAhead, 2^k
  // The stages choose with selects rather than branches where they can: which of tile-level
  // or block-level answer applies is a coin toss on mixed ground, a mispredicted branch each.
  struct Located {
    std::size_t tile;
    std::uint32_t column, bit;
    std::size_t block;   // the tile's block if mixed, else 0 (read, never used)
    std::size_t run;     // a boundary cell's index in run_starts, then its first word
    std::uint8_t valid;  // inside the grid
    std::uint8_t mixed, verdict, boundary;
  } ring[kRing];
  auto at = [&](std::size_t k) -> Located& { return ring[k & (kRing - 1)]; };
  auto locate_point = [&](std::size_t k) {
    Located& l = at(k);
    get(k, x, y);
    l.tile = 0, l.column = 0, l.bit = 0;  // a point outside the grid keeps these: later stages shift by bit
    l.valid = locate(x, y, l.tile, l.column, l.bit);
    __builtin_prefetch(&groups[l.tile >> 6]);
  };
  // Masks, not ?:, which the compiler turns back into branches.
  auto fetch_block = [&](Located& l) {
    const detail::TileGroup& group = groups[l.tile >> 6];
    const std::uint64_t mask = std::uint64_t{1} << (l.tile & 63);
    l.mixed = (group.mixed & mask) != 0;
    l.verdict = l.valid & ((group.inside & mask) != 0);
    const std::size_t block = group.first_block + detail::popcount64(group.mixed & (mask - 1));
    l.block = block & (std::size_t{0} - l.mixed);
    __builtin_prefetch(&blocks[l.block]);
  };
  auto fetch_run_start = [&](Located& l) {
    const detail::Block& b = blocks[l.block];
    const std::uint8_t in_block = (b.inside >> l.bit) & 1;
    const std::uint8_t keep = static_cast<std::uint8_t>(l.mixed - 1);  // 0xff if not mixed, else 0
    l.verdict = static_cast<std::uint8_t>((l.verdict & keep) | (l.valid & in_block & ~keep));
    l.boundary = l.valid & l.mixed & ((b.boundary >> l.bit) & 1);
    if (l.boundary) {
      l.run = run_of(b, l.bit);
      __builtin_prefetch(&run_starts[l.run]);
    }
  };
  auto fetch_words = [&](Located& l) {
    if (!l.boundary) return;
    l.run = run_starts[l.run];
    __builtin_prefetch(&words[l.run]);
  };
  auto fetch_vertices = [&](Located& l) {
    if (l.boundary) __builtin_prefetch(&vertices[words[detail::first_chain(words.data, l.run)] & detail::kChainVertexMask]);
  };
  // Point k is located at step k - kAhead and answered at step k; steps below 0 are the warm-up.
  const std::ptrdiff_t total = static_cast<std::ptrdiff_t>(n);
  auto step = [&](std::ptrdiff_t k, auto in_range) {
    if (in_range(k + 5 * kStep)) locate_point(k + 5 * kStep);
    if (in_range(k + 4 * kStep)) fetch_block(at(k + 4 * kStep));
    if (in_range(k + 3 * kStep)) fetch_run_start(at(k + 3 * kStep));
    if (in_range(k + 2 * kStep)) fetch_words(at(k + 2 * kStep));
    if (in_range(k + kStep)) fetch_vertices(at(k + kStep));
    if (k >= 0) {
      const Located& l = at(k);
      if (l.boundary) {
        get(k, x, y);
        out[k] = query_run(l.run, l.column, x, y);
      } else {
        out[k] = l.verdict;
      }
    }
  };
  auto any = [total](std::ptrdiff_t p) { return p >= 0 && p < total; };
  auto all = [](std::ptrdiff_t) { return true; };
  const std::ptrdiff_t ahead = static_cast<std::ptrdiff_t>(kAhead);
  for (std::ptrdiff_t k = -ahead; k < 0; ++k) step(k, any);        // warm-up
  for (std::ptrdiff_t k = 0; k < total - ahead; ++k) step(k, all);  // steady state, no bounds
  for (std::ptrdiff_t k = std::max<std::ptrdiff_t>(0, total - ahead); k < total; ++k) step(k, any);
}

}  // namespace catf::map
