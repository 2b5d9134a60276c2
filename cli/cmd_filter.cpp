// catf filter: reweights each agent's hypotheses by feasibility and writes the format it read.

#include <cstdio>

#include "catf/feasibility/filter.h"
#include "catf/feasibility/metrics.h"
#include "cmd_feasibility_common.h"
#include "commands.h"
#include "map_source.h"
#include "tracks_flag.h"

namespace catf::cli {

int cmd_filter(const std::vector<std::string>& argv) {
  std::set<std::string> valued = kMapFlags;
  valued.insert(kPredFlags.begin(), kPredFlags.end());
  valued.insert(kCheckFlags.begin(), kCheckFlags.end());
  valued.insert({"--out", "--tracks", "--tracks-format", "--frame"});
  valued.insert(kFilterFlags.begin(), kFilterFlags.end());
  std::set<std::string> switches = kMapSwitches;
  switches.insert(kPredSwitches.begin(), kPredSwitches.end());
  switches.insert({"--hard", "--json"});
  const Args args(argv, valued, switches);
  args.require("--map");
  const std::string out = args.require("--out");
  const feasibility::FilterOptions options = filter_options_flag(args);
  const feasibility::Predictions predictions = read_predictions_flag(args);
  const Checks checks = check_options(args);
  const OpenedMap opened = open_map(args);

  const std::vector<std::uint8_t> flags = feasibility::check_waypoints(opened.index, predictions, checks.options);
  feasibility::FilterReport report;
  const feasibility::Plausibility plausible = check_plausible(args, opened.index, feasibility::positions_at_t(predictions),
                                                              args.get("--pred"), "predicted positions at t");
  // With --tracks: each agent's own place, kinematics and the stationary agents (catf feasibility's inputs).
  dataset::FeasibilityInputs in = tracks_inputs(args, predictions, opened.index);
  feasibility::FilterContext context;
  context.maps = {&opened.index};
  if (args.has("--tracks")) context.agents = std::move(in.agents), context.scenes = std::move(in.scenes);
  context.checks.road = checks.options;
  const feasibility::Predictions filtered = feasibility::filter_with_checks(predictions, flags, context, options, &report);
  feasibility::write_predictions(filtered, out);
  // r_o,1 and r_o,3: the filter's work shows in the first hypothesis first (reordering leaves
  // r_o,3 as it was when the infeasible hypothesis stays among the three).
  const double before = feasibility::offroad_rate(predictions, flags, 3).rate;
  const double after = feasibility::offroad_rate(opened.index, filtered, 3, checks.options).rate;
  const double before1 = feasibility::offroad_rate(predictions, flags, 1).rate;
  const double after1 = feasibility::offroad_rate(opened.index, filtered, 1, checks.options).rate;

  if (args.has("--json")) {
    json::Writer line;
    line.begin_object().field("out", out).field("format", feasibility::format_name(filtered.format));
    line.field("agents", report.agents).field("hypotheses_in", report.hypotheses_in);
    line.field("hypotheses_out", report.hypotheses_out).field("infeasible_hypotheses", report.infeasible_hypotheses);
    line.field("agents_all_infeasible", report.agents_all_infeasible).field("agents_reordered", report.agents_reordered);
    line.field("offroad_rate_1_before", before1).field("offroad_rate_1_after", after1);
    line.field("offroad_rate_3_before", before).field("offroad_rate_3_after", after).field("lambda", options.lambda);
    line.field("hard", options.hard).field("keep", options.keep);
    feasibility::plausibility_json(line, plausible);
    print_json(line.end_object());
    return 0;
  }
  std::fprintf(stderr,
               "wrote %s (%s): %zu agents, %zu -> %zu hypotheses (%zu with an infeasible waypoint), "
               "%zu agent(s) reordered; r_o,1 %.6f -> %.6f, r_o,3 %.6f -> %.6f\n",
               out.c_str(), feasibility::format_name(filtered.format), report.agents, report.hypotheses_in,
               report.hypotheses_out, report.infeasible_hypotheses, report.agents_reordered, before1, after1, before, after);
  return 0;
}

}  // namespace catf::cli

