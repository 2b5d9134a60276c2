// The all-reduce of one training step on its own: two ranks on 127.0.0.1 (c10d, Gloo, as
// `catf train --world-size 2` sets them up) sum a buffer of a preset's parameter count, with the
// same all-reduce of one float (the collective's latency) as the reference in the same run. Each
// timed all-reduce follows a one-float one, so both ranks start it together: what it measures is
// the collective itself, without waiting for a slower rank. Rank 0 prints one JSON line per size.
//
//   allreduce_bench [--preset cpu|paper] [--reps N] [--port P]
// --port: rank 0's TCPStore (default: 40000 + this process's id % 20000, so runs side by side
// do not meet).
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "catf/predictor/config.h"
#include "catf/predictor/predictor.h"
#include "catf/predictor/rank_group.h"
#include "catf/predictor/runtime.h"

namespace {

namespace cp = catf::predictor;

struct Options {
  std::string preset = "cpu";
  int reps = 200;
  int port = 0;  // 0: from the process id
};

struct Times {
  double median_ms = 0.0, p10_ms = 0.0, p90_ms = 0.0;
};

Times summarise(std::vector<double> ms) {
  std::sort(ms.begin(), ms.end());
  const auto at = [&](double q) { return ms[static_cast<std::size_t>(q * static_cast<double>(ms.size() - 1))]; };
  return {at(0.5), at(0.1), at(0.9)};
}

// Times `reps` all-reduces of `floats` floats, each after a one-float all-reduce (a barrier).
Times time_sums(cp::RankGroup& group, std::int64_t floats, int reps) {
  std::vector<float> barrier(1, 0.0f), buffer(static_cast<std::size_t>(floats), 1.0f);
  std::vector<double> ms;
  for (int k = 0; k < reps + 10; ++k) {  // the first 10 warm up the connections
    group.all_reduce_sum(barrier.data(), barrier.size());
    const auto start = std::chrono::steady_clock::now();
    group.all_reduce_sum(buffer.data(), buffer.size());
    const double took = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    if (k >= 10) ms.push_back(took);
  }
  return summarise(std::move(ms));
}

int run_rank(int rank, const Options& o, std::int64_t floats) {
  cp::set_threads(1);
  cp::DistributedOptions d;
  d.world_size = 2;
  d.rank = rank;
  d.master_port = o.port;
  d.timeout_s = 60.0;
  cp::RankGroup group(d);
  const Times latency = time_sums(group, 1, o.reps);
  const Times step = time_sums(group, floats, o.reps);
  if (rank != 0) return 0;
  const double bytes = 4.0 * static_cast<double>(floats);
  std::printf("{\"preset\":\"%s\",\"ranks\":2,\"parameters\":%lld,\"bytes\":%.0f,\"reps\":%d,"
              "\"median_ms\":%.3f,\"p10_ms\":%.3f,\"p90_ms\":%.3f,\"mb_per_s\":%.1f,"
              "\"reference_one_float_median_ms\":%.3f,\"reference_one_float_p90_ms\":%.3f}\n",
              o.preset.c_str(), static_cast<long long>(floats), bytes, o.reps, step.median_ms, step.p10_ms,
              step.p90_ms, bytes / 1e6 / (step.median_ms / 1e3), latency.median_ms, latency.p90_ms);
  return 0;
}

Options parse(int argc, char** argv) {
  Options o;
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    const bool has_value = k + 1 < argc;
    if (a == "--preset" && has_value)
      o.preset = argv[++k];
    else if (a == "--reps" && has_value)
      o.reps = std::max(1, std::atoi(argv[++k]));
    else if (a == "--port" && has_value)
      o.port = std::atoi(argv[++k]);
    else {
      std::fprintf(stderr, "usage: allreduce_bench [--preset cpu|paper] [--reps N] [--port P]\n");
      std::exit(2);
    }
  }
  return o;
}

}  // namespace

int main(int argc, char** argv) {
  Options o = parse(argc, argv);
  if (o.port == 0) o.port = 40000 + static_cast<int>(::getpid() % 20000);
  const pid_t child = fork();  // rank 1; this process is rank 0 (forked before torch starts threads)
  if (child < 0) {
    std::perror("allreduce_bench: fork");
    return 1;
  }
  const int rank = child == 0 ? 1 : 0;
  int rc = 1;
  try {
    const auto floats = static_cast<std::int64_t>(
        cp::Predictor::untrained(cp::make_config(cp::ModelKind::Catf, o.preset)).parameters());
    rc = run_rank(rank, o, floats);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "allreduce_bench: rank %d: %s\n", rank, e.what());
  }
  if (child == 0) std::_Exit(rc);
  int status = 0;
  waitpid(child, &status, 0);
  return rc == 0 && WIFEXITED(status) && WEXITSTATUS(status) == 0 ? 0 : 1;
}
