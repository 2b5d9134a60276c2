// catf predict: every agent with enough history at one frame -> K hypotheses with confidences,
// written as the long prediction CSV (map frame); --filter reweights them by feasibility.

#include <algorithm>
#include <chrono>
#include <cstdio>

#include "catf/dataset/readers.h"
#include "catf/feasibility/feasibility.h"
#include "catf/feasibility/filter.h"
#include "catf/feasibility/metrics.h"
#include "catf/predictor/predictor.h"
#include "cmd_feasibility_common.h"
#include "commands.h"
#include "data_flags.h"
#include "tracks_flag.h"
#include "map_source.h"

namespace catf::cli {

int cmd_predict(const std::vector<std::string>& argv) {
  std::set<std::string> valued = kMapFlags;
  for (const char* f : {"--model", "--tracks", "--tracks-format", "--frame", "--out", "--scene", "--threads", "--batch",
                        "--history", "--future"})
    valued.insert(f);
  valued.insert(kFilterFlags.begin(), kFilterFlags.end());
  std::set<std::string> switches = kMapSwitches;
  for (const char* f : {"--filter", "--hard", "--json"}) switches.insert(f);
  const Args args(argv, valued, switches);
  const std::string model_path = args.get("--model", predictor::kDefaultModel);
  args.require("--map");
  const std::string tracks_path = args.require("--tracks");
  const std::string out_path = args.require("--out");
  const feasibility::FilterOptions filter = filter_options_flag(args, "--filter");
  // --format long|interpret: the output's (catf's long CSV or an INTERACTION benchmark submission);
  // any other value is the map's format, as in every command.
  const std::string format = args.has("--format") && is_output_format(args.get("--format")) ? args.get("--format") : "long";
  const long batch = args.integer("--batch", 256);
  if (batch < 1) throw UsageError("--batch must be positive");

  predictor::tune_allocator();
  set_threads_flag(args);
  const auto t0 = std::chrono::steady_clock::now();
  const predictor::Predictor model = load_model_flag(args);
  const OpenedMap opened = open_map(args);
  feasibility::Plausibility plausible;
  const std::vector<dataset::Recording> recordings = read_tracks_flag(args, &opened.index, &plausible);
  const predictor::FeatureSpec spec = model.feature_spec();
  if (seconds_flag(args, "--history", spec.history, model.config().dt) != spec.history)
    throw UsageError("--history " + args.get("--history") + ": the model reads " +
                     json::number(spec.history * model.config().dt) + " s of history");
  const predictor::MapContext context(opened.map ? &*opened.map : nullptr, opened.index, spec);

  predictor::Features features{spec};
  std::size_t scenes = 0;
  std::vector<std::int64_t> frames;
  for (std::size_t r = 0; r < recordings.size(); ++r) {
    const dataset::Recording& rec = recordings[r];
    if (args.has("--scene") && rec.scene_id != args.get("--scene")) continue;
    ++scenes;
    std::int64_t local;
    if (args.has("--frame")) {
      local = args.integer("--frame", 0) - rec.first_frame_id;
      if ((local < 0 || local >= rec.frame_count) && !args.has("--scene") && recordings.size() == 1)
        throw UsageError("--frame " + args.get("--frame") + " is outside " + tracks_path + ", whose frames run " +
                         std::to_string(rec.first_frame_id) + ".." + std::to_string(rec.first_frame_id + rec.frame_count - 1));
    } else {
      local = predictor::busiest_frame(rec, spec);
      if (local < 0) continue;
    }
    const std::vector<dataset::SampleRef> refs = predictor::agents_at_frame(rec, static_cast<std::uint32_t>(r), local, spec);
    if (refs.empty()) continue;
    frames.push_back(rec.first_frame_id + local);
    predictor::append_features(features, recordings, refs, context, 0);
  }
  if (args.has("--scene") && scenes == 0) throw UsageError("no scene '" + args.get("--scene") + "' in " + tracks_path);
  const double prep_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (features.count == 0)
    throw predictor::PredictorError(tracks_path + ": no agent has " + std::to_string(spec.history) +
                                    " frames of history at " + (args.has("--frame") ? "frame " + args.get("--frame") : "any frame"));

  const auto t1 = std::chrono::steady_clock::now();
  const std::vector<predictor::AgentForecast> forecasts = model.predict(features, static_cast<std::size_t>(batch));
  const double predict_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t1).count();
  // --future S: the first S seconds of the model's horizon.
  const int steps = seconds_flag(args, "--future", model.config().future, model.config().dt);
  if (steps > model.config().future)
    throw UsageError("--future " + args.get("--future") + ": the model predicts " +
                     json::number(model.config().future * model.config().dt) + " s");
  feasibility::Predictions predictions = feasibility::first_steps(predictor::to_predictions(forecasts), steps);
  const std::size_t K = static_cast<std::size_t>(model.config().hypotheses());
  // r_o,1 and r_o,3 (eq. 12): the filter reorders hypotheses, so the most confident ones are what it changes.
  const std::size_t k3 = std::min<std::size_t>(3, K);
  const double before1 = feasibility::offroad_rate(opened.index, predictions, 1).rate;
  const double before3 = feasibility::offroad_rate(opened.index, predictions, k3).rate;
  // Every hypothesis' waypoints: how many leave the map's extent (a small map's off-road rate
  // counts those as off-road).
  const feasibility::OffroadRate all = feasibility::offroad_rate(opened.index, predictions, K);
  double after1 = before1, after3 = before3;
  feasibility::FilterReport report;
  if (args.has("--filter")) {
    const std::vector<std::uint8_t> flags = feasibility::check_waypoints(opened.index, predictions);
    feasibility::FilterContext context;  // the tracks at t, the agents standing still as obstacles
    context.maps = {&opened.index};
    predictor::AgentsAndObstacles at_t = predictor::agents_with_obstacles(features, recordings, &opened.index);
    context.agents = std::move(at_t.agents);
    context.scenes = std::move(at_t.scenes);
    predictions = feasibility::filter_with_checks(predictions, flags, context, filter, &report);
    after1 = feasibility::offroad_rate(opened.index, predictions, 1).rate;
    after3 = feasibility::offroad_rate(opened.index, predictions, k3).rate;
  }
  // interpret: the benchmark's submission CSV; its agents must be of case files.
  if (format == "interpret") predictions.format = feasibility::PredictionFormat::Interpret;
  feasibility::write_predictions(predictions, out_path);

  if (args.has("--json")) {
    json::Writer out;
    out.begin_object().field("model", model_path).field("kind", predictor::kind_name(model.config().kind));
    out.field("agents", forecasts.size()).field("hypotheses", K).field("steps", steps).key("frames").begin_array();
    for (std::int64_t frame : frames) out.value(frame);  // every one (the text line names eight)
    out.end_array().field("offroad_rate_1", before1).field("offroad_rate_3", before3).field("filtered", args.has("--filter"));
    out.field("offroad_rate_1_filtered", after1).field("offroad_rate_3_filtered", after3);
    out.field("outside_map_waypoints", all.outside_waypoints).field("outside_map_rate", all.outside_map_rate);
    out.field_fixed("prepare_ms", prep_ms, 3).field_fixed("predict_ms", predict_ms, 3);
    out.field_fixed("agents_per_s", forecasts.size() / std::max(1e-9, predict_ms / 1000.0), 1).field("out", out_path);
    feasibility::plausibility_json(out, plausible);
    print_json(out.end_object());
  } else {
    std::string frame_list;
    for (std::size_t i = 0; i < frames.size() && i < 8; ++i) frame_list += (i ? "," : "") + std::to_string(frames[i]);
    if (frames.size() > 8) frame_list += ",...";
    // One hypothesis (constant velocity, the raster CNN): r_o,1 once, and "hypothesis".
    std::fprintf(stderr, "predict: %s (%s), %zu agents at frame %s%s, %zu %s of %d steps, %.1f ms; off-road rate r_o,1 %.4f",
                 model_path.c_str(), predictor::kind_name(model.config().kind), forecasts.size(), frame_list.c_str(),
                 args.has("--frame") ? "" : " (the busiest with whole histories; --frame chooses)", K,
                 K == 1 ? "hypothesis" : "hypotheses", steps, predict_ms, before1);
    if (args.has("--filter")) std::fprintf(stderr, " -> %.4f filtered", after1);
    if (k3 > 1) {
      std::fprintf(stderr, ", r_o,%zu %.4f", k3, before3);
      if (args.has("--filter")) std::fprintf(stderr, " -> %.4f filtered", after3);
    }
    if (args.has("--filter"))
      std::fprintf(stderr, " (%zu of %zu hypotheses infeasible, %zu agents reordered)", report.infeasible_hypotheses,
                   report.hypotheses_in, report.agents_reordered);
    std::fprintf(stderr, "; %zu of %zu waypoints (%.1f %%) left the map's extent; wrote %s\n", all.outside_waypoints,
                 predictions.waypoints.size(), 100.0 * all.outside_map_rate, out_path.c_str());
  }
  return 0;
}

}  // namespace catf::cli

