#include "catf/dataset/town.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "catf/dataset/error.h"
#include "catf/dataset/readers.h"
#include "catf/map/load.h"
#include "io_util.h"
#include "town_internal.h"

namespace catf::dataset {
namespace {

// Millimetres, as the tracks; no -0.000 for a coordinate that is zero.
void append_ring(json::Writer& out, const std::vector<town::V2>& ring) {
  out.begin_array();
  for (std::size_t i = 0; i <= ring.size(); ++i) {  // closed, as GeoJSON wants
    const town::V2& p = ring[i % ring.size()];
    out.begin_array().fixed(p.x() == 0.0 ? 0.0 : p.x(), 3).fixed(p.y() == 0.0 ? 0.0 : p.y(), 3).end_array();
  }
  out.end_array();
}

// One feature a line.
std::string to_geojson(const town::Network& net, std::uint64_t seed) {
  json::Writer out;
  out.begin_object().field("type", "FeatureCollection").field("name", "catf synthetic town, seed " + std::to_string(seed));
  out.key("features").begin_array();
  for (std::size_t i = 0; i < net.polygons.size(); ++i) {
    out.line_break().begin_object().field("type", "Feature").key("properties").begin_object().field("id", i).end_object();
    out.key("geometry").begin_object().field("type", "Polygon").key("coordinates").begin_array();
    append_ring(out, net.polygons[i]);
    for (const auto& h : net.holes[i]) append_ring(out, h);
    out.end_array().end_object().end_object();
  }
  out.line_break().end_array().end_object();
  return out.take() + "\n";
}

void traffic_stats(const Recording& rec, TownStats& st) {
  std::vector<double> speeds;
  std::size_t stopped = 0;
  double accel_max = 0.0, decel_max = 0.0;
  for (const Track& t : rec.tracks)
    for (std::size_t k = 0; k < t.states.size(); ++k) {
      const double v = std::hypot(t.states[k].vx, t.states[k].vy);
      speeds.push_back(v);
      stopped += v < 0.1;
      if (k > 0) {
        const double a = (v - std::hypot(t.states[k - 1].vx, t.states[k - 1].vy)) / rec.dt;
        accel_max = std::max(accel_max, a);
        decel_max = std::max(decel_max, -a);
      }
    }
  st.states = speeds.size();
  if (speeds.empty()) return;
  double sum = 0.0;
  for (double v : speeds) sum += v;
  st.mean_speed = sum / static_cast<double>(speeds.size());
  std::sort(speeds.begin(), speeds.end());
  st.p95_speed = speeds[speeds.size() * 95 / 100];
  st.max_speed = speeds.back();
  st.max_accel = accel_max;
  st.max_decel = decel_max;
  st.stopped_fraction = static_cast<double>(stopped) / static_cast<double>(speeds.size());
}

}  // namespace

Town generate_town(const TownOptions& options) {
  Town town;
  Rng net_rng(options.seed * 0x9E3779B97F4A7C15ull + 1);
  town::Network net = town::build_network(options, net_rng);
  town.geojson = to_geojson(net, options.seed);
  town.map = map::load_geojson(town.geojson, "town_seed" + std::to_string(options.seed) + ".geojson", {});
  TownStats st = net.stats;
  st.polygons = town.map.polygons.size();
  const map::Box box = town.map.extent();
  st.extent_w = box.width();
  st.extent_h = box.height();
  Rng traffic_rng(options.seed * 0xD1B54A32D192ED03ull + 7);
  town.tracks.source = "synthetic town seed " + std::to_string(options.seed);
  town.tracks.scene_id = "town_seed" + std::to_string(options.seed);
  town::simulate(net, options, traffic_rng, town.tracks, st);
  // What is written is what a reader gets back: round through the CSV text (millimetres).
  Recording round = parse_interaction_csv(format_interaction_csv(town.tracks), "tracks.csv").at(0);
  round.source = town.tracks.source;
  round.scene_id = town.tracks.scene_id;
  town.tracks = std::move(round);
  traffic_stats(town.tracks, st);
  town.stats = st;
  return town;
}

void town_stats_json(json::Writer& out, const TownStats& s, const TownOptions& o) {
  out.field("seed", o.seed).field("columns", o.columns).field("rows", o.rows).field_fixed("block_m", o.block, 1);
  out.field_fixed("duration_s", o.duration_s, 1).field("target_vehicles", o.vehicles);
  out.field("intersections", s.intersections).field("four_way", s.four_way).field("t_junctions", s.t_junctions);
  out.field("roundabouts", s.roundabouts).field("curves", s.curves).field("stop_controlled", s.stop_controlled);
  out.field("border_roads", s.border_roads).field("curved_roads", s.curved_roads).field("two_lane_roads", s.two_lane_roads);
  out.field("lanes", s.lanes).field_fixed("lane_km", s.lane_km, 2).field("polygons", s.polygons);
  out.key("extent_m").begin_array().fixed(s.extent_w, 1).fixed(s.extent_h, 1).end_array();
  out.field("vehicles", s.vehicles).field("trucks", s.trucks).field("states", s.states).field("frames", s.frames);
  out.field_fixed("mean_speed", s.mean_speed, 2).field_fixed("p95_speed", s.p95_speed, 2);
  out.field_fixed("max_speed", s.max_speed, 2).field_fixed("max_accel", s.max_accel, 2);
  out.field_fixed("max_decel", s.max_decel, 2).field_fixed("stopped_fraction", s.stopped_fraction, 3);
  out.field("turns_left", s.turns_left).field("turns_right", s.turns_right).field("straight", s.straight);
  out.field("roundabout_passes", s.roundabout_passes).field("stop_sign_stops", s.stop_sign_stops);
}

void write_town(const Town& town, const TownOptions& options, const std::string& directory) {
  std::error_code ec;
  std::filesystem::create_directories(directory, ec);
  if (ec) throw DataError(directory + ": cannot create the directory (" + ec.message() + ")");
  const std::filesystem::path dir(directory);
  catf::write_file_atomically((dir / "map.geojson").string(), town.geojson);
  write_interaction_csv((dir / "tracks.csv").string(), town.tracks);
  json::Writer stats;
  stats.begin_object();
  town_stats_json(stats, town.stats, options);
  catf::write_file_atomically((dir / "town.json").string(), stats.end_object().take() + "\n");
}

}  // namespace catf::dataset
