// libFuzzer target for the track readers on text: INTERACTION CSV (first byte even) and
// CommonRoad dynamic obstacles (odd). Malformed input must end in DataError; recordings that
// parse are then sampled, so odd tracks reach the sample builder too.
#include <cstddef>
#include <cstdint>
#include <string>

#include "catf/dataset/error.h"
#include "catf/dataset/readers.h"
#include "catf/dataset/samples.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace catf::dataset;
  if (size == 0) return 0;
  const std::string text(reinterpret_cast<const char*>(data) + 1, size - 1);
  try {
    std::vector<Recording> recordings;
    if (data[0] % 2 == 0)
      recordings = parse_interaction_csv(text, "fuzz-input");
    else
      recordings.push_back(parse_commonroad(text, "fuzz-input"));
    SampleOptions options;
    options.history = 2;
    options.future = 3;
    options.stride = 1;
    options.partial_future = data[0] & 2;
    const std::vector<SampleRef> refs = enumerate_samples(recordings, options);
    for (std::size_t k = 0; k < refs.size() && k < 8; ++k) (void)make_sample(recordings, refs[k], options);
  } catch (const catf::Error&) {
  }
  return 0;
}
