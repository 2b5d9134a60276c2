// catf dataset stats: what a track file (or the default synthetic town) holds.
#include <cstdio>

#include "args.h"
#include "catf/dataset/readers.h"
#include "catf/dataset/stats.h"
#include "catf/dataset/town.h"
#include "commands.h"
#include "tracks_flag.h"

namespace catf::cli {

int cmd_dataset(const std::vector<std::string>& argv) {
  if (argv.empty() || argv[0] != "stats") throw UsageError("expected 'catf dataset stats [--tracks PATH] [--json]'");
  const Args args(std::vector<std::string>(argv.begin() + 1, argv.end()), {"--tracks", "--tracks-format", "--seed"},
                  {"--json", "--l5kit-ego"});
  std::vector<dataset::Recording> recordings;
  std::string source, format;
  if (args.has("--tracks")) {
    source = args.get("--tracks");
    recordings = read_tracks_flag(args, nullptr);  // no map here to check the positions against
    format = recordings.front().format;
  } else {  // the default data: the synthetic town
    dataset::TownOptions town;
    const long seed = args.integer("--seed", 1);
    if (seed < 0) throw UsageError("--seed must be >= 0");
    town.seed = static_cast<std::uint64_t>(seed);
    recordings.push_back(dataset::generate_town(town).tracks);
    source = "synthetic town seed " + std::to_string(seed);
    format = "synthetic";
  }
  const dataset::TrackStats s = dataset::compute_stats(recordings);
  const double dt = recordings.front().dt;
  if (args.has("--json")) {
    json::Writer out;
    out.begin_object().field("tracks", s.tracks).field("states", s.states).field("frames", s.frames);
    out.field_fixed("duration_s", s.duration_s, 3).key("types").begin_object();
    for (const auto& [name, n] : s.tracks_per_type) out.field(name, n);
    out.end_object().key("type_states").begin_object();
    for (const auto& [name, n] : s.states_per_type) out.field(name, n);
    out.end_object().field("recordings", s.recordings).field("samples", s.samples);
    out.field("approximate_states", s.approximate_states).field_fixed("dt", dt, 4).field("source", source);
    print_json(out.field("format", format).end_object());
    return 0;
  }
  std::printf("tracks     %s (%s), %zu recording(s)\n", source.c_str(), format.c_str(), s.recordings);
  std::printf("agents     %zu tracks, %zu states\n", s.tracks, s.states);
  if (s.approximate_states)
    std::printf("uncertain  %zu states read approximately (a position shape's centre, an interval's midpoint)\n",
                s.approximate_states);
  std::printf("frames     %zu (%.1f s at %.1f Hz)\n", s.frames, s.duration_s, dt > 0 ? 1.0 / dt : 0.0);
  for (const auto& [name, n] : s.tracks_per_type)
    std::printf("type       %-12s %zu tracks, %zu states\n", name.c_str(), n,
                s.states_per_type.count(name) ? s.states_per_type.at(name) : std::size_t{0});
  std::printf("samples    %zu (history 10, future 50, stride 10, present in every frame)\n", s.samples);
  return 0;
}

}  // namespace catf::cli
