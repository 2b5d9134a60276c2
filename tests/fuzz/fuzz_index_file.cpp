// libFuzzer target for saved index files: a corrupted, truncated or crafted file must end in
// MapError; one that loads must answer queries without reading out of bounds.
#include <cstddef>
#include <cstdint>
#include <string>

#include "catf/map/grid_index.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  try {
    const catf::map::GridIndex index = catf::map::GridIndex::load_from_memory(bytes, "fuzz-input");
    const catf::map::Box box = index.stats().extent;
    for (int k = 0; k <= 64; ++k) {
      const double t = k / 64.0;
      (void)index.drivable(box.min_x + t * box.width(), box.min_y + t * t * box.height());
    }
  } catch (const catf::Error&) {
  }
  return 0;
}
