// Internals of the synthetic town: the road network (ports, pieces, junctions, roundabouts, the
// lane graph) and the traffic simulation over it.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "catf/dataset/town.h"
#include "catf/common/random.h"

namespace catf::dataset::town {

using V2 = Eigen::Vector2d;
using catf::Rng;

constexpr double kLaneWidth = 3.5;

enum class LaneKind { Road, Connector, RingArc, Entry, Exit };
enum class Control { None, Junction, StopJunction, Yield };

struct Lane {
  LaneKind kind = LaneKind::Road;
  std::vector<V2> pts;
  std::vector<double> s;      // arc length at each point
  std::vector<double> kappa;  // signed curvature at each point
  double length = 0.0;
  double speed_limit = 13.9;
  std::vector<int> next;
  std::vector<double> weight;
  std::vector<int> prev;
  Control end_control = Control::None;  // what a vehicle must respect to leave this lane's end
  int control_id = -1;                  // junction or roundabout entry index
  int junction = -1, from_port = -1;    // connectors: their junction and incoming port slot
  int turn = 0;                         // connectors: -1 right, 0 straight, +1 left
  int roundabout = -1;                  // ring arcs, entries and exits
  int exit_port = -1;                   // roundabout exits: the port slot they lead to
  bool sink = false, source = false;
  int two_lane = 0;
  std::vector<int> conflicts;           // connectors: other connectors of the junction whose paths cross or merge
};

struct Junction {
  int node = -1;
  bool stop = false;
  int ports = 0;
};

struct Roundabout {
  int node = -1;
  V2 centre;
  double r_ring = 0.0;
  std::vector<int> entry_arc_before;  // per port slot: the ring arc that ends at its entry point
};

struct Network {
  std::vector<Lane> lanes;
  std::vector<Junction> junctions;
  std::vector<Roundabout> roundabouts;
  std::vector<std::vector<V2>> polygons;            // outer rings
  std::vector<std::vector<std::vector<V2>>> holes;  // per polygon
  std::vector<int> sources;
  TownStats stats;
};

Network build_network(const TownOptions& options, Rng& rng);

// Runs the traffic and fills rec (INTERACTION-like frames from 1) and the traffic part of stats.
void simulate(const Network& net, const TownOptions& options, Rng& rng, Recording& rec, TownStats& stats);

// Geometry helpers.
void finish_lane(Lane& lane);  // s, kappa, length from pts
std::vector<V2> bezier(const V2& p0, const V2& p1, const V2& p2, const V2& p3, double spacing);

}  // namespace catf::dataset::town
