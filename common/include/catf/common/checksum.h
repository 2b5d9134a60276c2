// FNV-1a 64: the checksum of catf's model files and of the feature cache's container; index
// files fold their faster word sums with the same constants (map/src/grid_file.h). Not
// cryptographic: it catches truncation and corruption, not tampering.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

namespace catf {

constexpr std::uint64_t kFnv1aSeed = 1469598103934665603ull;
constexpr std::uint64_t kFnv1aPrime = 1099511628211ull;

inline std::uint64_t fnv1a(const void* data, std::size_t n, std::uint64_t h = kFnv1aSeed) {
  const unsigned char* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) {
    h ^= p[i];
    h *= kFnv1aPrime;
  }
  return h;
}

// A checksum as 16 lowercase hex digits (catf model-info's, the feature cache's file names).
inline std::string checksum_hex(std::uint64_t v) {
  char buf[20];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

}  // namespace catf
