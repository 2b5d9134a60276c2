// catf render: the bird's-eye-view raster of one agent at one frame, optionally with predicted
// hypotheses and their confidences drawn over it (the paper's Fig. 4).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <optional>

#include "args.h"
#include "cmd_feasibility_common.h"
#include "catf/dataset/raster.h"
#include "catf/dataset/readers.h"
#include "catf/dataset/town.h"
#include "catf/map/load.h"
#include "commands.h"
#include "tracks_flag.h"
#include "map_source.h"

namespace catf::cli {
namespace {

std::pair<double, double> parse_pair(const std::string& text, const std::string& flag) {
  const std::size_t comma = text.find(',');
  if (comma == std::string::npos) throw UsageError(flag + " wants A,B, got '" + text + "'");
  return {parse_double(text.substr(0, comma), flag), parse_double(text.substr(comma + 1), flag)};
}

// One hypothesis per prediction of `agent` in `preds` (the scene's when several have it), and
// the agent's future states as the truth.
std::vector<dataset::Hypothesis> agent_hypotheses(const feasibility::Predictions& preds, const std::string& path,
                                                  const std::string& agent, const Args& args,
                                                  const dataset::Recording& rec) {
  const feasibility::AgentPrediction* mine = nullptr;
  int matches = 0;
  for (const feasibility::AgentPrediction& p : preds.agents) {
    if (p.agent_id != agent) continue;
    if (args.has("--scene") && p.scene_id != args.get("--scene")) continue;
    if (!mine || p.scene_id == rec.scene_id) mine = &p;
    ++matches;
  }
  if (!mine) throw dataset::DataError(path + ": no predictions for agent " + agent);
  if (matches > 1 && mine->scene_id != rec.scene_id)
    throw UsageError("agent " + agent + " has predictions in several scenes of " + path + "; pick one with --scene");
  std::vector<dataset::Hypothesis> hypotheses(mine->hypotheses());
  for (std::size_t k = 0; k < hypotheses.size(); ++k) {
    hypotheses[k].confidence = mine->confidences[k];
    const map::Point* xy = preds.hypothesis(static_cast<std::size_t>(mine - preds.agents.data()), k);
    for (std::size_t t = 0; t < mine->steps; ++t) hypotheses[k].xy.emplace_back(xy[t].x, xy[t].y);
  }
  return hypotheses;
}

// Images of one height side by side, a 4-pixel white gap between them.
dataset::Image side_by_side(const std::vector<dataset::Image>& panels) {
  constexpr int kGap = 4;
  dataset::Image out;
  out.height = panels.front().height;
  for (const dataset::Image& p : panels) out.width += p.width;
  out.width += kGap * static_cast<int>(panels.size() - 1);
  out.rgb.assign(static_cast<std::size_t>(out.width) * out.height * 3, 255);
  int left = 0;
  for (const dataset::Image& p : panels) {
    for (int v = 0; v < p.height; ++v)
      std::copy_n(p.pixel(0, v), 3 * p.width, out.rgb.data() + 3 * (static_cast<std::size_t>(v) * out.width + left));
    left += p.width + kGap;
  }
  return out;
}

}  // namespace

int cmd_render(const std::vector<std::string>& argv) {
  std::set<std::string> valued = kMapFlags;
  for (const char* f : {"--tracks", "--tracks-format", "--agent", "--frame", "--out", "--scene", "--size",
                        "--resolution", "--agent-at", "--history", "--seed"})
    valued.insert(f);
  valued.insert(kPredFlags.begin(), kPredFlags.end());  // --pred in either prediction format
  std::set<std::string> switches = kMapSwitches;
  switches.insert(kPredSwitches.begin(), kPredSwitches.end());
  switches.insert("--l5kit-ego");
  valued.insert("--label");
  const Args args(argv, valued, switches, {{"--pred", 1}, {"--label", 1}});
  const std::string out = args.require("--out");
  const std::string agent = args.require("--agent");
  const long frame_id = args.integer("--frame", 0);
  if (!args.has("--frame")) throw UsageError("missing --frame");
  if (args.has("--map") != args.has("--tracks")) throw UsageError("give both --map and --tracks, or neither (the synthetic town)");

  // 800 px and a view of 100 m by default: pictures people read (the paper's raster is 224 px
  // at 0.25 m/px: --size 224 --resolution 0.25).
  dataset::RasterOptions ro = dataset::RasterOptions::paper();
  ro.width = ro.height = 800;
  if (args.has("--size")) {
    const std::string s = args.get("--size");
    const std::size_t x = s.find('x');
    char* end = nullptr;
    const long w = std::strtol(s.c_str(), &end, 10);
    long h = w;
    if (x != std::string::npos && end == s.c_str() + x) h = std::strtol(s.c_str() + x + 1, &end, 10);
    if (*end != '\0' || w < 16 || h < 16 || w > 8192 || h > 8192) throw UsageError("--size wants N or WxH (16..8192), got '" + s + "'");
    ro.width = static_cast<int>(w), ro.height = static_cast<int>(h);
  }
  ro.resolution = args.number("--resolution", 100.0 / std::max(ro.width, ro.height));
  if (ro.resolution <= 0) throw UsageError("--resolution must be positive");
  if (args.has("--agent-at")) std::tie(ro.agent_x, ro.agent_y) = parse_pair(args.get("--agent-at"), "--agent-at");
  ro.history = static_cast<int>(args.integer("--history", ro.history));
  if (ro.history < 0 || ro.history > 1000) throw UsageError("--history must be 0..1000");

  // The map and the tracks: given, or the default synthetic town.
  std::optional<OpenedMap> opened;
  std::optional<dataset::Town> town;
  std::optional<map::GridIndex> town_index;
  std::vector<dataset::Recording> recordings;
  if (args.has("--map")) {
    opened.emplace(open_map(args));
    recordings = read_tracks_flag(args, &opened->index);
  } else {
    dataset::TownOptions to;
    const long seed = args.integer("--seed", 1);
    if (seed < 0) throw UsageError("--seed must be >= 0");
    to.seed = static_cast<std::uint64_t>(seed);
    town.emplace(dataset::generate_town(to));
    town_index.emplace(map::GridIndex::build(town->map));
    recordings.push_back(town->tracks);
  }
  const map::DrivableMap* dmap = opened ? (opened->map ? &*opened->map : nullptr) : &town->map;
  const map::GridIndex& index = opened ? opened->index : *town_index;

  // The recording: --scene, else the first one where the agent is present at the frame.
  const dataset::Recording* rec = nullptr;
  long track = -1;
  for (const dataset::Recording& r : recordings) {
    if (args.has("--scene") && r.scene_id != args.get("--scene")) continue;
    const long t = r.find_track(agent);
    if (t < 0) continue;
    rec = &r, track = t;
    if (r.tracks[static_cast<std::size_t>(t)].has(frame_id - r.first_frame_id)) break;
  }
  if (!rec) throw dataset::DataError("no agent '" + agent + "'" + (args.has("--scene") ? " in scene " + args.get("--scene") : std::string()));
  const dataset::Track& tr = rec->tracks[static_cast<std::size_t>(track)];
  const std::int64_t frame = frame_id - rec->first_frame_id;
  if (!tr.has(frame))
    throw dataset::DataError("agent " + agent + " is not present at frame " + std::to_string(frame_id) + " (it is seen in frames " +
                             std::to_string(rec->first_frame_id + tr.first_frame) + ".." +
                             std::to_string(rec->first_frame_id + tr.end_frame() - 1) + ")");

  dataset::MapLayerOptions lo;
  lo.resolution = ro.resolution;
  lo.colors = ro.colors;
  const dataset::Rasterizer rasterizer(dataset::MapLayer::build(dmap, index, lo), ro);
  dataset::Image image = rasterizer.render(*rec, static_cast<std::size_t>(track), frame);

  char title[160];
  std::snprintf(title, sizeof(title), "agent %s  frame %ld", agent.c_str(), frame_id);
  const double text_scale = std::clamp(ro.width / 900.0, 0.3, 0.8);
  auto titled = [&](dataset::Image im, const std::string& label) {
    const std::string line = label.empty() ? std::string(title) : label + "   " + title;
    dataset::draw_text(im, 8, 8 + ro.height / 40, line, dataset::Rgb{255, 255, 255}, text_scale);
    return im;
  };
  // One panel per --pred file, side by side, each titled by its --label.
  const std::vector<std::string> preds = args.has("--pred") ? args.all("--pred") : std::vector<std::string>{};
  const std::vector<std::string> labels = args.has("--label") ? args.all("--label") : std::vector<std::string>{};
  if (!labels.empty() && labels.size() != preds.size())
    throw UsageError("give one --label per --pred (" + std::to_string(preds.size()) + " --pred, " +
                     std::to_string(labels.size()) + " --label)");
  if (preds.size() > 16) throw UsageError("at most 16 --pred panels");
  std::vector<dataset::Image> panels;
  for (std::size_t i = 0; i < preds.size(); ++i) {
    const std::vector<dataset::Hypothesis> hypotheses =
        agent_hypotheses(read_predictions_file(args, preds[i]), preds[i], agent, args, *rec);
    std::vector<Eigen::Vector2d> truth;
    const std::size_t steps = hypotheses.empty() ? 0 : hypotheses.front().xy.size();
    for (std::size_t k = 1; k <= steps; ++k)
      if (const dataset::AgentState* s = tr.at(frame + static_cast<std::int64_t>(k))) truth.emplace_back(s->x, s->y);
    dataset::Image panel = image;
    dataset::draw_hypotheses(panel, rasterizer.world_to_pixel(*tr.at(frame)), hypotheses, truth);
    panels.push_back(titled(std::move(panel), labels.empty() ? std::string() : labels[i]));
  }
  image = panels.empty() ? titled(std::move(image), "") : side_by_side(panels);
  dataset::write_png(out, image);
  std::fprintf(stderr, "wrote %s: %dx%d at %.3f m/px, agent %s at frame %ld in %s\n", out.c_str(), image.width, image.height,
               ro.resolution, agent.c_str(), frame_id, rec->scene_id.c_str());
  return 0;
}

}  // namespace catf::cli
