// libFuzzer target for the zarr v2 reader: .zarray metadata (first byte even) and chunk bytes
// decoded against a fixed array (odd): l5kit's frames array when CATF_FUZZ_ZARR_ARRAY names its
// directory, else a small structured array of our own. Bad input must end in DataError.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "catf/dataset/error.h"
#include "readers/zarr.h"

namespace {

using catf::dataset::detail::ZarrArray;

const char* kOwnArray =
    R"({"chunks":[100],"compressor":{"blocksize":0,"clevel":5,"cname":"lz4","id":"blosc","shuffle":1},)"
    R"("dtype":[["timestamp","<i8"],["xy","<f8",[2]],["label","<U4"]],"fill_value":null,"filters":null,)"
    R"("order":"C","shape":[1000],"zarr_format":2})";

std::unique_ptr<ZarrArray> g_array;

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  const char* dir = std::getenv("CATF_FUZZ_ZARR_ARRAY");
  g_array = std::make_unique<ZarrArray>(dir ? ZarrArray::open(dir) : ZarrArray::from_metadata(kOwnArray, "own", "/nonexistent"));
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string bytes(reinterpret_cast<const char*>(data) + 1, size - 1);
  std::vector<std::uint8_t> out;
  try {
    if (data[0] % 2 == 0) {
      const ZarrArray array = ZarrArray::from_metadata(bytes, "fuzz-input", "/nonexistent");
      // Chunks are absent there: reading fills with fill_value, bounded to a few records.
      array.read(0, array.length() < 4 ? array.length() : 4, out);
    } else {
      g_array->decode_chunk(bytes, "0", out);
    }
  } catch (const catf::Error&) {
  }
  return 0;
}
