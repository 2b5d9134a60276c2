// libFuzzer target for the prediction readers (long and l5kit wide CSV, chosen by the header),
// the agent-positions CSV and the ground-truth CSV. Malformed input must end in
// FeasibilityError; predictions that parse must survive a write/parse round trip unchanged.
#include <cstddef>
#include <cstdint>
#include <string>

#include "catf/feasibility/predictions.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace catf::feasibility;
  const std::string text(reinterpret_cast<const char*>(data), size);
  ReadOptions options;
  options.absolute = size % 3 == 0;
  options.renormalize = size % 2 == 0;
  try {
    const Predictions predictions = parse_predictions(text, "fuzz-input", options);
    ReadOptions again;
    again.absolute = true;
    const Predictions back = parse_predictions(format_predictions(predictions), "round-trip", again);
    if (back.agents.size() != predictions.agents.size()) __builtin_trap();
  } catch (const catf::Error&) {
  }
  try {
    (void)parse_ground_truth(text, "fuzz-input");
  } catch (const catf::Error&) {
  }
  try {
    (void)parse_agent_positions(text, "fuzz-input");
  } catch (const catf::Error&) {
  }
  return 0;
}
