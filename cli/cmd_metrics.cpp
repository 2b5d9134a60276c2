// catf metrics: r_o,K, minADE_K and minFDE_K for K = 1, 3, 6, and l5kit's neg_multi_log_likelihood.

#include <cstdio>
#include <optional>

#include "catf/feasibility/metrics.h"
#include "cmd_feasibility_common.h"
#include "commands.h"
#include "map_source.h"
#include "tracks_flag.h"

namespace catf::cli {
namespace {

// --steps asks for a horizon every prediction and every ground truth has: a longer one would mix
// horizons silently. The message names both files' shortest horizons.
void require_steps(const feasibility::Predictions& p, const feasibility::GroundTruth& truth, std::size_t steps) {
  const feasibility::AgentPrediction* short_pred = nullptr;
  const feasibility::AgentTruth* short_truth = nullptr;
  for (const feasibility::AgentPrediction& a : p.agents)
    if (!short_pred || a.steps < short_pred->steps) short_pred = &a;
  for (const feasibility::AgentTruth& a : truth.agents)
    if (!short_truth || a.steps < short_truth->steps) short_truth = &a;
  const bool pred_short = short_pred && short_pred->steps < steps, truth_short = short_truth && short_truth->steps < steps;
  if (!pred_short && !truth_short) return;
  const auto lengths = [](const std::string& file, const std::string& scene, const std::string& agent, std::size_t line,
                          std::size_t n) {
    return file + " has " + std::to_string(n) + " steps (agent " + agent + " of scene " + scene + ", line " +
           std::to_string(line) + ")";
  };
  throw UsageError("--steps " + std::to_string(steps) + " is longer than the files: " +
                   (short_pred ? lengths(p.source, short_pred->scene_id, short_pred->agent_id, short_pred->line, short_pred->steps)
                               : p.source + " has no agent") +
                   ", " +
                   (short_truth ? lengths(truth.source, short_truth->scene_id, short_truth->agent_id, short_truth->line,
                                          short_truth->steps)
                                : truth.source + " has no agent"));
}

}  // namespace

int cmd_metrics(const std::vector<std::string>& argv) {
  std::set<std::string> valued = kMapFlags;
  valued.insert(kPredFlags.begin(), kPredFlags.end());
  valued.insert(kCheckFlags.begin(), kCheckFlags.end());
  valued.insert({"--truth", "--steps", "--tracks", "--tracks-format", "--frame"});
  std::set<std::string> switches = kMapSwitches;
  switches.insert(kPredSwitches.begin(), kPredSwitches.end());
  switches.insert("--json");
  const Args args(argv, valued, switches);
  args.require("--map");
  const std::string truth_path = args.require("--truth");
  feasibility::Predictions predictions = read_predictions_flag(args);
  feasibility::GroundTruth truth = feasibility::read_ground_truth(truth_path);
  if (args.has("--steps")) {  // a shorter horizon: the first N steps of both
    const std::size_t steps = count_flag(args, "--steps", 0);
    require_steps(predictions, truth, steps);
    predictions = feasibility::first_steps(predictions, steps);
    truth = feasibility::first_steps(truth, steps);
  }
  const Checks checks = check_options(args);
  const OpenedMap opened = open_map(args);
  const feasibility::Plausibility plausible =
      check_plausible(args, opened.index, feasibility::truth_positions(truth), truth_path, "ground truth positions");
  const feasibility::Evaluation e = feasibility::evaluate(opened.index, predictions, truth, {1, 3, 6}, checks.options);

  if (args.has("--json")) {
    // The metrics under catf eval's names (feasibility::evaluation_json: minADE_K, minFDE_K,
    // offroad_rate_K, nll, ...), then the counts of this command.
    json::Writer out;
    out.begin_object().field("agents", e.agents).field("hypotheses", e.hypotheses);
    feasibility::evaluation_json(out, e, e.agents);
    for (const feasibility::MetricsAtK& m : e.at_k) {
      out.field("offroad_waypoints_" + std::to_string(m.offroad.k), m.offroad.offroad_waypoints);
      out.field("waypoints_" + std::to_string(m.offroad.k), m.offroad.waypoints);
    }
    // With --tracks, catf feasibility's kinematic and collision rates (each agent's state at t and
    // the parked cars from the tracks); null without: no state at t to check against.
    std::optional<feasibility::FeasibilityReport> report;
    if (args.has("--tracks")) {
      feasibility::FeasibilityOptions options;
      options.road = checks.options;
      report = feasibility_checks(args, predictions, opened.index, options);
    }
    const std::size_t ks[] = {1, 3, 6};  // feasibility_checks's
    for (std::size_t i = 0; i < 3; ++i) {
      const std::string k = std::to_string(ks[i]);
      if (report)
        out.field("kinematic_rate_" + k, report->rates[i].kinematic_rate).field("collision_rate_" + k, report->rates[i].collision_rate);
      else
        out.key("kinematic_rate_" + k).null().key("collision_rate_" + k).null();
    }
    out.field("avail", truth.has_avail).field("map", args.get("--map")).field("pred", args.get("--pred"));
    out.field("truth", truth_path);
    feasibility::plausibility_json(out, plausible);
    print_json(out.end_object());
    return 0;
  }
  std::printf("%zu agents, %zu hypotheses\n", e.agents, e.hypotheses);
  std::printf("K   r_o,K      minADE_K   minFDE_K\n");
  for (const feasibility::MetricsAtK& m : e.at_k)
    std::printf("%-3zu %-10.6f %-10.4f %-10.4f\n", m.offroad.k, m.offroad.rate, m.displacement.min_ade,
                m.displacement.min_fde);
  std::printf("neg_multi_log_likelihood %.4f\n", e.neg_multi_log_likelihood);
  return 0;
}

}  // namespace catf::cli

