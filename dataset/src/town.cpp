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

void append_ring(std::string& out, const std::vector<town::V2>& ring) {
  char buf[64];
  out += '[';
  for (std::size_t i = 0; i <= ring.size(); ++i) {  // closed, as GeoJSON wants
    const town::V2& p = ring[i % ring.size()];
    std::snprintf(buf, sizeof(buf), "%s[%.3f,%.3f]", i ? "," : "", p.x() == 0.0 ? 0.0 : p.x(), p.y() == 0.0 ? 0.0 : p.y());
    out += buf;
  }
  out += ']';
}

std::string to_geojson(const town::Network& net, std::uint64_t seed) {
  std::string out = "{\"type\":\"FeatureCollection\",\"name\":\"catf synthetic town, seed " + std::to_string(seed) +
                    "\",\"features\":[\n";
  for (std::size_t i = 0; i < net.polygons.size(); ++i) {
    out += i ? ",\n" : "";
    out += "{\"type\":\"Feature\",\"properties\":{\"id\":" + std::to_string(i) + "},\"geometry\":{\"type\":\"Polygon\",\"coordinates\":[";
    append_ring(out, net.polygons[i]);
    for (const auto& h : net.holes[i]) {
      out += ',';
      append_ring(out, h);
    }
    out += "]}}";
  }
  out += "\n]}\n";
  return out;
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

std::string town_stats_json(const TownStats& s, const TownOptions& o) {
  char buf[2048];
  std::snprintf(buf, sizeof(buf),
                "{\"seed\":%llu,\"columns\":%d,\"rows\":%d,\"block_m\":%.1f,\"duration_s\":%.1f,\"target_vehicles\":%d,"
                "\"intersections\":%d,\"four_way\":%d,\"t_junctions\":%d,\"roundabouts\":%d,\"curves\":%d,"
                "\"stop_controlled\":%d,\"border_roads\":%d,\"curved_roads\":%d,\"two_lane_roads\":%d,"
                "\"lanes\":%zu,\"lane_km\":%.2f,\"polygons\":%zu,\"extent_m\":[%.1f,%.1f],"
                "\"vehicles\":%zu,\"trucks\":%zu,\"states\":%zu,\"frames\":%zu,"
                "\"mean_speed\":%.2f,\"p95_speed\":%.2f,\"max_speed\":%.2f,\"max_accel\":%.2f,\"max_decel\":%.2f,"
                "\"stopped_fraction\":%.3f,\"turns_left\":%zu,\"turns_right\":%zu,\"straight\":%zu,"
                "\"roundabout_passes\":%zu,\"stop_sign_stops\":%zu}",
                static_cast<unsigned long long>(o.seed), o.columns, o.rows, o.block, o.duration_s, o.vehicles, s.intersections,
                s.four_way, s.t_junctions, s.roundabouts, s.curves, s.stop_controlled, s.border_roads, s.curved_roads,
                s.two_lane_roads, s.lanes, s.lane_km, s.polygons, s.extent_w, s.extent_h, s.vehicles, s.trucks, s.states,
                s.frames, s.mean_speed, s.p95_speed, s.max_speed, s.max_accel, s.max_decel, s.stopped_fraction, s.turns_left,
                s.turns_right, s.straight, s.roundabout_passes, s.stop_sign_stops);
  return buf;
}

void write_town(const Town& town, const TownOptions& options, const std::string& directory) {
  std::error_code ec;
  std::filesystem::create_directories(directory, ec);
  if (ec) throw DataError(directory + ": cannot create the directory (" + ec.message() + ")");
  const std::filesystem::path dir(directory);
  catf::write_file_atomically((dir / "map.geojson").string(), town.geojson);
  write_interaction_csv((dir / "tracks.csv").string(), town.tracks);
  catf::write_file_atomically((dir / "town.json").string(), town_stats_json(town.stats, options) + "\n");
}

}  // namespace catf::dataset
