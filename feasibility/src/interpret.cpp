// The INTERACTION prediction benchmark's names and its miss (interpret.h).
#include "catf/feasibility/interpret.h"

#include <cmath>
#include <cstring>

#include "catf/common/csv.h"
#include "catf/common/file_io.h"

namespace catf::feasibility {

std::string canonical_case_id(std::string_view id) {
  double v = 0.0;
  if (csv::parse_double(id, v) && std::isfinite(v) && v == std::floor(v) && std::fabs(v) < 1e15)
    return std::to_string(static_cast<long long>(v));
  return std::string(id);
}

std::string benchmark_scenario(const std::string& path) {
  std::string stem = catf::file_stem(path);
  for (const char* suffix : {"_train", "_val", "_obs", "_test", "_sub"}) {
    const std::size_t n = std::strlen(suffix);
    if (stem.size() > n && stem.compare(stem.size() - n, n, suffix) == 0) return stem.substr(0, stem.size() - n);
  }
  return stem;
}

std::string case_scene_id(const std::string& scenario, std::string_view case_id) {
  return scenario + "_case" + std::string(case_id);
}

std::string case_of_scene(const std::string& scene_id) {
  const std::size_t at = scene_id.rfind("_case");
  return at == std::string::npos || at + 5 == scene_id.size() ? std::string() : scene_id.substr(at + 5);
}

double benchmark_longitudinal_threshold(double speed) {
  if (speed < 1.4) return 1.0;
  if (speed > 11.0) return 2.0;
  return 1.0 + (speed - 1.4) / (11.0 - 1.4);
}

bool benchmark_miss(const map::Point& predicted, const map::Point& truth, double truth_yaw, double truth_speed) {
  const double dx = predicted.x - truth.x, dy = predicted.y - truth.y;
  const double c = std::cos(truth_yaw), s = std::sin(truth_yaw);
  const double lon = c * dx + s * dy, lat = -s * dx + c * dy;
  return std::fabs(lat) > 1.0 || std::fabs(lon) > benchmark_longitudinal_threshold(truth_speed);
}

}  // namespace catf::feasibility
