// JSON values for the commands' one-line --json answers, through nlohmann_json: strings
// escaped as JSON requires (quotes, backslashes, control characters; invalid UTF-8 replaced),
// numbers in their shortest round-trip form.
#pragma once

#include <string>

namespace catf::cli {

std::string json_string(const std::string& s);
// Shortest round-trip text of a double, or null when not finite.
std::string json_number(double v);

}  // namespace catf::cli
