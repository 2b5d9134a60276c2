// catf eval: the paper's metrics (Table 1) over every sample of a split, for a trained model or
// the constant-velocity baseline, with or without the feasibility filter.

#include <cstdio>

#include "benchmark_cases.h"
#include "catf/predictor/evaluate.h"
#include "catf/predictor/predictor.h"
#include "cmd_feasibility_common.h"
#include "commands.h"
#include "data_flags.h"
#include "map_source.h"

namespace catf::cli {

int cmd_eval(const std::vector<std::string>& argv) {
  std::set<std::string> valued = kMapFlags;
  valued.insert(kDataFlags.begin(), kDataFlags.end());
  for (const char* f : {"--model", "--split", "--max-samples", "--threads", "--unmapped", "--pred-out", "--truth-out",
                        "--history", "--future", "--confidence-adapt"})
    valued.insert(f);
  valued.insert(kFilterFlags.begin(), kFilterFlags.end());
  std::set<std::string> switches = kMapSwitches;
  switches.insert(kDataSwitches.begin(), kDataSwitches.end());
  for (const char* f : {"--filter", "--hard", "--json", "--gaps"}) switches.insert(f);
  const Args args(argv, valued, switches, kRecordingFlags);
  const dataset::Split split = split_flag(args, "test");
  const long max_samples = args.integer("--max-samples", 0);
  if (max_samples < 0) throw UsageError("--max-samples must be >= 0");
  const feasibility::FilterOptions filter = filter_options_flag(args, "--filter");
  // --confidence-adapt P: the online recalibration's prior (0 off) instead of the model's.
  const double adapt = args.number("--confidence-adapt", 0.0);
  if (!(adapt >= 0.0)) throw UsageError("--confidence-adapt must be >= 0");

  predictor::tune_allocator();
  set_threads_flag(args);
  const predictor::Predictor model = load_model_flag(args);
  // --future: the first S seconds of the model's horizon; --history: what the model reads.
  predictor::FeatureSpec spec = predictor::FeatureSpec::of(model.config(), true);
  spec.future = seconds_flag(args, "--future", spec.future, model.config().dt);
  if (spec.future > model.config().future)
    throw UsageError("--future " + args.get("--future") + ": the model predicts " +
                     json::number(model.config().future * model.config().dt) + " s");
  if (seconds_flag(args, "--history", spec.history, model.config().dt) != spec.history)
    throw UsageError("--history " + args.get("--history") + ": the model reads " +
                     json::number(spec.history * model.config().dt) + " s of history");
  // --gaps: samples whose history or future has missing frames count too (onboard perception's
  // tracks): t present, at least half of the future; metrics over the steps there are.
  if (args.has("--gaps")) spec.partial_history = spec.partial_future = true;
  const std::unique_ptr<predictor::SampleSource> data = load_data(args, spec);
  const predictor::Features features = data->features(split, static_cast<std::size_t>(max_samples));
  if (features.count == 0) data->no_samples(args.get("--split", "test"));
  predictor::EvaluateOptions options;
  options.checks.unmapped = unmapped_flag(args);
  if (args.has("--filter")) options.filter = &filter;
  options.source = data.get();  // the stationary agents as obstacles, from the recordings
  options.confidence_adapt = args.has("--confidence-adapt") ? adapt : model.config().confidence_adapt;
  const predictor::Evaluation e = predictor::evaluate(model, features, data->indexes(), options);
  const predictor::Metrics& m = e.metrics;

  const std::string warning = feasibility::plausibility_warning(m.plausible, "the samples of " + data->description(),
                                                                "their maps", "positions at t");
  if (!warning.empty()) std::fprintf(stderr, "%s\n", warning.c_str());
  // The samples' predictions and truth, for other tools (catf metrics reads them back).
  if (args.has("--pred-out")) feasibility::write_predictions(e.predictions, args.get("--pred-out"));
  if (args.has("--truth-out")) feasibility::write_ground_truth(e.truth, args.get("--truth-out"));
  const std::string model_name = args.get("--model", "default");
  if (args.has("--json")) {
    json::Writer out;
    out.begin_object();
    m.report_json(out);
    benchmark_json(out, *data, features, e.predictions);
    out.field("model", model_name).field("split", args.get("--split", "test")).field("filter", args.has("--filter"));
    out.field("confidence_adapt", options.confidence_adapt);
    print_json(out.field_fixed("predict_s", e.predict_s, 3).end_object());
    return 0;
  }
  std::printf("%zu samples of the %s split (%s), model %s%s\n", m.samples, args.get("--split", "test").c_str(),
              data->description().c_str(), model_name.c_str(), args.has("--filter") ? ", filtered" : "");
  std::printf("   K   minADE_K   minFDE_K   r_o,K\n");
  const feasibility::Evaluation& after = m.evaluation;
  for (const feasibility::MetricsAtK& k : after.at_k)
    std::printf("  %2zu   %8.3f   %8.3f   %.4f\n", k.displacement.k, k.displacement.min_ade, k.displacement.min_fde,
                k.offroad.rate);
  std::printf("  NLL %.3f\n", after.neg_multi_log_likelihood);
  const bool exclude = options.checks.unmapped == feasibility::Unmapped::Exclude;
  if (!after.at_k.empty() && after.at_k.back().offroad.outside_waypoints)
    std::printf("  %.2f %% of the waypoints lie outside the map's extent (%s; --unmapped %s)\n",
                100.0 * after.at_k.back().offroad.outside_map_rate, exclude ? "left out of r_o" : "counted as off-road",
                exclude ? "exclude" : "count");
  return 0;
}

}  // namespace catf::cli

