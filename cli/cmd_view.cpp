// catf view: one self-contained HTML page of a map, its tracks and predictions, to look at in a
// browser: a time slider, pan and zoom, hypotheses shaded by confidence, off-road waypoints
// marked, a tooltip per agent. Nothing is fetched when it opens (the script is in the page).
#include <cstdio>

#include "args.h"
#include "catf/common/file_io.h"
#include "cmd_feasibility_common.h"
#include "commands.h"
#include "map_source.h"
#include "tracks_flag.h"
#include "view_page.h"

namespace catf::cli {

int cmd_view(const std::vector<std::string>& argv) {
  std::set<std::string> valued = kMapFlags;
  valued.insert(kPredFlags.begin(), kPredFlags.end());
  for (const char* f : {"--tracks", "--tracks-format", "--frame", "--scene", "--truth", "--out"}) valued.insert(f);
  std::set<std::string> switches = kMapSwitches;
  switches.insert(kPredSwitches.begin(), kPredSwitches.end());
  const Args args(argv, valued, switches);
  args.require("--map");
  const std::string out_path = args.require("--out");
  const OpenedMap opened = open_map(args);

  ViewInputs in;
  in.index = &opened.index;
  in.map = opened.map ? &*opened.map : nullptr;
  std::vector<dataset::Recording> recordings;
  if (args.has("--tracks")) recordings = read_tracks_flag(args, &opened.index);
  for (const dataset::Recording& r : recordings)
    if (!in.recording && (!args.has("--scene") || r.scene_id == args.get("--scene"))) in.recording = &r;
  if (args.has("--tracks") && !in.recording)
    throw UsageError("no scene '" + args.get("--scene") + "' in " + args.get("--tracks"));
  if (in.recording && args.has("--frame")) in.frame = args.integer("--frame", 0) - in.recording->first_frame_id;
  feasibility::Predictions pred;
  if (args.has("--pred")) pred = read_predictions_flag(args), in.predictions = &pred;
  feasibility::GroundTruth truth;
  if (args.has("--truth")) truth = feasibility::read_ground_truth(args.get("--truth")), in.truth = &truth;

  const ViewPage page = view_page(in);
  catf::write_file_atomically(out_path, page.html);
  std::fprintf(stderr, "view: %zu polygons (%zu vertices), %zu tracks, %zu predicted agents; wrote %s (%.1f MB)\n",
               page.polygons, page.vertices, page.tracks, page.agents, out_path.c_str(),
               static_cast<double>(page.html.size()) / 1e6);
  return 0;
}

}  // namespace catf::cli
