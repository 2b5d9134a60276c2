// catf offroad-rate: r_o,K (Li & Yu eq. 12) of anyone's predictions on a map.

#include <algorithm>
#include <chrono>
#include <cstdio>

#include "catf/common/file_io.h"
#include "catf/feasibility/metrics.h"
#include "cmd_feasibility_common.h"
#include "commands.h"
#include "map_source.h"

namespace catf::cli {

namespace {

void write_per_agent(const std::string& path, const feasibility::Predictions& p, const feasibility::OffroadRate& r) {
  std::string out = "scene_id,agent_id,hypotheses,waypoints,offroad_waypoints,offroad_rate\n";
  for (std::size_t a = 0; a < p.agents.size(); ++a) {
    const feasibility::AgentOffroad& pa = r.per_agent[a];
    // Ids are written as CSV fields (quoted when they need it).
    for (const std::string* id : {&p.agents[a].scene_id, &p.agents[a].agent_id}) {
      const bool quote = id->find_first_of(",\"\n") != std::string::npos;
      if (!quote) {
        out += *id;
      } else {
        out += '"';
        for (char c : *id) out += c == '"' ? std::string("\"\"") : std::string(1, c);
        out += '"';
      }
      out += ',';
    }
    out += std::to_string(pa.hypotheses) + ',' + std::to_string(pa.waypoints) + ',' + std::to_string(pa.offroad) + ',' +
           json::number(pa.waypoints ? static_cast<double>(pa.offroad) / static_cast<double>(pa.waypoints) : 0.0) + '\n';
  }
  catf::write_file_atomically(path, out);
}

void write_per_step(const std::string& path, const feasibility::OffroadRate& r) {
  std::string out = "step,waypoints,offroad_waypoints,offroad_rate\n";
  for (std::size_t t = 0; t < r.step_waypoints.size(); ++t)
    out += std::to_string(t + 1) + ',' + std::to_string(r.step_waypoints[t]) + ',' + std::to_string(r.step_offroad[t]) +
           ',' +
           json::number(r.step_waypoints[t] ? static_cast<double>(r.step_offroad[t]) / static_cast<double>(r.step_waypoints[t])
                                            : 0.0) +
           '\n';
  catf::write_file_atomically(path, out);
}

}  // namespace

int cmd_offroad_rate(const std::vector<std::string>& argv) {
  std::set<std::string> valued = kMapFlags;
  valued.insert(kPredFlags.begin(), kPredFlags.end());
  valued.insert(kCheckFlags.begin(), kCheckFlags.end());
  valued.insert({"--k", "--per-agent", "--per-step"});
  std::set<std::string> switches = kMapSwitches;
  switches.insert(kPredSwitches.begin(), kPredSwitches.end());
  switches.insert("--json");
  const Args args(argv, valued, switches);
  args.require("--map");
  const std::size_t k = count_flag(args, "--k", 3);
  const feasibility::Predictions predictions = read_predictions_flag(args);
  const Checks checks = check_options(args);
  const OpenedMap opened = open_map(args);
  const feasibility::Plausibility plausible = check_plausible(args, opened.index, feasibility::positions_at_t(predictions),
                                                              args.get("--pred"), "predicted positions at t");

  const auto start = std::chrono::steady_clock::now();
  const feasibility::OffroadRate r = feasibility::offroad_rate(opened.index, predictions, k, checks.options);
  const double query_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  // r_o,K over more hypotheses than any agent has is r_o of all of them: say which K it is.
  const std::size_t k_used = r.k_used;
  if (k_used < k && args.has("--k"))  // the default 3 on fewer hypotheses is no mistake of the user's
    std::fprintf(stderr, "warning: --k %zu, but the predictions of %s have at most %zu hypotheses an agent: r_o,%zu is reported\n",
                 k, args.get("--pred").c_str(), k_used, k_used);
  if (args.has("--per-agent")) write_per_agent(args.get("--per-agent"), predictions, r);
  if (args.has("--per-step")) write_per_step(args.get("--per-step"), r);

  if (args.has("--json")) {
    json::Writer out;
    out.begin_object().field("offroad_rate", r.rate).field("offroad_waypoints", r.offroad_waypoints);
    out.field("waypoints", r.waypoints).field("agents", r.agents).field("hypotheses", r.hypotheses).field("k", k);
    out.field("k_used", k_used).field("obstacle_waypoints", r.obstacle_waypoints).field("outside_map_rate", r.outside_map_rate);
    out.field("outside_waypoints", r.outside_waypoints);
    out.field("unmapped", r.unmapped == feasibility::Unmapped::Exclude ? "exclude" : "count");
    out.field("hypotheses_given", predictions.hypothesis_count()).field("format", feasibility::format_name(predictions.format));
    out.field("map", args.get("--map")).field("pred", args.get("--pred")).field_fixed("query_ms", query_ms, 3);
    feasibility::plausibility_json(out, plausible);
    print_json(out.end_object());
    return 0;
  }
  std::printf("r_o,%zu = %.6f (%zu of %zu waypoints infeasible; %zu agents, %zu of %zu hypotheses counted)\n", k_used, r.rate,
              r.offroad_waypoints, r.waypoints, r.agents, r.hypotheses, predictions.hypothesis_count());
  if (r.outside_waypoints)
    std::printf("outside the map: %zu waypoints of the counted hypotheses (%.2f %%) lie outside the map's extent%s\n",
                r.outside_waypoints, 100.0 * r.outside_map_rate,
                r.unmapped == feasibility::Unmapped::Exclude ? ", left out of r_o (--unmapped exclude)"
                                                             : ", counted as off-road (--unmapped exclude leaves them out)");
  if (checks.obstacles)
    std::printf("obstacles: %zu of the infeasible waypoints hit an obstacle (%zu occupied columns of %.3f m)\n",
                r.obstacle_waypoints, checks.obstacles->stats().columns, checks.obstacles->stats().resolution);
  return 0;
}

}  // namespace catf::cli

