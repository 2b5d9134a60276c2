#include "json_text.h"

#include <cmath>

#include <nlohmann/json.hpp>

#include "catf/common/csv.h"

namespace catf::cli {

std::string json_string(const std::string& s) {
  return nlohmann::json(s).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

std::string json_number(double v) {
  if (!std::isfinite(v)) return "null";
  return csv::number_text(v);  // shortest round trip: 0.5, 0, 1e-07
}

}  // namespace catf::cli
