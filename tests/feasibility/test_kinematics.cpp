// The kinematic check and stationary agents as obstacles, on hand-made cases.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "catf/feasibility/agent_obstacles.h"
#include "catf/feasibility/error.h"
#include "catf/feasibility/kinematics.h"

namespace cf = catf::feasibility;
using catf::map::Point;

namespace {

constexpr double kPi = 3.14159265358979323846;

// 50 steps of 0.1 s at `speed` along +x from the origin.
std::vector<Point> straight(double speed, std::size_t steps = 50) {
  std::vector<Point> w;
  for (std::size_t t = 1; t <= steps; ++t) w.push_back({speed * 0.1 * static_cast<double>(t), 0.0});
  return w;
}

cf::StartState moving(double vx, double vy = 0.0) { return {{0.0, 0.0}, vx, vy, true}; }

const cf::KinematicLimits kCar = cf::default_limits(cf::VehicleClass::Car);

}  // namespace

TEST(Kinematics, AConstantSpeedStraightLineAndAGentleCurvePass) {
  const std::vector<Point> w = straight(15.0);
  EXPECT_EQ(cf::check_kinematics(w.data(), w.size(), moving(15.0), kCar), 0);
  // A 100 m radius at 15 m/s: 2.25 m/s^2 lateral, curvature 0.01.
  std::vector<Point> arc;
  for (int t = 1; t <= 50; ++t) {
    const double a = 15.0 * 0.1 * t / 100.0;
    arc.push_back({100.0 * std::sin(a), 100.0 * (1.0 - std::cos(a))});
  }
  EXPECT_EQ(cf::check_kinematics(arc.data(), arc.size(), moving(15.0), kCar), 0);
}

TEST(Kinematics, ANinetyDegreeTurnAtTwentyMetresASecondFails) {
  // 20 m/s along +x, then within 1 s (a quarter circle of 12.7 m) along +y at the same speed.
  std::vector<Point> w;
  const double r = 20.0 / (kPi / 2.0);  // a quarter circle in 1 s
  Point p{0.0, 0.0};
  for (int t = 1; t <= 50; ++t) {
    const double s = 0.1 * t;
    if (s <= 1.0) {
      const double a = (kPi / 2.0) * s;
      p = {r * std::sin(a), r * (1.0 - std::cos(a))};
    } else {
      p = {r, r + 20.0 * (s - 1.0)};
    }
    w.push_back(p);
  }
  const std::uint8_t f = cf::check_kinematics(w.data(), w.size(), moving(20.0), kCar);
  EXPECT_TRUE(f & cf::kLateral) << int(f);
  EXPECT_FALSE(f & cf::kCurvature) << "a 12.7 m radius is a car's, at a lower speed";
  EXPECT_FALSE(f & cf::kTooFast);
  // A 2.5 m radius at 4 m/s: 6.4 m/s^2 is within the friction limit, the turn is not within the
  // steering's (4 m for a car).
  std::vector<Point> tight;
  for (int t = 1; t <= 50; ++t) {
    const double a = 4.0 * 0.1 * t / 2.5;
    tight.push_back({2.5 * std::sin(a), 2.5 * (1.0 - std::cos(a))});
  }
  EXPECT_EQ(cf::check_kinematics(tight.data(), tight.size(), moving(4.0), kCar), cf::kCurvature);
}

TEST(Kinematics, EachLimitIsJudgedOnItsOwn) {
  const std::vector<Point> fast = straight(80.0);
  EXPECT_EQ(cf::check_kinematics(fast.data(), fast.size(), moving(80.0), kCar), cf::kTooFast);
  // From rest to 30 m/s at once: the first windows see 30 m/s^2 of acceleration.
  const std::vector<Point> jump = straight(30.0);
  EXPECT_TRUE(cf::check_kinematics(jump.data(), jump.size(), moving(0.0), kCar) & cf::kAccelerates);
  // 20 m/s at t, then standing still: braking beyond any car's.
  const std::vector<Point> still(50, Point{0.0, 0.0});
  EXPECT_TRUE(cf::check_kinematics(still.data(), still.size(), moving(20.0), kCar) & cf::kBrakes);
  // The same jump without a known start is not judged (nothing to compare the first speed with).
  EXPECT_EQ(cf::check_kinematics(jump.data(), jump.size(), cf::StartState{}, kCar), 0);
  // A sudden stop from 15 m/s halfway: braking and jerk.
  std::vector<Point> stop = straight(15.0, 25);
  stop.resize(50, stop.back());
  const std::uint8_t f = cf::check_kinematics(stop.data(), stop.size(), moving(15.0), kCar);
  EXPECT_TRUE(f & cf::kBrakes);
  EXPECT_TRUE(f & cf::kJerk);
  // A truck may not take the lateral acceleration a car may.
  std::vector<Point> arc;
  for (int t = 1; t <= 50; ++t) {
    const double a = 12.0 * 0.1 * t / 30.0;  // 30 m radius at 12 m/s: 4.8 m/s^2
    arc.push_back({30.0 * std::sin(a), 30.0 * (1.0 - std::cos(a))});
  }
  EXPECT_EQ(cf::check_kinematics(arc.data(), arc.size(), moving(12.0), kCar), 0);
  EXPECT_TRUE(cf::check_kinematics(arc.data(), arc.size(), moving(12.0), cf::default_limits(cf::VehicleClass::Truck)) &
              cf::kLateral);
}

TEST(Kinematics, LimitsAndClassesByName) {
  cf::KinematicLimits l = kCar;
  cf::set_limit(l, "max_lateral=4.5");
  EXPECT_EQ(l.max_lateral, 4.5);
  EXPECT_THROW(cf::set_limit(l, "max_lateral=-1"), cf::FeasibilityError);
  EXPECT_THROW(cf::set_limit(l, "lateral=3"), cf::FeasibilityError);
  EXPECT_THROW(cf::set_limit(l, "max_speed=fast"), cf::FeasibilityError);
  EXPECT_EQ(cf::parse_vehicle_class("Bus"), cf::VehicleClass::Truck);
  EXPECT_THROW(cf::parse_vehicle_class("tram"), cf::FeasibilityError);
  EXPECT_EQ(cf::vehicle_class_of_type("truck_bus"), cf::VehicleClass::Truck);
  EXPECT_EQ(cf::vehicle_class_of_type("motorcycle"), cf::VehicleClass::Motorcycle);
  EXPECT_EQ(cf::vehicle_class_of_type("vehicle"), cf::VehicleClass::Car);
}

TEST(StationaryAgents, RectanglesOverlapBySeparatingAxes) {
  const cf::OrientedBox a{{0.0, 0.0}, 0.0, 4.0, 2.0};
  EXPECT_TRUE(cf::boxes_overlap(a, {{3.9, 0.0}, 0.0, 4.0, 2.0}));
  EXPECT_TRUE(cf::boxes_overlap(a, {{4.0, 0.0}, 0.0, 4.0, 2.0}));  // touching counts
  EXPECT_FALSE(cf::boxes_overlap(a, {{4.01, 0.0}, 0.0, 4.0, 2.0}));
  // Turned 45 degrees: its corner reaches 2.12 m along x from its centre.
  EXPECT_TRUE(cf::boxes_overlap(a, {{4.0, 0.0}, kPi / 4.0, 4.0, 2.0}));
  EXPECT_FALSE(cf::boxes_overlap(a, {{4.2, 0.0}, kPi / 4.0, 4.0, 2.0}));
}

TEST(StationaryAgents, AParkedCarOverlappedByAHypothesisCollides) {
  // A car parked 30 m ahead in the lane, and another at the kerb beside the path.
  const cf::StationaryAgents parked({{{30.0, 0.0}, 0.0, 4.5, 1.8}, {{15.0, 3.5}, 0.0, 4.5, 1.8}}, {"p1", "p2"});
  const std::vector<Point> through = straight(10.0);  // drives through p1 at 3 s
  EXPECT_TRUE(cf::hypothesis_collides(parked, through.data(), through.size(), {0.0, 0.0}, 0.0, 4.5, 1.8, {}));
  std::vector<Point> stops = straight(10.0, 22);  // stops 5.5 m behind p1's rear (22 m)
  stops.resize(50, stops.back());
  EXPECT_FALSE(cf::hypothesis_collides(parked, stops.data(), stops.size(), {0.0, 0.0}, 0.0, 4.5, 1.8, {}));
  // A point footprint slips between; skipping p1 (an overlap there at t) lets the path through.
  EXPECT_TRUE(cf::hypothesis_collides(parked, through.data(), through.size(), {0.0, 0.0}, 0.0, 0.0, 0.0, {}));
  EXPECT_FALSE(cf::hypothesis_collides(parked, through.data(), through.size(), {0.0, 0.0}, 0.0, 4.5, 1.8, {0}));
  EXPECT_EQ(parked.overlapping({{28.0, 0.5}, 0.0, 4.5, 1.8}), std::vector<std::uint32_t>{0});
  EXPECT_EQ(parked.find("p2"), 1);
  // A parked car whose positions jitter by centimetres does not spin into its neighbour.
  const cf::StationaryAgents row({{{5.0, 0.0}, 0.0, 4.5, 1.8}}, {"n"});
  std::vector<Point> jitter;
  for (int t = 0; t < 50; ++t) jitter.push_back({0.0 + 0.02 * ((t % 3) - 1), 0.02 * ((t % 2) ? 1 : -1)});
  EXPECT_FALSE(cf::hypothesis_collides(row, jitter.data(), jitter.size(), {0.0, 0.0}, 0.0, 4.5, 1.8, {}));
  EXPECT_THROW(cf::StationaryAgents({{{0.0, 0.0}, 0.0, NAN, 1.0}}, {"x"}), cf::FeasibilityError);
}
