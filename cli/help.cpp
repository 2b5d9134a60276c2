#include "help.h"

#include <algorithm>

namespace catf::cli {
namespace {

using Flags = std::vector<FlagHelp>;

Flags join(std::initializer_list<Flags> groups) {
  Flags out;
  for (const Flags& g : groups) out.insert(out.end(), g.begin(), g.end());
  return out;
}

const Flags kMap = {
    {"--map FILE", "the map: Lanelet2 OSM, Argoverse 2 JSON, CommonRoad XML, GeoJSON (gzip or plain), or an index from catf index"},
    {"--format F", "lanelet2|argoverse2|commonroad|geojson (default: by extension, then content)"},
    {"--origin LAT,LON", "origin of the local frame for lat/lon maps (default 0,0 for Lanelet2; GeoJSON is metres without it)"},
    {"--lenient", "skip malformed map elements with a warning instead of failing"},
    {"--cell-size M", "the index's cell size in metres (default: chosen from the map)"},
};

const Flags kPred = {
    {"--pred FILE", "predictions: the long CSV scene_id,agent_id,mode,confidence,step,x,y or l5kit's wide CSV"},
    {"--agents FILE", "l5kit wide CSV: the agents' positions (timestamp,track_id,x,y), its coordinates being offsets"},
    {"--absolute", "l5kit wide CSV: its coordinates are absolute"},
    {"--renormalize", "divide each agent's confidences by their sum (default: they must sum to 1)"},
};

const Flags kCheck = {
    {"--unmapped count|exclude", "waypoints outside the map's extent: counted as off-road (default) or left out of r_o"},
    {"--obstacles FILE", "an OctoMap .bt/.ot of static obstacles; a waypoint hitting one is infeasible too"},
    {"--footprint point|L,W", "with --obstacles: the vehicle's footprint (default point)"},
    {"--ground-z Z", "with --obstacles: the ground height (default 0)"},
    {"--z-min A", "with --obstacles: the lowest obstacle height above the ground that counts (default 0.2)"},
    {"--z-max B", "with --obstacles: the highest (default 2.0)"},
    {"--threads N", "threads for the map queries (default 1; 0: every core)"},
};

const Flags kData = {
    {"--data MANIFEST", "recordings: one 'MAP TRACKS [stride=S] [weight=W] [split=NAME]' per line, paths relative to the manifest (repeatable)"},
    {"--map FILE --tracks PATH", "one more recording on its map (repeatable, in pairs); the map flags apply to every map"},
    {"--tracks-format F", "interaction|commonroad|l5kit (default: by extension, then content)"},
    {"--cache DIR", "the feature cache (default $CATF_CACHE_DIR, $XDG_CACHE_HOME/catf or ~/.cache/catf)"},
    {"--no-cache", "build features in memory only"},
    {"--progress", "a line per recording as its features are built or read"},
    {"--stride N", "frames between a track's samples (default 10)"},
    {"--types car,truck", "only agents of these types (default: all)"},
    {"--split-seed S", "the shuffle that deals recordings to train/val/test (default 0)"},
    {"--towns N", "without recordings: N synthetic towns (default 1)"},
    {"--town-seed S", "the first town's seed (default 1)"},
    {"--town-size N", "towns of N x N blocks (default 4)"},
    {"--town-duration S", "seconds of traffic per town (default 600)"},
    {"--town-vehicles N", "vehicles per town (default 80)"},
};

const Flags kFilter = {
    {"--lambda L", "the filter's weight exp(-L x off-road fraction) (default 10)"},
    {"--tolerance M", "off-road waypoints within M metres of the road count as on it (default 0)"},
    {"--snap M", "off-road waypoints within M metres of the road move onto it, for agents on the road at t (default 3; 0: none)"},
    {"--kinematic-weight W", "a hypothesis breaking a kinematic limit loses exp(-W) (default 3; needs the agents' states)"},
    {"--collision-weight W", "one hitting a stationary agent loses exp(-W) (default 1; needs the tracks: catf filter --tracks, catf eval)"},
    {"--protect-first F", "the most confident hypothesis keeps its place while under F of its waypoints are off the road (default 0.8; 0: judged as the others)"},
    {"--hard", "drop infeasible hypotheses instead of reweighting them"},
    {"--keep K", "keep at most the K most confident hypotheses (default: all)"},
};

std::vector<CommandHelp> make_table() {
  std::vector<CommandHelp> t;
  t.push_back({"query", "is each point drivable?",
               "catf query --map FILE (--points FILE.csv | --xy X Y) [map flags] [--json]",
               join({kMap,
                     {{"--points FILE", "CSV with columns x and y (any case, any place; gzip or plain); every column is kept"},
                      {"--xy X Y", "one point"},
                      {"--json", "a summary line instead of the rows: points, drivable, not_drivable, drivable_fraction, query_ms, build_ms"}}}),
               "catf query --map DR_USA_Intersection_EP0.osm --xy 965.783 988.577", false});
  t.push_back({"map-info", "what a map holds, what its loader skipped, the index's grid",
               "catf map-info --map FILE [map flags] [--json]",
               join({kMap, {{"--json", "one line: map, format, polygons, vertices, edges, skipped, extent, grid, load_ms, build_ms, index_bytes"}}}),
               "catf map-info --map DR_USA_Roundabout_FT.osm", false});
  t.push_back({"index", "build a map's index once and save it",
               "catf index --map FILE --out FILE.catfidx [map flags]",
               join({kMap, {{"--out FILE", "where the index goes (written atomically); --map FILE.catfidx loads it later"}}}),
               "catf index --map city.osm --out city.catfidx", false});
  t.push_back({"offroad-rate", "r_o,K (eq. 12) of anyone's predictions",
               "catf offroad-rate --map FILE --pred FILE [--k 3] [prediction flags] [check flags] [--json]",
               join({kMap, kPred, kCheck,
                     {{"--k K", "the K most confident hypotheses of each agent (default 3)"},
                      {"--per-agent OUT.csv", "each agent's counts and rate"},
                      {"--per-step OUT.csv", "each step's counts and rate"},
                      {"--json", "one line: offroad_rate, offroad_waypoints, waypoints, agents, hypotheses, k, outside_map_rate, ..."}}}),
               "catf offroad-rate --map map.osm --pred pred.csv --k 3 --json", false});
  t.push_back({"feasibility", "the road, kinematic and collision checks of anyone's predictions",
               "catf feasibility --map FILE --pred FILE [--tracks FILE] [--frame F] [--obstacles FILE] [--json]",
               join({kMap, kPred, kCheck,
                     {{"--tracks FILE", "the recording: each agent's state at t (kinematics) and the stationary agents (obstacles)"},
                      {"--tracks-format F", "interaction|commonroad|l5kit (default: by content)"},
                      {"--frame F", "the file's frame number of t, for predictions whose scene_id is not RECORDING@FRAME"},
                      {"--limit CLASS:KEY=V", "override a kinematic limit (car|truck|motorcycle; max_speed, max_acceleration, max_deceleration, max_lateral, max_curvature, max_jerk), repeatable"},
                      {"--window S", "seconds over which speeds and accelerations are taken (default 0.8)"},
                      {"--turn-speed V", "lateral acceleration and curvature judged from this speed, m/s (default 3)"},
                      {"--stationary-speed V", "agents slower at t are obstacles, m/s (default 0.5) ..."},
                      {"--stationary-for S", "... when so for the last S seconds (default 10) or standing off the road"},
                      {"--queue-lateral M", "a stopped agent skips the obstacles on the road within M m of its axis: its queue (default 1.5, 0 off)"},
                      {"--json", "one line: agents, hypotheses, offroad_rate_K, kinematic_rate_K, collision_rate_K (K = 1, 3, 6), counts"}}}),
               "catf feasibility --map map.osm --pred pred.csv --tracks tracks.csv --frame 100 --json", false});
  t.push_back({"metrics", "minADE_K, minFDE_K, r_o,K and NLL of predictions against the truth",
               "catf metrics --map FILE --pred FILE --truth FILE [--steps N] [prediction flags] [check flags] [--json]",
               join({kMap, kPred, kCheck,
                     {{"--truth FILE", "CSV scene_id,agent_id,step,x,y[,avail]"},
                      {"--steps N", "only the first N steps of every prediction and truth (default: all)"},
                      {"--json", "one line with every metric for K = 1, 3, 6"}}}),
               "catf metrics --map map.osm --pred pred.csv --truth truth.csv --json", false});
  t.push_back({"filter", "reweight hypotheses by how much of each leaves the road",
               "catf filter --map FILE --pred FILE --out FILE [--lambda 10] [--hard] [--keep K] [check flags] [--json]",
               join({kMap, kPred, kCheck, kFilter,
                     {{"--out FILE", "the filtered predictions, in the format read"},
                      {"--tracks FILE", "the recording: each agent's own place, kinematics and the stationary agents"},
                      {"--frame F", "with --tracks: the file's frame number of t, for scene_ids without @FRAME"},
                      {"--json", "one line: counts and r_o before and after"}}}),
               "catf filter --map map.osm --pred pred.csv --out filtered.csv", false});
  t.push_back({"dataset stats", "what a track file holds",
               "catf dataset stats [--tracks PATH] [--tracks-format F] [--l5kit-ego] [--json]",
               {{"--tracks PATH", "INTERACTION CSV, CommonRoad XML (gzip or plain) or an l5kit zarr directory (default: the synthetic town)"},
                {"--tracks-format F", "interaction|commonroad|l5kit (default: by extension, then content)"},
                {"--seed S", "without --tracks: the synthetic town's seed (default 1)"},
                {"--l5kit-ego", "l5kit: add the ego vehicle as track ego"},
                {"--json", "one line: tracks, states, frames, duration_s, types, recordings, samples, approximate_states, dt, ..."}},
               "catf dataset stats --tracks vehicle_tracks_000.csv.gz --json", false});
  t.push_back({"render", "one agent's bird's-eye raster, with predictions",
               "catf render [--map FILE --tracks PATH] --agent ID --frame F --out FILE.png [--pred FILE] [options]",
               join({kMap,
                     {{"--tracks PATH", "the tracks (with --map; default: the synthetic town)"},
                      {"--agent ID", "the agent's track id"},
                      {"--frame F", "the file's frame number"},
                      {"--out FILE.png", "the picture (written atomically)"},
                      {"--pred FILE", "predictions to draw (either format); repeated: one panel each, side by side"},
                      {"--label TEXT", "with repeated --pred: each panel's title (one per --pred)"},
                      {"--scene ID", "the scene of the predictions when several have the agent"},
                      {"--size N|WxH", "pixels (default 800)"},
                      {"--resolution M", "metres per pixel (default: a view of 100 m)"},
                      {"--agent-at X,Y", "where the agent sits, as fractions of the width and height (default 0.25,0.5)"},
                      {"--history N", "afterimages of the last N frames (default 10)"},
                      {"--tracks-format F", "as for dataset stats"},
                      {"--seed S", "without --map: the synthetic town's seed (default 1)"},
                      {"--l5kit-ego", "l5kit: the ego vehicle as track ego"}},
                     kPred}),
               "catf render --map map.osm --tracks tracks.csv --agent 17 --frame 250 --out a17.png --pred pred.csv", false});
  t.push_back({"view", "one self-contained HTML page to look at a map, its tracks and predictions",
               "catf view --map FILE [--tracks PATH] [--frame F] [--pred FILE] [--truth FILE] --out FILE.html",
               join({kMap,
                     {{"--tracks PATH", "the agents, with a time slider (one recording: the first, or --scene)"},
                      {"--scene ID", "which recording of --tracks"},
                      {"--frame F", "the file's frame number the slider starts at"},
                      {"--truth FILE", "ground truth (scene_id,agent_id,step,x,y[,avail]) drawn as dots"},
                      {"--out FILE.html", "the page (written atomically; it fetches nothing when opened)"}},
                     kPred}),
               "catf view --map map.osm --tracks tracks.csv --pred pred.csv --out view.html", false});
  t.push_back({"generate", "write a synthetic town (map, tracks, statistics)",
               "catf generate --out DIR [--seed 1] [--duration 600] [--vehicles 80] [--grid 4x4] [--block 170] [--json]",
               {{"--out DIR", "map.geojson, tracks.csv and town.json go here"},
                {"--seed S", "the town (default 1)"},
                {"--duration S", "seconds of traffic (default 600)"},
                {"--vehicles N", "vehicles (default 80)"},
                {"--grid CxR", "blocks (default 4x4)"},
                {"--block M", "metres between intersections, 100..1000 (default 170)"},
                {"--json", "the statistics as one line"}},
               "catf generate --seed 3 --out town3", false});
  t.push_back({"train", "train CATF, CATF_l or a baseline on recordings or the synthetic town",
               "catf train [data flags] [--kind catf] [--preset cpu] [--epochs 20] [--out model.catf] [options]",
               join({kData, kMap,
                     {{"--kind K", "catf|catf_l|tf|mtp|raster_cnn|trajectron (resnet50: the same as raster_cnn; default catf)"},
                      {"--preset P", "cpu|paper (default cpu)"},
                      {"--epochs N", "epochs (default 20)"},
                      {"--max-minutes M", "stop after the epoch that passes M minutes (default: no limit)"},
                      {"--out FILE", "the best model so far (default model.catf); FILE.resume and FILE.png beside it"},
                      {"--resume", "continue the run of --out from FILE.resume"},
                      {"--init MODEL", "start from MODEL's weights (fine-tuning)"},
                      {"--batch N", "batch size (default 64)"},
                      {"--lr X", "learning rate (default: the preset's, 1e-3 for cpu)"},
                      {"--warmup-epochs N", "linear warm-up (default 5)"},
                      {"--seed S", "initialisation, order, dropout (default 1)"},
                      {"--threads N", "libtorch threads (default: every core with OMP_WAIT_POLICY=PASSIVE, else 1)"},
                      {"--replicas R", "data-parallel copies, one per thread (default 0: one per thread)"},
                      {"--max-steps N", "stop after N optimiser steps (default 0: no limit); the cut epoch counts"},
                      {"--world-size N", "distributed: the number of ranks (default $WORLD_SIZE, else 1)"},
                      {"--rank R", "distributed: this process's rank, 0..N-1 (default $RANK, else 0)"},
                      {"--master HOST:PORT", "distributed: rank 0's rendezvous (default $MASTER_ADDR:$MASTER_PORT, else 127.0.0.1:29500)"},
                      {"--dist-timeout S", "distributed: fail after S seconds without a peer (default 300)"},
                      {"--bucket-mb X", "distributed: all-reduce gradients in buckets of X MiB during the backward pass (default 0: in one after it)"},
                      {"--max-samples N", "train on at most N samples, evenly strided (default: all)"},
                      {"--val-limit N", "validate on at most N samples (default: all)"},
                      {"--history S", "seconds of history the model reads (default 1)"},
                      {"--future S", "seconds of future it predicts (default 5)"},
                      {"--dropout P", "dropout (default 0.1)"},
                      {"--decoder queries|autoregressive", "the decoder (cpu preset: queries; paper: autoregressive)"},
                      {"--backbone B", "conv_tiny|mnv3_tiny|mnv3_small; raster_cnn: resnet_tiny|resnet18|resnet50 (cpu preset: conv_tiny, resnet_tiny)"},
                      {"--offroad-loss, --no-offroad-loss", "the off-road term L_o (default: on for catf and catf_l)"},
                      {"--offroad-margin M", "L_o's hinge margin in metres (default 0.25)"},
                      {"--decoder-passes N", "autoregressive decoder: passes of scheduled sampling"},
                      {"--decoder-chunk C", "autoregressive decoder: steps per token"},
                      {"--activation A", "sigmoid|relu|gelu, the feed-forward's (default sigmoid)"},
                      {"--set KEY=VALUE", "any configuration field, e.g. decoder_modes=12 (repeatable; docs/design.md)"},
                      {"--curves PNG", "the training curves (default OUT.png)"},
                      {"--json", "a summary line at the end"},
                      {"--quiet", "no progress"}}}),
               "catf train --data data/manifests/DR_USA_Intersection_GL.txt --epochs 10 --out gl.catf", true});
  t.push_back({"predict", "K hypotheses with confidences for every agent at a frame",
               "catf predict --map FILE --tracks PATH --out PRED.csv [--model catf_cpu] [--frame F] [--filter] [options]",
               join({kMap,
                     {{"--tracks PATH", "the recording"},
                      {"--out FILE", "the long prediction CSV (map frame)"},
                      {"--model M", "a model file, a bundled model's name (default catf_cpu) or cv"},
                      {"--frame F", "the file's frame number (default: the busiest frame of each recording)"},
                      {"--scene ID", "only this scene of the file"},
                      {"--tracks-format F", "as for dataset stats"},
                      {"--filter", "reweight the hypotheses by feasibility before writing"}},
                     kFilter,
                     {{"--future S", "write only the first S seconds of the model's horizon"},
                      {"--history S", "refused unless it is the model's history (a check for scripts)"},
                      {"--batch N", "agents per network batch (default 256)"},
                      {"--threads N", "libtorch threads"},
                      {"--json", "one line: agents, hypotheses, off-road rates before and after the filter, ..."}}}),
               "catf predict --map map.osm --tracks tracks.csv --frame 100 --out pred.csv --filter", true});
  t.push_back({"eval", "the paper's metrics of a model over a split",
               "catf eval [data flags] [--model catf_cpu] [--split test] [--filter] [--json]",
               join({kData, kMap,
                     {{"--model M", "a model file, a bundled model's name (default catf_cpu) or cv"},
                      {"--split S", "test|val|train|all (default test)"},
                      {"--max-samples N", "at most N samples, evenly strided"},
                      {"--future S", "the metrics over the first S seconds of the horizon (default: all of it)"},
                      {"--history S", "refused unless it is the model's history (a check for scripts)"},
                      {"--filter", "apply the feasibility filter before the metrics"}},
                     kFilter,
                     {{"--unmapped count|exclude", "waypoints outside the map's extent in r_o (default count)"},
                      {"--pred-out FILE", "every sample's predictions (long CSV)"},
                      {"--truth-out FILE", "every sample's truth (scene_id,agent_id,step,x,y,avail)"},
                      {"--threads N", "libtorch threads"},
                      {"--json", "one line: samples, minADE_1/3/6, minFDE_1/3/6, offroad_rate_1/3/6, nll, parked_stay_rate, parked_drift_m, moving_minADE_1, confidence_ece, ..."}}}),
               "catf eval --data data/manifests/DR_USA_Intersection_EP1.txt --split all --json", true});
  t.push_back({"calibrate", "choose a model's K outputs by coverage, with the stay probabilities of stopped agents and the confidences measured",
               "catf calibrate [data flags] [--model catf_cpu] [--split val] [--set KEY=VALUE]... --out FILE [--json]",
               join({kData, kMap,
                     {{"--model M", "a model file or a bundled model's name (default catf_cpu); queries decoder"},
                      {"--split S", "test|val|train|all: samples the model was not trained on (default val)"},
                      {"--max-samples N", "at most N samples, evenly strided"},
                      {"--out FILE", "the calibrated model (the weights unchanged)"},
                      {"--set KEY=VALUE", "repeatable: merge_radius, coverage_cap_moving, coverage_temperature or stationary_speed first; stay=0|1, confidences=rank|calibrated, jitter=M"},
                      {"--threads N", "libtorch threads"},
                      {"--json", "one line: model, out, samples, split, rank_confidences, stay_probabilities, confidences, top_confidences"}}}),
               "catf calibrate --data data/manifests/DR_USA_Intersection_GL.txt --split val --out gl.catf", true});
  t.push_back({"ensemble", "join separately trained models of one configuration into one ensemble model",
               "catf ensemble MODEL MODEL... --out FILE [--json] | catf ensemble ENSEMBLE --member K --out FILE",
               {{"MODEL", "2..16 model files or bundled models' names: one configuration, queries decoder"},
                {"--member K", "instead: member K (0-based) of one ensemble, alone (then catf calibrate)"},
                {"--out FILE", "the ensemble: the members' hypotheses pooled, K chosen by coverage (then catf calibrate)"},
                {"--json", "one line: out, members, parameters, kind"}},
               "catf ensemble seed1.catf seed2.catf seed3.catf --out ens.catf", true});
  t.push_back({"model-info", "a model file's kind, preset, parameters, weights' L2 norm and checksum",
               "catf model-info MODEL [--json]",
               {{"MODEL", "a model file or a bundled model's name"},
                {"--json", "one line: model, kind, preset, parameters, param_l2, checksum, config"}},
               "catf model-info catf_cpu --json", true});
  t.push_back({"demo", "the default model on a synthetic town, filtered, beside constant velocity",
               "catf demo [--model catf_cpu] [--out catf_demo] [--town-seed 101] [--pngs 4]   |   catf demo --map FILE",
               {{"--model M", "a model file, a bundled model's name (default catf_cpu) or cv"},
                {"--out DIR", "where the PNGs go (default catf_demo)"},
                {"--town-seed S", "the town (default 101, one no model trained on)"},
                {"--frame F", "the moment (default: a third of the way in, away from the town's start)"},
                {"--pngs N", "pictures of N agents (default 4)"},
                {"--size N", "their size in pixels (default 800: a view of 100 m)"},
                {"--threads N", "libtorch threads"},
                {"--map FILE", "the map-only demo instead: the drivable area as text and queries along a drive"}},
               "catf demo", true});
  return t;
}

}  // namespace

const std::vector<CommandHelp>& command_help() {
  static const std::vector<CommandHelp> table = make_table();
  return table;
}

const CommandHelp* find_help(const std::string& name) {
  for (const CommandHelp& h : command_help())
    if (name == h.name) return &h;
  return nullptr;
}

std::string format_help(const CommandHelp& h) {
  std::string out = std::string("catf ") + h.name + ": " + h.summary + "\n\nusage: " + h.usage + "\n\n";
  std::size_t width = 0;
  for (const FlagHelp& f : h.flags) width = std::max(width, std::string(f.flag).size());
  width = std::min<std::size_t>(width, 34);
  for (const FlagHelp& f : h.flags) {
    std::string flag = f.flag;
    out += "  " + flag;
    if (flag.size() > width) out += "\n  " + std::string(width, ' ');
    else out += std::string(width - flag.size(), ' ');
    out += "  " + std::string(f.meaning) + "\n";
  }
  return out + "\nexample:\n  " + h.example + "\n\nEvery flag in detail: docs/cli.md\n";
}

std::string format_overview() {
  std::string out = "usage: catf COMMAND [FLAGS]     (catf help COMMAND, or catf COMMAND --help, for its flags)\n\n";
  for (const CommandHelp& h : command_help()) {
    std::string name = h.name;
    out += "  " + name + std::string(name.size() < 14 ? 14 - name.size() : 1, ' ') + h.summary + "\n";
  }
  return out + "\nMaps: Lanelet2 OSM, Argoverse 2 JSON, CommonRoad XML, GeoJSON or a saved index; gzip works for every\n"
               "text input. Every command and flag: docs/cli.md. catf --version prints the version.\n";
}

bool wants_help(const std::vector<std::string>& args) {
  return std::any_of(args.begin(), args.end(), [](const std::string& a) { return a == "--help" || a == "-h"; });
}

}  // namespace catf::cli
