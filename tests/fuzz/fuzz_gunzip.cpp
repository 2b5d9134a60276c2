// libFuzzer target for gzip input (every text reader decompresses by content): a truncated,
// corrupt or crafted stream must end in catf::Error, and output stays within the limit (a
// "bomb" is refused as it expands, not after).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "catf/common/file_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  catf::ReadOptions limits;
  limits.max_bytes = std::size_t{4} << 20;
  try {
    const std::string out = catf::gunzip(bytes, "fuzz-input", limits);
    if (out.size() > limits.max_bytes) std::abort();
  } catch (const catf::Error&) {
  }
  return 0;
}
