// The synthetic town: a road network (straight and curved roads, 4-way and T intersections,
// roundabouts, one or two lanes per direction) written as GeoJSON in local metres, and traffic
// that follows the lanes with a kinematic bicycle model, IDM car following, turn choices at
// junctions, stop signs and yielding, written as INTERACTION CSV. Deterministic from the seed.
#pragma once

#include <cstdint>
#include <map>
#include <string>

#include "catf/common/json.h"
#include "catf/dataset/error.h"
#include "catf/dataset/tracks.h"
#include "catf/map/drivable_map.h"

namespace catf::dataset {

struct TownOptions {
  std::uint64_t seed = 1;
  int columns = 4, rows = 4;     // intersections in the grid
  double block = 170.0;          // metres between neighbouring intersections (before jitter)
  double duration_s = 600.0;     // recorded time
  double warmup_s = 30.0;        // simulated before recording starts
  int vehicles = 80;             // traffic is kept near this many vehicles
  double dt = 0.1;               // recording period (the simulation substeps it)
};

struct TownStats {
  // network
  int intersections = 0, four_way = 0, t_junctions = 0, roundabouts = 0, curves = 0;
  int stop_controlled = 0, border_roads = 0, curved_roads = 0, two_lane_roads = 0;
  std::size_t lanes = 0, polygons = 0;
  double lane_km = 0.0, extent_w = 0.0, extent_h = 0.0;
  // traffic
  std::size_t vehicles = 0, trucks = 0, states = 0, frames = 0;
  double mean_speed = 0.0, p95_speed = 0.0, max_speed = 0.0;
  double max_accel = 0.0, max_decel = 0.0, stopped_fraction = 0.0;
  std::size_t turns_left = 0, turns_right = 0, straight = 0, roundabout_passes = 0, stop_sign_stops = 0;
};

struct Town {
  map::DrivableMap map;      // what the GeoJSON holds, as the map core loads it
  std::string geojson;       // the map file's text
  Recording tracks;          // scene_id "town_seed<S>"
  TownStats stats;
};

Town generate_town(const TownOptions& options = {});

// Writes DIR/map.geojson, DIR/tracks.csv (INTERACTION columns) and DIR/town.json (options and
// stats), each atomically; creates DIR.
void write_town(const Town& town, const TownOptions& options, const std::string& directory);
// town.json's members (the options, then the statistics, rounded as they are measured), written
// into the object open in `out` (catf generate --json adds its own after them).
void town_stats_json(json::Writer& out, const TownStats& stats, const TownOptions& options);

}  // namespace catf::dataset
