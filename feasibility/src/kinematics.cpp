// check_kinematics and the default limits (catf/feasibility/kinematics.h).
#include "catf/feasibility/kinematics.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>

#include "catf/feasibility/error.h"

namespace catf::feasibility {

namespace {

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

}  // namespace

VehicleClass parse_vehicle_class(const std::string& name) {
  const std::string n = lower(name);
  if (n == "car") return VehicleClass::Car;
  if (n == "truck" || n == "bus" || n == "truck_bus") return VehicleClass::Truck;
  if (n == "motorcycle") return VehicleClass::Motorcycle;
  throw FeasibilityError("vehicle class must be car, truck or motorcycle, got '" + name + "'");
}

const char* vehicle_class_name(VehicleClass c) {
  switch (c) {
    case VehicleClass::Truck: return "truck";
    case VehicleClass::Motorcycle: return "motorcycle";
    case VehicleClass::Car: break;
  }
  return "car";
}

VehicleClass vehicle_class_of_type(const std::string& agent_type) {
  const std::string t = lower(agent_type);
  if (t.find("truck") != std::string::npos || t.find("bus") != std::string::npos) return VehicleClass::Truck;
  if (t.find("motorcycle") != std::string::npos || t.find("motorbike") != std::string::npos)
    return VehicleClass::Motorcycle;
  return VehicleClass::Car;
}

KinematicLimits default_limits(VehicleClass c) {
  // {max_speed, max_acceleration, max_deceleration, max_lateral, max_curvature, max_jerk}:
  // docs/feasibility.md, "Kinematic limits", gives the sources and the recorded futures' rates.
  switch (c) {
    case VehicleClass::Truck: return {40.0, 3.0, 7.0, 4.0, 0.12, 10.0};
    case VehicleClass::Motorcycle: return {80.0, 8.0, 10.0, 9.0, 0.35, 20.0};
    case VehicleClass::Car: break;
  }
  return {70.0, 6.0, 9.0, 8.0, 0.25, 15.0};
}

void set_limit(KinematicLimits& limits, const std::string& key_value) {
  const std::size_t eq = key_value.find('=');
  const std::string key = key_value.substr(0, eq);
  double* field = key == "max_speed"          ? &limits.max_speed
                  : key == "max_acceleration" ? &limits.max_acceleration
                  : key == "max_deceleration" ? &limits.max_deceleration
                  : key == "max_lateral"      ? &limits.max_lateral
                  : key == "max_curvature"    ? &limits.max_curvature
                  : key == "max_jerk"         ? &limits.max_jerk
                                              : nullptr;
  if (eq == std::string::npos || !field)
    throw FeasibilityError("kinematic limit '" + key_value +
                           "': want KEY=VALUE, KEY one of max_speed, max_acceleration, max_deceleration, "
                           "max_lateral, max_curvature, max_jerk");
  const std::string text = key_value.substr(eq + 1);
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !(v > 0.0) || !std::isfinite(v))
    throw FeasibilityError("kinematic limit '" + key_value + "': the value must be a positive number");
  *field = v;
}

std::uint8_t check_kinematics(const map::Point* waypoints, std::size_t steps, const StartState& start,
                              const KinematicLimits& limits, const KinematicOptions& options) {
  const double dt = options.dt;
  const std::size_t w = std::clamp<std::size_t>(static_cast<std::size_t>(std::lround(options.window / dt)), 1, 64);
  const double span = static_cast<double>(w) * dt, inv = 1.0 / span;
  steps = std::min(steps, kMaxKinematicSteps);
  // The track: before the position at t, the state at t continued backwards for 3 windows, so
  // that the first windows see the speed at t; then the position at t and the waypoints. Without
  // a start the first waypoint is the first point.
  const std::size_t lead = start.known ? 3 * w + 1 : 0;
  const std::size_t n = lead + steps;
  constexpr std::size_t kCap = kMaxKinematicSteps + 3 * 64 + 1;
  double x[kCap], y[kCap];
  for (std::size_t j = 0; j < lead; ++j) {
    const double back = static_cast<double>(lead - 1 - j) * dt;
    x[j] = start.position.x - start.vx * back, y[j] = start.position.y - start.vy * back;
  }
  for (std::size_t i = 0; i < steps; ++i) x[lead + i] = waypoints[i].x, y[lead + i] = waypoints[i].y;
  // Velocity at j over the window ending there; acceleration and jerk from those w earlier.
  double vx[kCap], vy[kCap], speed[kCap], along[kCap];
  const double min_turn = options.turn_speed * options.turn_speed;
  const double max_speed2 = limits.max_speed * limits.max_speed;
  std::uint8_t flags = 0;
  for (std::size_t j = w; j < n; ++j) {
    vx[j] = (x[j] - x[j - w]) * inv, vy[j] = (y[j] - y[j - w]) * inv;
    const double s2 = vx[j] * vx[j] + vy[j] * vy[j];
    speed[j] = std::sqrt(s2);
    if (s2 > max_speed2) flags |= kTooFast;
    if (j < 2 * w) continue;
    const std::size_t i = j - w;
    const double a_long = (speed[j] - speed[i]) * inv;
    along[j] = a_long;
    if (a_long > limits.max_acceleration) flags |= kAccelerates;
    if (-a_long > limits.max_deceleration) flags |= kBrakes;
    const double mx = 0.5 * (vx[j] + vx[i]), my = 0.5 * (vy[j] + vy[i]);
    const double mean2 = mx * mx + my * my;
    if (mean2 >= min_turn) {
      // |a x m| / |m|: the acceleration across the mean direction of travel.
      const double cross = std::abs((vx[j] - vx[i]) * my - (vy[j] - vy[i]) * mx) * inv;
      const double a_lat = cross / std::sqrt(mean2);
      if (a_lat > limits.max_lateral) flags |= kLateral;
      if (a_lat > limits.max_curvature * mean2) flags |= kCurvature;
    }
    if (j >= 3 * w && std::abs(a_long - along[i]) * inv > limits.max_jerk) flags |= kJerk;
  }
  return flags;
}

}  // namespace catf::feasibility
