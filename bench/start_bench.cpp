// Start-up: the wall time of whole commands, each run many times (median, min, max), against
// /bin/true in the same run. catf answers queries without loading libtorch; catf-predict, which
// runs the networks, loads it. One JSON line per command, then one with the target (the median
// catf query at most 0.1 s).
//
//   start_bench [--runs 21] [--map FILE]     (default map: the shared EP0 map, else the demo town)
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fcntl.h>
#include <filesystem>
#include <string>
#include <vector>

extern char** environ;

namespace {

// Runs argv with stdout and stderr to /dev/null; the wall time in seconds, or -1 on failure.
double run_once(const std::vector<std::string>& argv) {
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
  const auto start = std::chrono::steady_clock::now();
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  int status = 0;
  if (rc == 0) waitpid(pid, &status, 0);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return rc == 0 && WIFEXITED(status) && WEXITSTATUS(status) == 0 ? s : -1.0;
}

struct Timing {
  double median = 0, min = 0, max = 0;
  bool ok = true;
};

Timing measure(const std::vector<std::string>& argv, int runs) {
  std::vector<double> t;
  Timing out;
  run_once(argv);  // warm the page cache
  for (int i = 0; i < runs; ++i) {
    const double s = run_once(argv);
    if (s < 0) out.ok = false;
    t.push_back(s);
  }
  std::sort(t.begin(), t.end());
  out.median = t[t.size() / 2];
  out.min = t.front();
  out.max = t.back();
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  int runs = 21;
  std::string map;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--runs" && i + 1 < argc) runs = std::max(1, std::atoi(argv[++i]));
    else if (a == "--map" && i + 1 < argc) map = argv[++i];
    else {
      std::fprintf(stderr, "usage: start_bench [--runs N] [--map FILE]\n");
      return 2;
    }
  }
  const std::filesystem::path bin = std::filesystem::read_symlink("/proc/self/exe").parent_path();
  const std::filesystem::path root = bin.parent_path().parent_path();  // build/bin -> the checkout
  if (map.empty()) {
    const std::filesystem::path ep0 = root / "../shared/data/interaction/DR_USA_Intersection_EP0.osm";
    map = std::filesystem::exists(ep0) ? ep0.lexically_normal().string() : (root / "data/maps/demo_town.geojson").string();
  }
  const std::string catf = (bin / "catf").string(), predict = (bin / "catf-predict").string();
  const std::vector<std::pair<std::string, std::vector<std::string>>> commands = {
      {"true", {"/bin/true"}},
      {"catf --version", {catf, "--version"}},
      {"catf query", {catf, "query", "--map", map, "--xy", "965.783", "988.577"}},
      {"catf-predict --version", {predict, "--version"}},
  };
  double query = 0.0, base = 0.0;
  bool ok = true;
  for (const auto& [name, args] : commands) {
    const Timing t = measure(args, runs);
    ok = ok && t.ok;
    if (name == "catf query") query = t.median;
    if (name == "true") base = t.median;
    std::printf("{\"bench\":\"start\",\"command\":\"%s\",\"runs\":%d,\"median_s\":%.4f,\"min_s\":%.4f,\"max_s\":%.4f,\"ok\":%s}\n",
                name.c_str(), runs, t.median, t.min, t.max, t.ok ? "true" : "false");
    std::fflush(stdout);
  }
  std::printf("{\"compare\":\"catf_query_start\",\"map\":\"%s\",\"median_s\":%.4f,\"true_median_s\":%.4f,"
              "\"target_s\":0.1,\"meets_target\":%s}\n",
              map.c_str(), query, base, query <= 0.1 ? "true" : "false");
  return ok ? 0 : 1;
}
