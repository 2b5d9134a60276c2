// The index file's layout (internal; docs/design.md, "Index files"). A fixed header, then each
// array at a 64-byte aligned offset, then a checksum of everything before it, so that a mapped
// file is queried in place.
#pragma once

#include <cstddef>
#include <cstdint>

#include "catf/common/checksum.h"

namespace catf::map::detail {

constexpr char kFileMagic[8] = {'C', 'A', 'T', 'F', 'G', 'R', 'I', 'D'};
// 3: tile groups, words and shared vertices, mapped in place; 4: run starts carry sub-cell states
constexpr std::uint32_t kFileVersion = 4;
constexpr std::uint32_t kEndianMark = 0x01020304;
constexpr std::size_t kArrayAlign = 64;

// The arrays, in file order.
enum FileArray { kCornerX, kCornerY, kGroups, kBlocks, kRunStarts, kWords, kVertices, kArrayCount };

struct FileHeader {
  char magic[8];
  std::uint32_t version;
  std::uint32_t endian;
  double x0, y0, cell_size, margin, build_ms;
  double extent[4];  // the map's: min_x, min_y, max_x, max_y
  std::uint32_t nx, ny;
  std::uint64_t polygons, edges, edge_refs;  // edge_refs: GridStats::boundary_edge_refs
  std::uint64_t count[kArrayCount];   // elements
  std::uint64_t offset[kArrayCount];  // bytes from the file's start
  std::uint64_t file_size;
};

// A checksum fast enough to cover a mapped 100 MB file at load at memory speed: four
// Fletcher-style pairs of sums over 64-bit words (a bit flip changes a sum, a move changes the
// running sum of sums), folded by FNV-1a with the tail bytes and the length. Not cryptographic.
inline std::uint64_t file_checksum(const void* data, std::size_t n) {
  const unsigned char* p = static_cast<const unsigned char*>(data);
  std::uint64_t a[4] = {1, 2, 3, 4}, b[4] = {0, 0, 0, 0};
  std::size_t i = 0;
  for (; i + 32 <= n; i += 32) {
    __builtin_prefetch(p + i + 2048);  // a mapped file's pages are scattered: no streaming prefetch across them
    for (int k = 0; k < 4; ++k) {
      std::uint64_t w;
      __builtin_memcpy(&w, p + i + 8 * k, 8);
      a[k] += w;
      b[k] += a[k];
    }
  }
  constexpr std::uint64_t kPrime = kFnv1aPrime;  // catf/common/checksum.h's FNV-1a constants
  std::uint64_t out = kFnv1aSeed ^ n;
  for (int k = 0; k < 4; ++k) out = ((out ^ a[k]) * kPrime ^ b[k]) * kPrime;
  for (; i < n; ++i) out = (out ^ p[i]) * kPrime;
  return out;
}

}  // namespace catf::map::detail
