#include "json_text.h"

#include <charconv>
#include <cmath>

#include <nlohmann/json.hpp>

namespace catf::cli {

std::string json_string(const std::string& s) {
  return nlohmann::json(s).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

std::string json_number(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[32];
  const auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, v);  // shortest round trip: 0.5, 0, 1e-07
  return std::string(buf, ec == std::errc() ? ptr : buf);
}

}  // namespace catf::cli
