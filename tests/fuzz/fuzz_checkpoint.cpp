// libFuzzer target for model files (checkpoints): the container (magic, version, section
// lengths, checksum) must refuse anything malformed with PredictorError, and a file that decodes
// must re-encode to the same bytes. The container code has no libtorch in it, so it is compiled
// in here directly; the weights inside are only handed to libtorch once the checksum holds.
#include <cstddef>
#include <cstdint>
#include <string>

#include "catf/predictor/error.h"
#include "checkpoint.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace catf::predictor;
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  try {
    const internal::CheckpointFile file = internal::decode_checkpoint(bytes, "fuzz-input");
    if (internal::encode_checkpoint(file) != bytes) __builtin_trap();
  } catch (const catf::Error&) {
  }
  // Also as the body of a well-formed container: exercises the section parsing past the checksum.
  internal::CheckpointFile wrapped;
  wrapped.config = bytes;
  wrapped.info = bytes.substr(0, size / 2);
  const std::string encoded = internal::encode_checkpoint(wrapped);
  const internal::CheckpointFile back = internal::decode_checkpoint(encoded, "wrapped");
  if (back.config != wrapped.config || back.info != wrapped.info) __builtin_trap();
  return 0;
}
