// The full feasibility check of 50-step hypotheses on a real map, one core: the road (the grid
// index), the kinematics and the stationary agents, against the road test alone in the same run.
// Hypotheses: constant-velocity rollouts of the recording's agents at every 10th frame, each
// turned by 6 yaw rates (-0.3..0.3 rad/s), so that some turn off the road, some break the
// lateral limit and some run into parked cars. Then the whole filter (filter_with_checks, its
// defaults) with and without snapping the waypoints near the road onto it. One JSON line.
//
//   feasibility_bench [--map M --tracks T] [--repeats 5] [--snap 3]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "catf/dataset/feasibility_inputs.h"
#include "catf/dataset/readers.h"
#include "catf/feasibility/filter.h"
#include "catf/feasibility/report.h"
#include "catf/map/grid_index.h"
#include "catf/map/load.h"

namespace {

namespace cf = catf::feasibility;
const std::string kShared = CATF_SHARED_DATA;

cf::Predictions rollouts(const catf::dataset::Recording& rec, std::size_t steps) {
  cf::Predictions p;
  const double rates[6] = {0.0, 0.1, -0.1, 0.3, -0.3, 0.2};
  for (const catf::dataset::Track& t : rec.tracks)
    for (std::int64_t f = t.first_frame; f < t.end_frame(); f += 10) {
      const catf::dataset::AgentState* s = t.at(f);
      if (!s) continue;
      cf::AgentPrediction a;
      a.scene_id = rec.scene_id + "@" + std::to_string(f + rec.first_frame_id);
      a.agent_id = t.id, a.steps = steps, a.offset = p.waypoints.size();
      const double v = std::hypot(s->vx, s->vy);
      for (int k = 0; k < 6; ++k) {
        a.modes.push_back(k), a.confidences.push_back(k == 0 ? 0.5 : 0.1);
        double x = s->x, y = s->y, h = std::atan2(s->vy, s->vx);
        for (std::size_t i = 0; i < steps; ++i) {
          h += rates[k] * 0.1, x += v * std::cos(h) * 0.1, y += v * std::sin(h) * 0.1;
          p.waypoints.push_back({x, y});
        }
      }
      p.agents.push_back(a);
    }
  return p;
}

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

}  // namespace

int main(int argc, char** argv) {
  std::string map_path = kShared + "/interaction/maps/DR_USA_Intersection_GL.osm";
  std::string tracks_path = kShared + "/interaction/recorded_trackfiles/DR_USA_Intersection_GL/vehicle_tracks_000.csv.gz";
  int repeats = 5;
  double snap = catf::feasibility::FilterOptions{}.snap;
  for (int a = 1; a + 1 < argc; a += 2) {
    const std::string k = argv[a];
    if (k == "--map") map_path = argv[a + 1];
    else if (k == "--tracks") tracks_path = argv[a + 1];
    else if (k == "--repeats") repeats = std::atoi(argv[a + 1]);
    else if (k == "--snap") snap = std::atof(argv[a + 1]);
    else {
      std::fprintf(stderr, "usage: feasibility_bench [--map M --tracks T] [--repeats 5] [--snap 3]\n");
      return 2;
    }
  }
  if (!std::filesystem::exists(tracks_path)) {
    std::fprintf(stderr, "feasibility_bench: skipped: %s is not there (../shared/data)\n", tracks_path.c_str());
    return 77;
  }
  try {
    const catf::map::DrivableMap map = catf::map::load_map(map_path);
    const catf::map::GridIndex index = catf::map::GridIndex::build(map);
    const std::vector<catf::dataset::Recording> recs = catf::dataset::read_tracks(tracks_path);
    const cf::Predictions p = rollouts(recs.at(0), 50);
    const catf::dataset::FeasibilityInputs in = catf::dataset::feasibility_inputs(p, recs, std::nullopt, &index);
    const cf::FeasibilityOptions options;
    std::vector<std::uint8_t> flags(p.waypoints.size());
    double road_s = 1e9, full_s = 1e9;
    cf::FeasibilityReport report;
    for (int r = 0; r < repeats; ++r) {
      auto t0 = std::chrono::steady_clock::now();
      cf::check_waypoints(index, p, options.road, flags.data());
      road_s = std::min(road_s, seconds_since(t0));
      t0 = std::chrono::steady_clock::now();
      cf::check_waypoints(index, p, options.road, flags.data());
      const std::vector<std::uint8_t> h = cf::check_hypotheses(p, flags, in.agents, in.scenes, options);
      full_s = std::min(full_s, seconds_since(t0));
      report = cf::feasibility_report(p, flags, h, {6});
    }
    cf::FilterContext context;
    context.maps = {&index};
    context.agents = in.agents;
    context.scenes = in.scenes;
    cf::FilterOptions snapping, plain;
    snapping.snap = snap;
    plain.snap = 0.0;
    // Each in its own loop: the first run after the other pays for the memory that one freed.
    auto best_of = [&](const cf::FilterOptions& o) {
      double best = 1e9;
      for (int r = 0; r < repeats; ++r) {
        const auto t0 = std::chrono::steady_clock::now();
        cf::filter_with_checks(p, flags, context, o);
        best = std::min(best, seconds_since(t0));
      }
      return best;
    };
    const double filter_s = best_of(snapping), plain_s = best_of(plain);
    cf::Predictions moved = p;
    std::vector<std::uint8_t> moved_flags = flags;
    cf::clear_own_place(p, in.agents, moved_flags);  // as the filter does first
    const std::size_t snapped = cf::snap_to_road(context, p, snapping.snap, moved_flags, moved.waypoints.data());
    const double n = static_cast<double>(p.hypothesis_count());
    std::printf("{\"bench\":\"feasibility\",\"map\":\"%s\",\"hypotheses\":%zu,\"steps\":50,\"stationary_agents\":%zu,"
                "\"threads\":1,\"hypotheses_per_s\":%.0f,\"road_only_hypotheses_per_s\":%.0f,\"full_vs_road_time\":%.2f,"
                "\"offroad_hypothesis_rate\":%.4f,\"kinematic_rate\":%.4f,\"collision_rate\":%.4f,"
                "\"target_hypotheses_per_s\":1000000,\"meets_target\":%s,\"filter_hypotheses_per_s\":%.0f,"
                "\"filter_no_snap_hypotheses_per_s\":%.0f,\"snap_m\":%g,\"snapped_waypoints\":%zu}\n",
                std::filesystem::path(map_path).filename().c_str(), p.hypothesis_count(), in.stationary_agents,
                n / full_s, n / road_s, full_s / road_s, report.rates[0].offroad_hypotheses,
                report.rates[0].kinematic_rate, report.rates[0].collision_rate, n / full_s >= 1e6 ? "true" : "false",
                n / filter_s, n / plain_s, snap, snapped);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "feasibility_bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
