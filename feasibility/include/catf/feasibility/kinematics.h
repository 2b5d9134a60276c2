// Kinematic feasibility of a hypothesis given the agent's state at t: speed, longitudinal
// acceleration and deceleration, lateral acceleration, curvature (a kinematic single-track
// model's tightest turn) and jerk, against limits per vehicle class (docs/feasibility.md says
// where the default limits come from and how the recorded futures were checked against them).
//
// The derivatives are taken over a window (default 0.8 s) rather than from one step to the next:
// 10 Hz positions with a few centimetres of noise give step-to-step accelerations of several
// m/s^2 and jerks of hundreds of m/s^3 that no vehicle made. With the window w steps of dt:
//   v_i = (p_i - p_{i-w}) / (w dt)                 (p_0: the position at t; before it, the
//                                                   state at t continued backwards at its velocity)
//   a_i = (v_i - v_{i-w}) / (w dt), split along the mean of the two velocities into
//   a_long = (|v_i| - |v_{i-w}|) / (w dt) and a_lat = |a_i x unit(v_i + v_{i-w})|,
//   curvature = a_lat / |mean velocity|^2, jerk = (a_long,i - a_long,i-w) / (w dt).
// Lateral acceleration and curvature are judged only where the mean speed is at least
// `turn_speed` (below it the direction of motion is noise).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

#include "catf/map/geometry.h"

namespace catf::feasibility {

enum class VehicleClass : std::uint8_t { Car, Truck, Motorcycle };
// "car", "truck" (also "bus", "truck_bus"), "motorcycle"; FeasibilityError naming the value otherwise.
VehicleClass parse_vehicle_class(const std::string& name);
const char* vehicle_class_name(VehicleClass c);
// The class of an agent type as the track readers name it (INTERACTION's "car", "truck_bus",
// CommonRoad's "truck", "bus", "motorcycle", ...): Car for anything else.
VehicleClass vehicle_class_of_type(const std::string& agent_type);

struct KinematicLimits {
  double max_speed = 0.0;         // m/s
  double max_acceleration = 0.0;  // m/s^2, speeding up
  double max_deceleration = 0.0;  // m/s^2, braking (a positive number)
  double max_lateral = 0.0;       // m/s^2
  double max_curvature = 0.0;     // 1/m: tan(max steering angle) / wheelbase
  double max_jerk = 0.0;          // m/s^3, of the longitudinal acceleration
};
KinematicLimits default_limits(VehicleClass c);
// Overrides from "KEY=VALUE" text (keys max_speed, max_acceleration, max_deceleration,
// max_lateral, max_curvature, max_jerk; values > 0); FeasibilityError naming the item otherwise.
void set_limit(KinematicLimits& limits, const std::string& key_value);

struct KinematicOptions {
  double dt = 0.1;          // seconds per step
  double window = 0.8;      // seconds over which each derivative is taken (1 to 64 steps)
  double turn_speed = 3.0;  // m/s: lateral acceleration and curvature only at or above it
};

// The agent at t: its position and velocity (map frame). Without it (known false) the check
// starts at the first waypoint, and the first window's derivatives are not judged.
struct StartState {
  map::Point position;
  double vx = 0.0, vy = 0.0;
  bool known = false;
};

// Which limits a hypothesis breaks (bits; 0: feasible).
enum KinematicFlag : std::uint8_t {
  kTooFast = 1,
  kAccelerates = 2,
  kBrakes = 4,
  kLateral = 8,
  kCurvature = 16,
  kJerk = 32,
};

// Checks one hypothesis of `steps` waypoints. No allocation: at most kMaxSteps steps (longer
// hypotheses are judged on their first kMaxSteps).
inline constexpr std::size_t kMaxKinematicSteps = 1024;
std::uint8_t check_kinematics(const map::Point* waypoints, std::size_t steps, const StartState& start,
                              const KinematicLimits& limits, const KinematicOptions& options = {});

}  // namespace catf::feasibility
