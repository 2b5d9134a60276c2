// catf: a geometry-centric map and feasibility engine. Dispatches to the subcommands.
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

#include "args.h"
#include "catf/map/error.h"
#include "commands.h"

namespace {

const char* kUsage =
    "usage: catf COMMAND [FLAGS]\n"
    "  query     --map FILE [--format F] [--origin LAT,LON] (--points FILE.csv | --xy X Y) [--json]\n"
    "  map-info  --map FILE [--format F] [--origin LAT,LON] [--json]\n"
    "  index     --map FILE --out FILE.catfidx [--cell-size M]\n"
    "  demo      [--model MODEL|cv] [--out DIR] [--town-seed S] (or --map FILE: the map-only demo)\n"
#ifdef CATF_HAVE_FEASIBILITY
    "  offroad-rate --map FILE --pred FILE.csv [--k 3] [--obstacles FILE.bt] [--json]\n"
    "  metrics   --map FILE --pred FILE.csv --truth FILE.csv [--json]\n"
    "  filter    --map FILE --pred FILE.csv --out FILE.csv [--lambda L] [--hard] [--keep K]\n"
#endif
#ifdef CATF_HAVE_DATASET
    "  dataset stats [--tracks PATH] [--json]  (INTERACTION CSV, CommonRoad XML, l5kit zarr)\n"
    "  render    [--map FILE --tracks PATH] --agent ID --frame F --out FILE.png [--pred FILE.csv]\n"
    "  generate  [--seed S] --out DIR [--duration S] [--vehicles N] [--grid CxR] [--json]\n"
#endif
#ifdef CATF_HAVE_PREDICTOR
    "  train     [--map FILE --tracks PATH] [--kind catf|catf_l|tf|mtp|raster_cnn] [--preset cpu|paper]\n"
    "            [--epochs N] [--out MODEL.catf] [--resume] [--json]  (default data: a synthetic town)\n"
    "  predict   --model MODEL|cv --map FILE --tracks PATH [--frame F] --out PRED.csv [--filter] [--json]\n"
    "  eval      [--map FILE --tracks PATH] [--model MODEL|cv] [--split test|val|train|all] [--filter] [--json]\n"
#endif
    "--map accepts Lanelet2 OSM, Argoverse 2 JSON, CommonRoad XML, GeoJSON or a saved index.\n"
    "See docs/cli.md for every flag and format.\n";

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h") || !std::strcmp(argv[1], "help")) {
    std::fputs(kUsage, argc < 2 ? stderr : stdout);
    return argc < 2 ? 2 : 0;
  }
  const std::string command = argv[1];
  const std::vector<std::string> args(argv + 2, argv + argc);
  try {
    if (command == "query") return catf::cli::cmd_query(args);
    if (command == "map-info") return catf::cli::cmd_map_info(args);
    if (command == "index") return catf::cli::cmd_index(args);
    if (command == "demo") return catf::cli::cmd_demo(args);
#ifdef CATF_HAVE_FEASIBILITY
    if (command == "offroad-rate") return catf::cli::cmd_offroad_rate(args);
    if (command == "metrics") return catf::cli::cmd_metrics(args);
    if (command == "filter") return catf::cli::cmd_filter(args);
#endif
#ifdef CATF_HAVE_DATASET
    if (command == "dataset") return catf::cli::cmd_dataset(args);
    if (command == "generate") return catf::cli::cmd_generate(args);
#endif
#if defined(CATF_HAVE_DATASET) && defined(CATF_HAVE_FEASIBILITY)
    if (command == "render") return catf::cli::cmd_render(args);
#endif
#ifdef CATF_HAVE_PREDICTOR
    if (command == "train") return catf::cli::cmd_train(args);
    if (command == "predict") return catf::cli::cmd_predict(args);
    if (command == "eval") return catf::cli::cmd_eval(args);
#endif
    std::fprintf(stderr, "catf: unknown command '%s' (try catf --help)\n", command.c_str());
    return 2;
  } catch (const catf::cli::UsageError& e) {
    std::fprintf(stderr, "catf %s: %s (try catf --help)\n", command.c_str(), e.what());
    return 2;
  } catch (const catf::map::MapError& e) {
    std::fprintf(stderr, "catf %s: error: %s\n", command.c_str(), e.what());
    return 1;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "catf %s: error: out of memory\n", command.c_str());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "catf %s: error: %s\n", command.c_str(), e.what());
    return 1;
  }
}
