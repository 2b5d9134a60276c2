// catf feasibility: the road, kinematic and collision checks of anyone's predictions.

#include <cmath>
#include <cstdio>

#include "catf/dataset/feasibility_inputs.h"
#include "catf/feasibility/report.h"
#include "cmd_feasibility_common.h"
#include "commands.h"
#include "map_source.h"
#include "tracks_flag.h"

namespace catf::cli {

namespace {

// --vehicle-limits CLASS:KEY=VALUE,... (repeatable) over the defaults.
void apply_limit_flags(const Args& args, feasibility::FeasibilityOptions& o) {
  for (const std::string& item : args.all("--limit")) {
    const std::size_t colon = item.find(':');
    if (colon == std::string::npos) throw UsageError("--limit wants CLASS:KEY=VALUE (car:max_lateral=9), got '" + item + "'");
    try {
      const feasibility::VehicleClass c = feasibility::parse_vehicle_class(item.substr(0, colon));
      feasibility::set_limit(o.limits[static_cast<std::size_t>(c)], item.substr(colon + 1));
    } catch (const feasibility::FeasibilityError& e) {
      throw UsageError(std::string("--limit: ") + e.what());
    }
  }
}

void print_text(const feasibility::FeasibilityReport& r, const std::string& pred) {
  std::fprintf(stderr, "feasibility: %s: %zu agents (%zu with a track at t), %zu hypotheses, %zu stationary agents as obstacles\n",
               pred.c_str(), r.agents, r.agents_with_track, r.hypotheses, r.stationary_agents);
  for (const feasibility::FeasibilityRate& k : r.rates)
    std::fprintf(stderr, "  K=%zu%s: r_o %.4f (%.4f of the hypotheses leave the road), kinematic %.4f, collision %.4f\n",
                 k.k, k.k_used != k.k ? (" (" + std::to_string(k.k_used) + " used)").c_str() : "", k.offroad_rate,
                 k.offroad_hypotheses, k.kinematic_rate, k.collision_rate);
}

}  // namespace

int cmd_feasibility(const std::vector<std::string>& argv) {
  std::set<std::string> valued = kMapFlags;
  valued.insert(kPredFlags.begin(), kPredFlags.end());
  valued.insert(kCheckFlags.begin(), kCheckFlags.end());
  valued.insert({"--tracks", "--tracks-format", "--frame", "--limit", "--window", "--turn-speed", "--stationary-speed",
                "--stationary-for", "--queue-lateral"});
  std::set<std::string> switches = kMapSwitches;
  switches.insert(kPredSwitches.begin(), kPredSwitches.end());
  switches.insert("--json");
  const Args args(argv, valued, switches);
  args.require("--map");
  feasibility::FeasibilityOptions options;
  options.kinematics.window = args.number("--window", options.kinematics.window);
  options.kinematics.turn_speed = args.number("--turn-speed", options.kinematics.turn_speed);
  dataset::ObstacleOptions stationary;
  stationary.stationary_speed = args.number("--stationary-speed", stationary.stationary_speed);
  stationary.stationary_for = args.number("--stationary-for", stationary.stationary_for);
  stationary.queue_lateral = args.number("--queue-lateral", stationary.queue_lateral);
  if (!(options.kinematics.window > 0.0) || options.kinematics.turn_speed < 0.0 || stationary.stationary_speed < 0.0 ||
      stationary.stationary_for < 0.0 || !(stationary.queue_lateral >= 0.0) || !std::isfinite(stationary.queue_lateral))
    throw UsageError("--window must be > 0; --turn-speed, --stationary-speed, --stationary-for and --queue-lateral >= 0");
  apply_limit_flags(args, options);
  const feasibility::Predictions predictions = read_predictions_flag(args);
  const Checks checks = check_options(args);
  options.road = checks.options;
  const OpenedMap opened = open_map(args);
  const feasibility::Plausibility plausible = check_plausible(args, opened.index, feasibility::positions_at_t(predictions),
                                                              args.get("--pred"), "predicted positions at t");
  const feasibility::FeasibilityReport r = feasibility_checks(args, predictions, opened.index, options, stationary);
  if (args.has("--json")) {
    json::Writer out;
    out.begin_object();
    feasibility::feasibility_json(out, r);
    feasibility::plausibility_json(out, plausible);
    print_json(out.end_object());
    return 0;
  }
  print_text(r, args.get("--pred"));
  return 0;
}

}  // namespace catf::cli
