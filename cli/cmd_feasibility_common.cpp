#include "cmd_feasibility_common.h"

#include <cmath>

namespace catf::cli {

feasibility::Predictions read_predictions_flag(const Args& args) {
  return read_predictions_file(args, args.require("--pred"));
}

feasibility::Predictions read_predictions_file(const Args& args, const std::string& path) {
  feasibility::ReadOptions options;
  options.renormalize = args.has("--renormalize");
  options.absolute = args.has("--absolute");
  if (args.has("--agents") && options.absolute) throw UsageError("give --agents or --absolute, not both");
  std::string text = feasibility::read_predictions_text(path);  // read once (gzip too), parsed in place
  if (feasibility::prediction_format(text, path) == feasibility::PredictionFormat::L5kit) {
    if (!args.has("--agents") && !options.absolute)
      throw UsageError(path + " is l5kit's wide format, whose coordinates are offsets: give --agents FILE "
                              "(timestamp,track_id,x,y) or --absolute");
    if (args.has("--agents")) options.positions = feasibility::read_agent_positions(args.get("--agents"));
  } else if (args.has("--agents") || options.absolute) {
    throw UsageError("--agents and --absolute apply to l5kit's wide format only; " + path + " is the long format");
  }
  return feasibility::parse_predictions(std::move(text), path, options);
}

feasibility::Unmapped unmapped_flag(const Args& args) {
  const std::string name = args.get("--unmapped", "count");
  if (name != "count" && name != "exclude") throw UsageError("--unmapped must be count or exclude, got '" + name + "'");
  return feasibility::parse_unmapped(name);
}

Checks check_options(const Args& args) {
  Checks checks;
  checks.options.unmapped = unmapped_flag(args);
  checks.options.threads = static_cast<unsigned>(count_flag(args, "--threads", 1, true));
  if (args.has("--footprint")) {
    const std::string text = args.get("--footprint");
    if (text != "point") {
      const std::size_t comma = text.find(',');
      if (comma == std::string::npos) throw UsageError("--footprint wants point or LENGTH,WIDTH, got '" + text + "'");
      checks.options.footprint.length = parse_double(text.substr(0, comma), "--footprint length");
      checks.options.footprint.width = parse_double(text.substr(comma + 1), "--footprint width");
      if (checks.options.footprint.length < 0 || checks.options.footprint.width < 0)
        throw UsageError("--footprint: length and width must be >= 0");
    }
  }
  feasibility::ObstacleOptions obstacle;
  obstacle.ground_z = args.number("--ground-z", obstacle.ground_z);
  obstacle.z_min = args.number("--z-min", obstacle.z_min);
  obstacle.z_max = args.number("--z-max", obstacle.z_max);
  if (!(obstacle.z_min < obstacle.z_max)) throw UsageError("--z-min must be below --z-max");
  if (args.has("--obstacles")) {
    checks.obstacles =
        std::make_unique<feasibility::ObstacleLayer>(feasibility::ObstacleLayer::load(args.get("--obstacles"), obstacle));
    checks.options.obstacles = checks.obstacles.get();
  } else {
    for (const char* flag : {"--footprint", "--ground-z", "--z-min", "--z-max"})
      if (args.has(flag)) throw UsageError(std::string(flag) + " needs --obstacles FILE");
  }
  return checks;
}

std::size_t count_flag(const Args& args, const std::string& flag, std::size_t fallback, bool allow_zero) {
  if (!args.has(flag)) return fallback;
  const long v = args.integer(flag, 0);
  if (v < (allow_zero ? 0 : 1)) throw UsageError(flag + " must be " + (allow_zero ? ">= 0" : "a positive integer"));
  return static_cast<std::size_t>(v);
}

feasibility::Plausibility check_plausible(const Args& args, const map::GridIndex& index,
                                          const std::vector<map::Point>& positions, const std::string& data,
                                          const std::string& what) {
  const feasibility::Plausibility p = feasibility::plausibility(index, positions);
  const std::string warning = feasibility::plausibility_warning(p, data, args.get("--map"), what);
  if (!warning.empty()) std::fprintf(stderr, "%s\n", warning.c_str());
  return p;
}

feasibility::FilterOptions filter_options_flag(const Args& args, const std::string& needs) {
  if (!needs.empty() && !args.has(needs))
    for (const std::string& f : {std::string("--hard"), std::string("--lambda"), std::string("--keep"),
                                 std::string("--kinematic-weight"), std::string("--collision-weight"),
                                 std::string("--tolerance"), std::string("--protect-first"), std::string("--snap")})
      if (args.has(f)) throw UsageError(f + " needs " + needs);
  feasibility::FilterOptions o;
  o.lambda = args.number("--lambda", o.lambda);
  o.kinematic = args.number("--kinematic-weight", o.kinematic);
  o.collision = args.number("--collision-weight", o.collision);
  o.tolerance = args.number("--tolerance", o.tolerance);
  o.protect_first = args.number("--protect-first", o.protect_first);
  o.snap = args.number("--snap", o.snap);
  if (!(o.lambda >= 0.0) || !(o.kinematic >= 0.0) || !(o.collision >= 0.0) || !(o.tolerance >= 0.0) ||
      o.tolerance > 100.0 || !(o.protect_first >= 0.0) || !std::isfinite(o.protect_first) || !(o.snap >= 0.0) ||
      o.snap > 100.0)
    throw UsageError("--lambda, --kinematic-weight, --collision-weight and --protect-first must be >= 0, --tolerance and --snap 0..100");
  o.hard = args.has("--hard");
  o.keep = count_flag(args, "--keep", 0);  // when given, at least 1
  return o;
}

}  // namespace catf::cli
