// catf generate: the synthetic town (map + tracks) into a directory.
#include <chrono>
#include <cstdlib>
#include <cstdio>

#include "args.h"
#include "catf/dataset/samples.h"
#include "catf/dataset/town.h"
#include "commands.h"

namespace catf::cli {

int cmd_generate(const std::vector<std::string>& argv) {
  const Args args(argv, {"--seed", "--out", "--duration", "--vehicles", "--grid", "--block"}, {"--json"});
  const std::string out = args.require("--out");
  dataset::TownOptions o;
  const long seed = args.integer("--seed", 1);
  if (seed < 0) throw UsageError("--seed must be >= 0");
  o.seed = static_cast<std::uint64_t>(seed);
  o.duration_s = args.number("--duration", o.duration_s);
  if (o.duration_s <= 0 || o.duration_s > 36000) throw UsageError("--duration must be in (0, 36000] seconds");
  const long vehicles = args.integer("--vehicles", o.vehicles);
  if (vehicles < 1 || vehicles > 5000) throw UsageError("--vehicles must be 1..5000");
  o.vehicles = static_cast<int>(vehicles);
  o.block = args.number("--block", o.block);
  if (o.block < 100 || o.block > 1000) throw UsageError("--block must be 100..1000 m");
  if (args.has("--grid")) {
    const std::string g = args.get("--grid");
    const std::size_t x = g.find('x');
    char* end = nullptr;
    const long c = x == std::string::npos ? 0 : std::strtol(g.c_str(), &end, 10);
    const long r = x == std::string::npos ? 0 : std::strtol(g.c_str() + x + 1, &end, 10);
    if (x == std::string::npos || *end != '\0' || c < 2 || r < 2 || c > 20 || r > 20)
      throw UsageError("--grid wants COLUMNSxROWS, each 2..20, got '" + g + "'");
    o.columns = static_cast<int>(c), o.rows = static_cast<int>(r);
  }
  const auto start = std::chrono::steady_clock::now();
  const dataset::Town town = dataset::generate_town(o);
  dataset::write_town(town, o, out);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const std::size_t samples = dataset::enumerate_samples(town.tracks, 0).size();
  const dataset::TownStats& s = town.stats;
  if (args.has("--json")) {
    json::Writer line;
    line.begin_object();
    dataset::town_stats_json(line, s, o);
    line.field("samples", samples).field("out", out).field_fixed("seconds", seconds, 2);
    print_json(line.end_object());
    return 0;
  }
  std::printf("wrote      %s/map.geojson, tracks.csv, town.json (%.1f s)\n", out.c_str(), seconds);
  std::printf("network    %d intersections (%d 4-way, %d T, %d roundabouts), %d curves, %d stop-controlled\n",
              s.intersections, s.four_way, s.t_junctions, s.roundabouts, s.curves, s.stop_controlled);
  std::printf("roads      %zu lanes, %.1f lane-km, %d curved roads, %d two-lane roads, %d border roads, %zu polygons\n",
              s.lanes, s.lane_km, s.curved_roads, s.two_lane_roads, s.border_roads, s.polygons);
  std::printf("traffic    %zu vehicles (%zu trucks), %zu states over %zu frames\n", s.vehicles, s.trucks, s.states, s.frames);
  std::printf("speed      mean %.1f m/s, p95 %.1f, max %.1f; accel max %.1f, decel max %.1f m/s2; stopped %.1f%%\n",
              s.mean_speed, s.p95_speed, s.max_speed, s.max_accel, s.max_decel, 100 * s.stopped_fraction);
  std::printf("choices    %zu left, %zu right, %zu straight, %zu roundabout passes, %zu stop-sign stops\n", s.turns_left,
              s.turns_right, s.straight, s.roundabout_passes, s.stop_sign_stops);
  std::printf("samples    %zu (history 10, future 50, stride 10)\n", samples);
  return 0;
}

}  // namespace catf::cli
