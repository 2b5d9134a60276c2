// Saving and loading a built index. Layout (little-endian, docs/design.md "Index files"):
//   "CATFGRID" | u32 version | u32 0x01020304 | f64 x0 y0 cell_size margin build_ms
//   | f64 map extent min_x min_y max_x max_y
//   | u32 nx ny | u64 record count, run count, source polygons, source edges | corner_x | corner_y
//   | blocks | records | run starts | u64 FNV-1a of all before.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

#include "catf/common/checksum.h"
#include "catf/common/file_io.h"
#include "catf/map/error.h"
#include "grid_layout.h"

namespace catf::map {
namespace {

constexpr char kMagic[8] = {'C', 'A', 'T', 'F', 'G', 'R', 'I', 'D'};
constexpr std::uint32_t kVersion = 2;  // 2: the map extent
constexpr std::uint32_t kEndianMark = 0x01020304;
// Refuse grids above this many cells when loading (docs/reliability.md, "Limits"), before allocating.
constexpr std::uint64_t kMaxLoadCells = std::uint64_t{1} << 28;

class Writer {
 public:
  template <typename T>
  void put(const T& v) { bytes(&v, sizeof(T)); }
  template <typename T, typename A>
  void put_array(const std::vector<T, A>& v) { bytes(v.data(), v.size() * sizeof(T)); }
  void bytes(const void* p, std::size_t n) { buffer_.append(static_cast<const char*>(p), n); }
  std::string& buffer() { return buffer_; }

 private:
  std::string buffer_;
};

class Reader {
 public:
  Reader(const std::string& data, const std::string& path) : data_(data), path_(path) {}
  template <typename T>
  T get(const char* what) {
    T v;
    bytes(&v, sizeof(T), what);
    return v;
  }
  template <typename T, typename A>
  void get_array(std::vector<T, A>& v, std::uint64_t count, const char* what) {
    if (count > (data_.size() - pos_) / sizeof(T)) fail(std::string("truncated in ") + what);
    v.resize(static_cast<std::size_t>(count));
    bytes(v.data(), v.size() * sizeof(T), what);
  }
  void bytes(void* p, std::size_t n, const char* what) {
    if (n > data_.size() - pos_) fail(std::string("truncated in ") + what);
    std::memcpy(p, data_.data() + pos_, n);
    pos_ += n;
  }
  std::size_t position() const { return pos_; }
  [[noreturn]] void fail(const std::string& why) const {
    throw MapError(path_ + ": not a valid catf index file: " + why + " (at byte " + std::to_string(pos_) + ")");
  }

 private:
  const std::string& data_;
  const std::string& path_;
  std::size_t pos_ = 0;
};

// Checks every reference a query follows, so a crafted file cannot make one read out of bounds.
void validate(const GridIndex::Impl& g, const Reader& in) {
  auto finite = [](double v) { return std::isfinite(v); };
  if (!finite(g.x0) || !finite(g.y0) || !(g.cell_size > 0.0) || !finite(g.cell_size) || !(g.margin >= 0.0) ||
      !finite(g.margin))
    in.fail("bad grid geometry");
  const Box& e = g.map_extent;
  if (!finite(e.min_x) || !finite(e.min_y) || !finite(e.max_x) || !finite(e.max_y) || e.empty())
    in.fail("bad map extent");
  for (double v : g.corner_x) if (!finite(v)) in.fail("non-finite cell corner");
  for (double v : g.corner_y) if (!finite(v)) in.fail("non-finite cell corner");
  std::uint64_t next = 0, runs = 0;
  const std::uint64_t total = g.records.size();
  for (std::uint32_t by = 0; by < g.by; ++by) {
    for (std::uint32_t bx = 0; bx < g.bx; ++bx) {
      const detail::Block& b = g.blocks[static_cast<std::size_t>(by) * g.bx + bx];
      if (b.inside & b.boundary) in.fail("a cell is both inside and boundary");
      for (std::uint32_t bit = 0; bit < 64; ++bit) {
        const std::uint32_t i = bx * 8 + (bit & 7), j = by * 8 + (bit >> 3);
        if ((i >= g.nx || j >= g.ny) && (((b.inside | b.boundary) >> bit) & 1)) in.fail("state set beyond the grid");
      }
      if (!b.boundary) continue;
      if (b.first_run != runs) in.fail("block runs out of order");
      for (int k = __builtin_popcountll(b.boundary); k > 0; --k, ++runs) {
        if (runs >= g.run_starts.size() || g.run_starts[runs] != next || next >= total) in.fail("record run out of range");
        const detail::Record& cell = g.records[next];
        const std::uint64_t run_end = next + cell.cell.record_count;
        if (cell.cell.record_count == 0 || run_end > total) in.fail("record run out of range");
        std::uint64_t r = next + 1;
        for (std::uint32_t p = 0; p < cell.cell.polygon_count; ++p) {
          if (r >= run_end) in.fail("polygon header out of range");
          const std::uint32_t rings = g.records[r++].polygon.ring_count;
          for (std::uint32_t q = 0; q < rings; ++q) {
            if (r >= run_end) in.fail("ring header out of range");
            const std::uint64_t edges = g.records[r++].ring.edge_count;
            if (edges > run_end - r) in.fail("ring edges out of range");
            for (std::uint64_t e = r; e < r + edges; ++e) {
              const detail::CellEdge& edge = g.records[e].edge;
              if (!finite(edge.ax) || !finite(edge.ay) || !finite(edge.bx) || !finite(edge.by)) in.fail("non-finite edge");
            }
            r += edges;
          }
        }
        if (r != run_end) in.fail("record run length mismatch");
        next = run_end;
      }
    }
  }
  if (next != total || runs != g.run_starts.size()) in.fail("records not referenced by any cell");
}

}  // namespace

void GridIndex::save(const std::string& path) const {
  const Impl& g = *impl_;
  Writer out;
  out.bytes(kMagic, sizeof(kMagic));
  out.put(kVersion);
  out.put(kEndianMark);
  out.put(g.x0);
  out.put(g.y0);
  out.put(g.cell_size);
  out.put(g.margin);
  out.put(g.stats.build_ms);
  for (double v : {g.map_extent.min_x, g.map_extent.min_y, g.map_extent.max_x, g.map_extent.max_y}) out.put(v);
  out.put(g.nx);
  out.put(g.ny);
  out.put(static_cast<std::uint64_t>(g.records.size()));
  out.put(static_cast<std::uint64_t>(g.run_starts.size()));
  out.put(static_cast<std::uint64_t>(g.stats.polygons));
  out.put(static_cast<std::uint64_t>(g.stats.edges));
  out.put_array(g.corner_x);
  out.put_array(g.corner_y);
  out.put_array(g.blocks);
  out.put_array(g.records);
  out.put_array(g.run_starts);
  const std::uint64_t checksum = fnv1a(out.buffer().data(), out.buffer().size());
  out.put(checksum);

  // Atomic: a reader sees the old file or the whole new one, never a part.
  try {
    write_file_atomically(path, out.buffer());
  } catch (const Error& e) {
    throw MapError(std::string("cannot write the index: ") + e.what());
  }
}

GridIndex GridIndex::load(const std::string& path) {
  const std::string data = read_file_as<MapError>(path, {std::size_t{16} << 30, "index file", false});
  return load_from_memory(data, path);
}

GridIndex GridIndex::load_from_memory(const std::string& data, const std::string& path) {
  Reader in(data, path);
  char magic[8];
  in.bytes(magic, sizeof(magic), "magic");
  if (std::memcmp(magic, kMagic, sizeof(kMagic)) != 0) in.fail("wrong magic");
  const auto version = in.get<std::uint32_t>("version");
  if (version != kVersion)
    in.fail("version " + std::to_string(version) + ", this build reads version " + std::to_string(kVersion));
  if (in.get<std::uint32_t>("byte order") != kEndianMark) in.fail("written on a machine of another byte order");
  if (data.size() < sizeof(std::uint64_t) + in.position()) in.fail("truncated");
  std::uint64_t stored;
  std::memcpy(&stored, data.data() + data.size() - sizeof(stored), sizeof(stored));
  if (fnv1a(data.data(), data.size() - sizeof(stored)) != stored) in.fail("checksum mismatch (corrupted or truncated)");

  auto impl = std::make_unique<Impl>();
  Impl& g = *impl;
  g.x0 = in.get<double>("header");
  g.y0 = in.get<double>("header");
  g.cell_size = in.get<double>("header");
  g.margin = in.get<double>("header");
  g.inv_cell_size = 1.0 / g.cell_size;
  const double build_ms = in.get<double>("header");
  for (double* v : {&g.map_extent.min_x, &g.map_extent.min_y, &g.map_extent.max_x, &g.map_extent.max_y})
    *v = in.get<double>("header");
  g.nx = in.get<std::uint32_t>("header");
  g.ny = in.get<std::uint32_t>("header");
  const auto records = in.get<std::uint64_t>("header");
  const auto run_count = in.get<std::uint64_t>("header");
  const auto source_polygons = in.get<std::uint64_t>("header"), source_edges = in.get<std::uint64_t>("header");
  const std::uint64_t cell_count = std::uint64_t{g.nx} * g.ny;
  if (g.nx == 0 || g.ny == 0 || cell_count > kMaxLoadCells) in.fail("grid size " + std::to_string(g.nx) + "x" + std::to_string(g.ny) + " out of range");
  in.get_array(g.corner_x, g.nx, "cell corners");
  in.get_array(g.corner_y, g.ny, "cell corners");
  g.bx = (g.nx + detail::kBlockMask) >> detail::kBlockShift;
  g.by = (g.ny + detail::kBlockMask) >> detail::kBlockShift;
  in.get_array(g.blocks, std::uint64_t{g.bx} * g.by, "cell blocks");
  in.get_array(g.records, records, "boundary records");
  in.get_array(g.run_starts, run_count, "run starts");
  if (in.position() + sizeof(stored) != data.size()) in.fail("trailing bytes");
  validate(g, in);

  g.stats.polygons = static_cast<std::size_t>(source_polygons);
  g.stats.edges = static_cast<std::size_t>(source_edges);
  g.stats.build_ms = build_ms;
  g.finish();
  return GridIndex(std::move(impl));
}

}  // namespace catf::map
