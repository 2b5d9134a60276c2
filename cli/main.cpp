// catf: the map and feasibility engine's command line. It runs every command that needs no
// network itself, without libtorch, and starts catf-predict (beside it) for the others.
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "commands.h"

namespace {

// Replaces this process by catf-predict with the same arguments.
int run_predictor(int argc, char** argv) {
  std::error_code ec;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
  const std::string path = (self.parent_path() / "catf-predict").string();
  std::vector<char*> args(argv, argv + argc);
  args[0] = const_cast<char*>(path.c_str());
  args.push_back(nullptr);
  ::execv(path.c_str(), args.data());
  std::fprintf(stderr, "catf %s: error: cannot start %s (%s); the commands that run a network need it beside catf\n",
               argv[1], path.c_str(), std::strerror(errno));
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace catf::cli;
  // `catf demo --map FILE` is the map-only demo, here; `catf demo` runs the default model.
  const Command demo = [&](const std::vector<std::string>& args) {
    for (const std::string& a : args)
      if (a == "--map") return map_demo(args);
    return run_predictor(argc, argv);
  };
  return run_main(argc, argv,
                  {{"query", cmd_query}, {"map-info", cmd_map_info}, {"index", cmd_index},
                   {"offroad-rate", cmd_offroad_rate}, {"metrics", cmd_metrics}, {"filter", cmd_filter},
                   {"feasibility", cmd_feasibility},
                   {"dataset", cmd_dataset}, {"generate", cmd_generate}, {"render", cmd_render}, {"view", cmd_view},
                   {"demo", demo}},
                  run_predictor);
}
