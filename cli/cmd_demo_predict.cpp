// catf demo: the main job on bundled data. On a synthetic town generated from a fixed seed (one
// the default model never saw), the default model predicts every agent at one moment; the
// feasibility filter reweights the hypotheses; the metrics and the off-road rate are printed
// before and after, beside the constant-velocity baseline; PNGs show a few agents' predictions
// over the map.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>

#include "catf/dataset/raster.h"
#include "catf/dataset/town.h"
#include "catf/common/file_io.h"
#include "catf/feasibility/feasibility.h"
#include "catf/feasibility/filter.h"
#include "catf/feasibility/metrics.h"
#include "catf/predictor/features.h"
#include "catf/predictor/predictor.h"
#include "cmd_feasibility_common.h"
#include "commands.h"
#include "data_flags.h"
#include "map_source.h"
#include "view_page.h"

namespace catf::cli {

int map_demo(const std::vector<std::string>& argv);

namespace {

void print_row(const char* name, const feasibility::Evaluation& e) {
  std::printf("  %-26s", name);
  for (const feasibility::MetricsAtK& m : e.at_k) std::printf(" %7.3f", m.displacement.min_ade);
  for (const feasibility::MetricsAtK& m : e.at_k) std::printf(" %7.3f", m.displacement.min_fde);
  for (const feasibility::MetricsAtK& m : e.at_k) std::printf(" %7.4f", m.offroad.rate);
  std::printf(" %8.2f\n", e.neg_multi_log_likelihood);
}

}  // namespace

int cmd_demo(const std::vector<std::string>& argv) {
  for (const std::string& a : argv)
    if (a == "--map") return map_demo(argv);
  const Args args(argv, {"--model", "--out", "--town-seed", "--frame", "--pngs", "--threads", "--size"}, {});
  const auto start = std::chrono::steady_clock::now();
  predictor::tune_allocator();
  set_threads_flag(args);
  const predictor::Predictor model = load_model_flag(args);
  const predictor::Predictor cv = predictor::Predictor::constant_velocity(model.config().history, model.config().future);
  const std::string out_dir = args.get("--out", "catf_demo");
  const long pngs = args.integer("--pngs", 4);
  if (pngs < 0 || pngs > 100) throw UsageError("--pngs must be 0..100");
  const long size = args.integer("--size", 800);
  if (size < 64 || size > 4096) throw UsageError("--size must be 64..4096 pixels");
  const long seed = args.integer("--town-seed", 101);
  if (seed < 0) throw UsageError("--town-seed must be >= 0");

  // The town: small and short, deterministic from the seed.
  dataset::TownOptions town_options;
  town_options.seed = static_cast<std::uint64_t>(seed);
  town_options.columns = town_options.rows = 3;
  town_options.duration_s = 40.0;
  town_options.vehicles = 60;
  const dataset::Town town = dataset::generate_town(town_options);
  const map::GridIndex index = map::GridIndex::build(town.map);
  const std::vector<dataset::Recording> recordings = {town.tracks};
  const std::int64_t frame = args.integer("--frame", recordings[0].frame_count / 3);
  if (frame < model.config().history || frame >= recordings[0].frame_count)
    throw UsageError("--frame must be in " + std::to_string(model.config().history) + ".." +
                     std::to_string(recordings[0].frame_count - 1));
  std::printf("town seed %llu: %zu polygons, %.1f lane-km, %zu vehicles over %.0f s; model %s (%s, %zu parameters)\n",
              static_cast<unsigned long long>(town_options.seed), town.map.polygons.size(), town.stats.lane_km,
              town.stats.vehicles, town_options.duration_s, args.get("--model", predictor::kDefaultModel).c_str(),
              predictor::kind_name(model.config().kind), model.parameters());

  // Every agent at the frame with a full history; their futures (where recorded) are the truth.
  const predictor::FeatureSpec spec = predictor::FeatureSpec::of(model.config(), true);
  const std::vector<dataset::SampleRef> refs = predictor::agents_at_frame(recordings[0], 0, frame, spec);
  if (refs.empty()) throw UsageError("no agent has a full history at frame " + std::to_string(frame));
  const predictor::MapContext context(&town.map, index, spec);
  predictor::Features features{spec};
  predictor::append_features(features, recordings, refs, context, 0);
  const feasibility::GroundTruth truth = predictor::to_ground_truth(features);

  const feasibility::Predictions raw = predictor::to_predictions(model.predict(features));
  const feasibility::Predictions baseline = predictor::to_predictions(cv.predict(features));
  const std::vector<std::uint8_t> flags = feasibility::check_waypoints(index, raw);
  feasibility::FilterReport report;
  feasibility::FilterContext filter_context;  // as catf predict --filter: the tracks at t, parked cars as obstacles
  filter_context.maps = {&index};
  predictor::AgentsAndObstacles at_t = predictor::agents_with_obstacles(features, recordings, &index);
  filter_context.agents = std::move(at_t.agents);
  filter_context.scenes = std::move(at_t.scenes);
  const feasibility::Predictions filtered = feasibility::filter_with_checks(raw, flags, filter_context, {}, &report);
  const feasibility::Evaluation e_cv = feasibility::evaluate(index, baseline, truth, {1, 3, 6});
  const feasibility::Evaluation e_raw = feasibility::evaluate(index, raw, truth, {1, 3, 6});
  const feasibility::Evaluation e_filtered = feasibility::evaluate(index, filtered, truth, {1, 3, 6});

  std::printf("\n%zu agents at frame %lld (t = %.1f s), %zu-step (%.0f s) futures:\n\n", features.count,
              static_cast<long long>(frame), frame * recordings[0].dt, static_cast<std::size_t>(spec.future),
              spec.future * recordings[0].dt);
  std::printf("  %-26s %7s %7s %7s %7s %7s %7s %7s %7s %7s %8s\n", "", "ADE_1", "ADE_3", "ADE_6", "FDE_1", "FDE_3",
              "FDE_6", "r_o,1", "r_o,3", "r_o,6", "NLL");
  print_row("constant velocity", e_cv);
  print_row("model", e_raw);
  print_row("model + feasibility filter", e_filtered);
  std::printf("\noff-road rate r_o,3: %.4f before the filter, %.4f after; %zu of %zu hypotheses were infeasible (off the road, or hitting a standing car), "
              "%zu agents changed their most likely hypothesis\n",
              e_raw.at_k[1].offroad.rate, e_filtered.at_k[1].offroad.rate, report.infeasible_hypotheses,
              report.hypotheses_in, report.agents_reordered);

  // PNGs of the agents that moved the most: hypotheses (filtered) over the map, truth as dots.
  std::filesystem::create_directories(out_dir);
  std::vector<std::size_t> order(features.count);
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  auto travel = [&](std::size_t i) {
    const float* f = features.future_of(i);
    return std::hypot(f[2 * (spec.future - 1)], f[2 * (spec.future - 1) + 1]);
  };
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return travel(a) > travel(b); });
  dataset::RasterOptions view;
  view.width = view.height = static_cast<int>(size);
  view.resolution = 100.0 / static_cast<double>(size);  // a view of 100 m
  view.agent_x = 0.3;
  dataset::MapLayerOptions layer_options;
  layer_options.resolution = view.resolution;
  const dataset::Rasterizer rasterizer(dataset::MapLayer::build(&town.map, index, layer_options), view);
  const std::vector<std::size_t> matched = feasibility::match_truth(filtered, truth);
  for (long n = 0; n < pngs && n < static_cast<long>(order.size()); ++n) {
    const std::size_t i = order[static_cast<std::size_t>(n)];
    const dataset::SampleRef& ref = refs[i];
    const dataset::Track& track = recordings[0].tracks[ref.track];
    dataset::Image image = rasterizer.render(recordings[0], ref.track, ref.frame);
    const feasibility::AgentPrediction& a = filtered.agents[i];
    std::vector<dataset::Hypothesis> hypotheses(a.hypotheses());
    for (std::size_t k = 0; k < hypotheses.size(); ++k) {
      hypotheses[k].confidence = a.confidences[k];
      const map::Point* xy = filtered.hypothesis(i, k);
      for (std::size_t t = 0; t < a.steps; ++t) hypotheses[k].xy.emplace_back(xy[t].x, xy[t].y);
    }
    std::vector<Eigen::Vector2d> future;
    const feasibility::AgentTruth& t = truth.agents[matched[i]];
    for (std::size_t s = 0; s < t.steps; ++s)
      if (truth.avail[t.offset + s]) future.emplace_back(truth.waypoints[t.offset + s].x, truth.waypoints[t.offset + s].y);
    dataset::draw_hypotheses(image, rasterizer.world_to_pixel(*track.at(ref.frame)), hypotheses, future);
    dataset::draw_text(image, 8, 8 + view.height / 40, "agent " + track.id + "  t = " + std::to_string(frame / 10) + " s  (filtered)",
                       dataset::Rgb{255, 255, 255}, std::clamp(view.width / 900.0, 0.3, 0.8));
    const std::string path = out_dir + "/agent_" + track.id + ".png";
    dataset::write_png(path, image);
    std::printf("wrote %s\n", path.c_str());
  }
  // The same scene as one page to open in a browser (catf view): every agent, the slider at t.
  ViewInputs page;
  page.index = &index, page.map = &town.map, page.recording = &recordings[0];
  page.predictions = &filtered, page.truth = &truth, page.frame = frame;
  catf::write_file_atomically(out_dir + "/view.html", view_page(page).html);
  std::printf("wrote %s/view.html (open it in a browser)\n", out_dir.c_str());
  std::printf("done in %.1f s\n", std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  return 0;
}

}  // namespace catf::cli

