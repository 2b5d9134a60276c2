// catf's checksummed binary container (model files, feature caches): an 8-byte magic, a u64
// version, a u64 section count, each section as a u64 length and its bytes, then an FNV-1a 64
// checksum of everything before it. Integers are little-endian.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "catf/common/error.h"

namespace catf {

struct ContainerFormat {
  char magic[8];
  std::uint64_t version;
  std::size_t sections;  // how many a file of this version holds
  const char* what;      // for messages: "model file", "feature cache"
};

std::string encode_sections(const ContainerFormat& format, const std::vector<std::string_view>& sections);

// The sections (views into `bytes`). Throws catf::Error naming `name` on a wrong magic, version
// or section count, a truncated file, trailing bytes or a checksum mismatch.
std::vector<std::string_view> decode_sections(const ContainerFormat& format, std::string_view bytes,
                                              const std::string& name);

// The same, throwing a part's own error type with the same message.
template <class E>
std::vector<std::string_view> decode_sections_as(const ContainerFormat& format, std::string_view bytes,
                                                 const std::string& name) {
  try {
    return decode_sections(format, bytes, name);
  } catch (const E&) {
    throw;
  } catch (const Error& e) {
    throw E(e.what());
  }
}

}  // namespace catf
