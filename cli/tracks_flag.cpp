
#include "tracks_flag.h"

#include <cstdio>

#include "catf/dataset/readers.h"
#include "catf/feasibility/plausibility.h"

namespace catf::cli {

dataset::TrackFormat tracks_format_flag(const Args& args) {
  if (!args.has("--tracks-format")) return dataset::TrackFormat::Auto;
  return as_usage_error([&] { return dataset::parse_track_format(args.get("--tracks-format")); });
}

std::vector<dataset::Recording> read_tracks_flag(const Args& args, const map::GridIndex* index,
                                                feasibility::Plausibility* check) {
  dataset::TrackReadOptions read;
  read.format = tracks_format_flag(args);
  read.l5kit_ego = args.has("--l5kit-ego");
  const std::string path = args.require("--tracks");
  std::vector<dataset::Recording> recordings = dataset::read_tracks(path, read);
  if (index) {
    std::vector<map::Point> positions;
    for (const dataset::Recording& rec : recordings)
      for (const dataset::Track& t : rec.tracks)
        for (std::size_t k = 0; k < t.states.size(); ++k)
          if (t.present[k]) positions.push_back({t.states[k].x, t.states[k].y});
    const feasibility::Plausibility p = feasibility::plausibility(*index, positions);
    const std::string warning = feasibility::plausibility_warning(p, path, args.get("--map"), "track positions");
    if (!warning.empty()) std::fprintf(stderr, "%s\n", warning.c_str());
    if (check) *check = p;
  }
  return recordings;
}

dataset::FeasibilityInputs tracks_inputs(const Args& args, const feasibility::Predictions& predictions,
                                         const map::GridIndex& index, const dataset::ObstacleOptions& obstacles) {
  dataset::FeasibilityInputs in;
  in.agents.resize(predictions.agents.size());
  if (!args.has("--tracks")) return in;
  const std::vector<dataset::Recording> recordings = read_tracks_flag(args, &index);
  std::optional<std::int64_t> frame;
  if (args.has("--frame")) frame = args.integer("--frame", 0);
  try {
    in = dataset::feasibility_inputs(predictions, recordings, frame, &index, obstacles);
  } catch (const dataset::DataError& e) {
    throw UsageError(args.get("--pred") + ": " + e.what());
  }
  if (in.agents_with_track == 0)
    std::fprintf(stderr, "warning: no predicted agent of %s has a track at t in %s: only the road is checked\n",
                 args.get("--pred").c_str(), args.get("--tracks").c_str());
  return in;
}

feasibility::FeasibilityReport feasibility_checks(const Args& args, const feasibility::Predictions& predictions,
                                                  const map::GridIndex& index,
                                                  const feasibility::FeasibilityOptions& options,
                                                  const dataset::ObstacleOptions& obstacles) {
  const dataset::FeasibilityInputs in = tracks_inputs(args, predictions, index, obstacles);
  const std::vector<std::uint8_t> waypoints = feasibility::check_waypoints(index, predictions, options.road);
  const std::vector<std::uint8_t> hypotheses = feasibility::check_hypotheses(predictions, waypoints, in.agents, in.scenes, options);
  feasibility::FeasibilityReport r =
      feasibility::feasibility_report(predictions, waypoints, hypotheses, {1, 3, 6}, options.road.unmapped);
  r.agents_with_track = in.agents_with_track;
  r.stationary_agents = in.stationary_agents;
  return r;
}

}  // namespace catf::cli
