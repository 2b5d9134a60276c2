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
  const std::size_t w = std::max<std::size_t>(1, static_cast<std::size_t>(std::lround(options.window / dt)));
  const double span = static_cast<double>(w) * dt;
  steps = std::min(steps, kMaxKinematicSteps);
  // The track p[-3w..steps]: waypoints after the position at t, and before it the state at t
  // continued backwards, so that the first windows see the speed at t. Without a start the
  // first waypoint is the first point.
  const std::size_t lead = start.known ? 3 * w : 0;
  auto point = [&](std::size_t j, double& x, double& y) {  // j indexes that track from 0
    if (j >= lead) {
      const map::Point& p = start.known && j == lead ? start.position : waypoints[j - lead - (start.known ? 1 : 0)];
      x = p.x, y = p.y;
      return;
    }
    const double back = static_cast<double>(lead - j) * dt;
    x = start.position.x - start.vx * back, y = start.position.y - start.vy * back;
  };
  const std::size_t n = lead + steps + (start.known ? 1 : 0);
  std::uint8_t flags = 0;
  // Rolling windows: velocity at j, and the velocity and longitudinal acceleration w earlier.
  double vx[kMaxKinematicSteps + 1], vy[kMaxKinematicSteps + 1], along[kMaxKinematicSteps + 1];
  const std::size_t cap = kMaxKinematicSteps + 1;
  const double min_turn = options.turn_speed * options.turn_speed;
  for (std::size_t j = w; j < n; ++j) {
    double x0, y0, x1, y1;
    point(j - w, x0, y0);
    point(j, x1, y1);
    const std::size_t slot = j % cap;
    vx[slot] = (x1 - x0) / span, vy[slot] = (y1 - y0) / span;
    const double speed = std::hypot(vx[slot], vy[slot]);
    if (speed > limits.max_speed) flags |= kTooFast;
    if (j < 2 * w) continue;
    const std::size_t prev = (j - w) % cap;
    const double speed0 = std::hypot(vx[prev], vy[prev]);
    const double a_long = (speed - speed0) / span;
    along[slot] = a_long;
    if (a_long > limits.max_acceleration) flags |= kAccelerates;
    if (-a_long > limits.max_deceleration) flags |= kBrakes;
    const double mx = 0.5 * (vx[slot] + vx[prev]), my = 0.5 * (vy[slot] + vy[prev]);
    const double mean2 = mx * mx + my * my;
    if (mean2 >= min_turn) {
      const double ax = (vx[slot] - vx[prev]) / span, ay = (vy[slot] - vy[prev]) / span;
      const double a_lat = std::abs(ax * my - ay * mx) / std::sqrt(mean2);
      if (a_lat > limits.max_lateral) flags |= kLateral;
      if (a_lat > limits.max_curvature * mean2) flags |= kCurvature;
    }
    if (j >= 3 * w && std::abs(a_long - along[prev]) / span > limits.max_jerk) flags |= kJerk;
  }
  return flags;
}

}  // namespace catf::feasibility
