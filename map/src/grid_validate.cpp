// Validation of index files: a crafted or corrupted file must end in MapError, never in a read
// out of bounds, so each reference a query follows is checked once here.
#include "grid_validate.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include "catf/map/error.h"
#include "grid_file.h"

namespace catf::map::detail {
namespace {

[[noreturn]] void fail(const std::string& name, const std::string& why) {
  throw MapError(name + ": not a valid catf index file: " + why);
}

const FileHeader& check_header(const char* data, std::size_t size, const std::string& name) {
  // Magic and version first, so an old file is named as one whatever its size.
  std::uint32_t version = 0;
  if (size < 12 || std::memcmp(data, kFileMagic, sizeof(kFileMagic)) != 0) fail(name, "wrong magic");
  std::memcpy(&version, data + 8, sizeof(version));
  if (version != kFileVersion)
    fail(name, "version " + std::to_string(version) + ", this build reads version " + std::to_string(kFileVersion) +
                   (version < kFileVersion ? " (written by an older catf; rebuild it with `catf index`)" : ""));
  if (size < sizeof(FileHeader) + sizeof(std::uint64_t)) fail(name, "truncated (" + std::to_string(size) + " bytes)");
  const auto& h = *reinterpret_cast<const FileHeader*>(data);
  if (h.endian != kEndianMark) fail(name, "written on a machine of another byte order");
  if (h.file_size != size) fail(name, "truncated or extended: " + std::to_string(size) + " bytes, the header says " + std::to_string(h.file_size));
  std::uint64_t stored;
  std::memcpy(&stored, data + size - sizeof(stored), sizeof(stored));
  if (file_checksum(data, size - sizeof(stored)) != stored) fail(name, "checksum mismatch (corrupted or truncated)");
  return h;
}

// Each array must sit where save() puts it: aligned, in order, within the file.
template <typename T>
View<T> array_at(const char* data, std::size_t size, const FileHeader& h, FileArray a, std::size_t& end,
                 const std::string& name) {
  const std::size_t start = (end + kArrayAlign - 1) / kArrayAlign * kArrayAlign;
  const std::size_t room = size - sizeof(std::uint64_t) - start;
  if (h.offset[a] != start || start > size - sizeof(std::uint64_t) || h.count[a] > room / sizeof(T))
    fail(name, "array " + std::to_string(a) + " out of range");
  end = start + h.count[a] * sizeof(T);
  return {reinterpret_cast<const T*>(data + start), static_cast<std::size_t>(h.count[a])};
}

template <typename T>
bool all_finite(const View<T>& v) {
  for (std::size_t k = 0; k < v.size; ++k)
    if (!std::isfinite(v[k])) return false;
  return true;
}

bool all_finite(const View<Point>& v) {
  for (std::size_t k = 0; k < v.size; ++k)
    if (!std::isfinite(v[k].x) || !std::isfinite(v[k].y)) return false;
  return true;
}

void check_geometry(const GridIndex::Impl& g, const std::string& name) {
  if (!std::isfinite(g.x0) || !std::isfinite(g.y0) || !(g.cell_size > 0.0) || !std::isfinite(g.cell_size) ||
      !(g.margin >= 0.0) || !std::isfinite(g.margin) || g.nx == 0 || g.ny == 0)
    fail(name, "bad grid geometry");
  const Box& e = g.map_extent;
  if (!std::isfinite(e.min_x) || !std::isfinite(e.min_y) || !std::isfinite(e.max_x) || !std::isfinite(e.max_y) || e.empty())
    fail(name, "bad map extent");
  if (g.corner_x.size != g.nx || g.corner_y.size != g.ny || g.groups.size != (std::size_t{g.bx} * g.by + 63) / 64)
    fail(name, "array sizes do not match the grid");
  if (!all_finite(g.corner_x) || !all_finite(g.corner_y) || !all_finite(g.vertices)) fail(name, "non-finite coordinate");
}

// Returns the word after the run starting at w, adding its edges to `refs`; fails on any
// reference out of range.
std::size_t check_run(const GridIndex::Impl& g, std::size_t w, std::size_t& refs, const std::string& name) {
  const std::size_t words = g.words.size, vertices = g.vertices.size;
  if (w < words && (g.words[w] & kSimpleRun)) {  // two words: the head and one chain
    if (w + 2 > words) fail(name, "boundary run out of range");
    const std::uint32_t chain = g.words[w + 1];
    const std::size_t edges = (chain >> kChainShift) + 1;
    if (std::size_t{chain & kChainVertexMask} + edges >= vertices) fail(name, "edge chain beyond the vertices");
    refs += edges;
    return w + 2;
  }
  auto word = [&](std::size_t k) {
    if (k >= words) fail(name, "boundary run out of range");
    return g.words[k];
  };
  const std::uint32_t polygons = word(w++);
  if (polygons == 0) fail(name, "empty boundary run");
  for (std::uint32_t p = 0; p < polygons; ++p) {
    const std::uint32_t rings = word(w++) & kRingCountMask;
    if (rings == 0) fail(name, "polygon without rings in a boundary run");
    for (std::uint32_t r = 0; r < rings; ++r) {
      word(w++);  // the base winding number: any value
      const std::uint32_t chains = word(w++) >> 1;
      if (chains == 0) fail(name, "ring without edges in a boundary run");
      for (std::uint32_t c = 0; c < chains; ++c) {
        const std::uint32_t chain = word(w++);
        const std::size_t edges = (chain >> kChainShift) + 1;
        if (std::size_t{chain & kChainVertexMask} + edges >= vertices) fail(name, "edge chain beyond the vertices");
        refs += edges;
      }
    }
  }
  return w;
}

// Each group's blocks where the count of mixed tiles before it says; no state beyond the tiles.
void check_groups(const GridIndex::Impl& g, const std::string& name) {
  const std::size_t tiles = std::size_t{g.bx} * g.by;
  std::size_t blocks = 0;
  for (std::size_t k = 0; k < g.groups.size; ++k) {
    const TileGroup& group = g.groups[k];
    const std::size_t here = std::min<std::size_t>(64, tiles - 64 * k);
    const std::uint64_t valid = here == 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << here) - 1;
    if ((group.mixed & group.inside) || ((group.mixed | group.inside) & ~valid)) fail(name, "bad tile states");
    if (group.first_block != blocks) fail(name, "tile blocks out of order");
    blocks += popcount64(group.mixed);
  }
  if (blocks != g.blocks.size) fail(name, "tile blocks do not match the blocks");
}

// The cells of tile (ti, tj) inside the grid, as block bits.
std::uint64_t cells_in_grid(const GridIndex::Impl& g, std::uint32_t ti, std::uint32_t tj) {
  const std::uint32_t cols = std::min<std::uint32_t>(8, g.nx - ti * 8), rows = std::min<std::uint32_t>(8, g.ny - tj * 8);
  const std::uint64_t row = (std::uint64_t{1} << cols) - 1;
  std::uint64_t mask = 0;
  for (std::uint32_t r = 0; r < rows; ++r) mask |= row << (8 * r);
  return mask;
}

// Tiles cut by the grid's right or top side: never all inside, no block bits beyond the grid.
void check_partial_tiles(const GridIndex::Impl& g, const std::string& name) {
  auto check = [&](std::uint32_t ti, std::uint32_t tj) {
    bool inside;
    const Block* b = g.block_of(std::size_t{tj} * g.bx + ti, inside);
    if (inside) fail(name, "a partial tile is all inside");
    if (b && ((b->inside | b->boundary) & ~cells_in_grid(g, ti, tj))) fail(name, "state set beyond the grid");
  };
  if (g.nx % 8)
    for (std::uint32_t tj = 0; tj < g.by; ++tj) check(g.bx - 1, tj);
  if (g.ny % 8)
    for (std::uint32_t ti = 0; ti < g.bx; ++ti) check(ti, g.by - 1);
}

// Every run contiguous and checked, in the order of the blocks; the edge count must match the
// header's.
void check_cells(const GridIndex::Impl& g, std::uint64_t edge_refs, const std::string& name) {
  check_groups(g, name);
  check_partial_tiles(g, name);
  std::size_t next_run = 0, next_word = 0, refs = 0;
  for (std::size_t k = 0; k < g.blocks.size; ++k) {
    const Block& b = g.blocks[k];
    if (b.inside & b.boundary) fail(name, "a cell is both inside and boundary");
    if (!b.boundary) continue;
    if (b.first_run != next_run) fail(name, "block runs out of order");
    for (std::uint32_t c = popcount64(b.boundary); c > 0; --c, ++next_run) {
      if (next_run >= g.run_starts.size || g.run_starts[next_run].word != next_word) fail(name, "run start out of range");
      const std::uint32_t subcells = g.run_starts[next_run].subcells;
      if (subcells & subcells >> 1 & 0x55555555u) fail(name, "bad sub-cell states");
      // The file's pages are scattered: fetched ahead, the walk runs at memory speed.
      __builtin_prefetch(g.words.data + std::min(next_word + 256, g.words.size - 1));
      __builtin_prefetch(g.run_starts.data + std::min(next_run + 256, g.run_starts.size - 1));
      next_word = check_run(g, next_word, refs, name);
    }
  }
  if (next_run != g.run_starts.size || next_word != g.words.size) fail(name, "arrays not referenced by any cell");
  if (refs != edge_refs) fail(name, "edge count does not match the header");
}

}  // namespace

void bind_file(GridIndex::Impl& g, const char* data, std::size_t size, const std::string& name) {
  const FileHeader& h = check_header(data, size, name);
  g.x0 = h.x0, g.y0 = h.y0, g.cell_size = h.cell_size, g.margin = h.margin;
  g.inv_cell_size = 1.0 / g.cell_size;
  g.map_extent = {h.extent[0], h.extent[1], h.extent[2], h.extent[3]};
  g.nx = h.nx, g.ny = h.ny;
  g.bx = (g.nx + kBlockMask) >> kBlockShift;
  g.by = (g.ny + kBlockMask) >> kBlockShift;
  std::size_t end = sizeof(FileHeader);
  g.corner_x = array_at<double>(data, size, h, kCornerX, end, name);
  g.corner_y = array_at<double>(data, size, h, kCornerY, end, name);
  g.groups = array_at<TileGroup>(data, size, h, kGroups, end, name);
  g.blocks = array_at<Block>(data, size, h, kBlocks, end, name);
  g.run_starts = array_at<RunStart>(data, size, h, kRunStarts, end, name);
  g.words = array_at<std::uint32_t>(data, size, h, kWords, end, name);
  g.vertices = array_at<Point>(data, size, h, kVertices, end, name);
  if ((end + kArrayAlign - 1) / kArrayAlign * kArrayAlign + sizeof(std::uint64_t) != size) fail(name, "trailing bytes");
  check_geometry(g, name);
  check_cells(g, h.edge_refs, name);
  g.stats.polygons = static_cast<std::size_t>(h.polygons);
  g.stats.edges = static_cast<std::size_t>(h.edges);
  g.stats.build_ms = h.build_ms;
  g.stats.boundary_edge_refs = static_cast<std::size_t>(h.edge_refs);
  g.finish();
}

}  // namespace catf::map::detail
