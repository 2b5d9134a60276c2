#include <cstdio>
#include <cstring>
#include <exception>
#include <new>

#include "args.h"
#include "catf/common/error.h"
#include "catf/common/file_io.h"
#include "commands.h"
#include "help.h"

#ifndef CATF_VERSION
#define CATF_VERSION "unknown"
#endif

namespace catf::cli {

int run_main(int argc, char** argv, const std::vector<std::pair<std::string, Command>>& commands,
             const std::function<int(int, char**)>& elsewhere) {
  if (argc < 2) {
    std::fputs(format_overview().c_str(), stderr);
    return 2;
  }
  const std::string first = argv[1];
  if (first == "--version") {
    std::printf("catf %s\n", CATF_VERSION);
    return 0;
  }
  if (first == "--help" || first == "-h" || first == "help") {
    if (first == "help" && argc >= 3) {
      std::string name = argv[2];
      if (name == "dataset" && argc >= 4) name += std::string(" ") + argv[3];
      const CommandHelp* h = find_help(name == "dataset" ? "dataset stats" : name);
      if (!h) {
        std::fprintf(stderr, "catf: no command '%s' (catf --help lists them)\n", name.c_str());
        return 2;
      }
      std::fputs(format_help(*h).c_str(), stdout);
      return 0;
    }
    std::fputs(format_overview().c_str(), stdout);
    return 0;
  }
  std::vector<std::string> args(argv + 2, argv + argc);
  std::string name = first;
  if (first == "dataset") name = "dataset stats";
  const CommandHelp* help = find_help(name);
  if (!help) {
    std::fprintf(stderr, "catf: unknown command '%s' (try catf --help)\n", first.c_str());
    return 2;
  }
  if (wants_help(args)) {
    std::fputs(format_help(*help).c_str(), stdout);
    return 0;
  }
  const Command* command = nullptr;
  for (const auto& [n, c] : commands)
    if (n == first) command = &c;
  if (!command) return elsewhere(argc, argv);
  catf::remove_partial_writes_on_signals();  // Ctrl-C during a write leaves no temporary file
  try {
    return (*command)(args);
  } catch (const UsageError& e) {
    std::fprintf(stderr, "catf %s: %s (try catf %s --help)\n", first.c_str(), e.what(), first.c_str());
    return 2;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "catf %s: error: out of memory\n", first.c_str());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "catf %s: error: %s\n", first.c_str(), e.what());
    return 1;
  }
}

}  // namespace catf::cli
