// Inference throughput and peak memory of CATF and CATF_l (linear attention) for both presets
// at 1 s, 3 s and 10 s of history (11, 31 and 101 encoder tokens), one JSON line per
// configuration, then one line per preset and history comparing the two with the paper's claim
// (CATF_l 1.6x faster, 1.8x less memory). Each configuration runs in its own process (this
// program re-executed with --one), so its peak resident memory (VmHWM) is its own.
//
//   predictor_bench [--quick] [--threads N] [--agents-cpu N] [--agents-paper N] [--preset cpu|paper]
//   predictor_bench --model NAME|FILE [--threads N] [--agents-cpu N]
// --quick: 32 agents for the cpu preset, 2 for the paper preset at 1 s only (a smoke test).
// --model: a trained model as it ships (its decoder's hypotheses, mode selection by coverage,
// stay hypotheses and calibrated confidences) against the untrained cpu preset of the same
// history in the same run: does what a model file adds cost inference time?
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "catf/predictor/predictor.h"
#include "support/page_faults.h"

extern char** environ;

namespace {

namespace cp = catf::predictor;

// Peak and current resident memory of this process, MiB (/proc/self/status).
double status_mib(const char* key) {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind(key, 0) == 0) return std::strtod(line.c_str() + std::strlen(key), nullptr) / 1024.0;
  return NAN;
}

cp::Features random_features(const cp::FeatureSpec& spec, std::size_t n) {
  cp::Features f{spec};
  std::mt19937 rng(7);
  std::normal_distribution<float> g(0.0f, 1.0f);
  const int T = spec.tokens();
  for (std::size_t i = 0; i < n; ++i) {
    // Every second agent stands still, as many do in traffic (a shipped model's stay hypothesis
    // then joins their choice of outputs).
    const float v = i % 2 ? 0.0f : 5.0f + 5.0f * std::abs(g(rng));
    for (int k = 0; k < T; ++k) {
      const float t = 0.1f * static_cast<float>(k - (T - 1));
      f.history.insert(f.history.end(), {v * t, 0.1f * g(rng), v, 0.1f * g(rng), 0.0f, 1.0f, 1.0f});
    }
    for (std::size_t b = 0; b < f.raster_bytes(); ++b) f.raster.push_back(static_cast<std::uint8_t>(rng() & 0xff));
    f.pose.insert(f.pose.end(), {0.0, 0.0, 0.0});
    f.map_id.push_back(0);
    f.scene_id.push_back("bench");
    f.agent_id.push_back(std::to_string(i));
    f.frame_id.push_back(0);
    ++f.count;
  }
  return f;
}

// A model file (kind "model=NAME|FILE": a bundled model's name or a path) or an untrained preset.
cp::Predictor make_model(const std::string& preset, const std::string& kind, int history) {
  if (kind.rfind("model=", 0) == 0) {
    return cp::Predictor::load(cp::model_path(kind.substr(6)));
  }
  cp::ModelConfig c = cp::make_config(cp::parse_kind(kind), preset);
  c.history = history;
  return cp::Predictor::untrained(c, 1);
}

// One configuration, in this process: prints its JSON line.
int run_one(const std::string& preset, const std::string& kind, int history, std::size_t agents, int threads,
            int repeats) {
  cp::tune_allocator();
  cp::flush_denormals();
  cp::set_threads(threads);
  const double base_hwm = status_mib("VmHWM:"), base_rss = status_mib("VmRSS:");
  const cp::Predictor model = make_model(preset, kind, history);
  const cp::ModelConfig c = model.config();
  const cp::Features f = random_features(model.feature_spec(), agents);
  const double ready_rss = status_mib("VmRSS:");
  std::vector<float> xy, conf;
  const std::size_t batch = std::min<std::size_t>(agents, preset == "paper" ? 16 : 256);
  model.predict_agent_frame(random_features(model.feature_spec(), batch), xy, conf, batch);  // warm-up: one batch
  std::vector<double> times;
  // Page faults in the timed passes: pages the allocator gave back and took again, so a hot
  // path that reuses its memory has about none.
  const double faults_before = catf::bench::page_faults();
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    model.predict_agent_frame(f, xy, conf, batch);
    times.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  const double faults_per_agent = (catf::bench::page_faults() - faults_before) / (static_cast<double>(repeats) * agents);
  double best = times[0];
  for (double t : times) best = std::min(best, t);
  const double peak = status_mib("VmHWM:");
  std::printf("{\"preset\":\"%s\",\"kind\":\"%s\",\"history_s\":%.1f,\"tokens\":%d,\"linear_p\":%d,\"agents\":%zu,"
              "\"batch\":%zu,\"threads\":%d,\"hypotheses\":%d,\"steps\":%d,\"parameters\":%zu,\"agents_per_s\":%.2f,"
              "\"ms_per_agent\":%.4f,\"page_faults_per_agent\":%.2f,\"peak_rss_mib\":%.1f,\"inference_peak_mib\":%.1f,\"baseline_rss_mib\":%.1f,"
              "\"omp_wait_policy\":\"%s\"}\n",
              preset.c_str(), kind.c_str(), c.history * c.dt, c.tokens(), kind == "catf_l" ? c.linear_p : 0, agents, batch,
              threads, c.hypotheses(), c.future, model.parameters(), agents / best, 1000.0 * best / agents, faults_per_agent, peak,
              peak - ready_rss, std::max(base_hwm, base_rss), std::getenv("OMP_WAIT_POLICY") ? std::getenv("OMP_WAIT_POLICY") : "");
  std::fflush(stdout);
  return 0;
}

double field(const std::string& line, const std::string& key) {
  const std::string needle = "\"" + key + "\":";
  const std::size_t at = line.find(needle);
  return at == std::string::npos ? NAN : std::strtod(line.c_str() + at + needle.size(), nullptr);
}

// Runs this program with --one ... and returns its JSON line.
std::string spawn_one(const char* self, const std::vector<std::string>& args) {
  int fds[2];
  if (pipe(fds) != 0) return "";
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, fds[1], 1);
  posix_spawn_file_actions_addclose(&actions, fds[0]);
  std::vector<std::string> all{self, "--one"};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, "/proc/self/exe", &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  close(fds[1]);
  std::string out;
  char buf[4096];
  ssize_t n;
  while ((n = read(fds[0], buf, sizeof buf)) > 0) out.append(buf, static_cast<std::size_t>(n));
  close(fds[0]);
  int status = 0;
  if (rc == 0) waitpid(pid, &status, 0);
  if (rc != 0 || !WIFEXITED(status) || WEXITSTATUS(status) != 0) return "";
  while (!out.empty() && out.back() == '\n') out.pop_back();
  return out;
}

// --model: the model and the untrained cpu preset CATF at its history, then a comparison line.
int run_model_against_preset(const char* self, const std::string& model, std::size_t agents, int threads, int repeats) {
  const int history = make_model("cpu", "model=" + model, 0).config().history;
  std::map<std::string, std::string> lines;
  for (const std::string& kind : {std::string("catf"), "model=" + model}) {
    const std::string line = spawn_one(self, {"cpu", kind, std::to_string(history), std::to_string(agents),
                                              std::to_string(threads), std::to_string(repeats)});
    if (line.empty()) {
      std::fprintf(stderr, "predictor_bench: the %s run failed\n", kind.c_str());
      return 1;
    }
    std::printf("%s\n", line.c_str());
    lines[kind == "catf" ? "preset" : "model"] = line;
  }
  std::printf("{\"compare\":\"model_vs_preset\",\"model\":\"%s\",\"history_s\":%.1f,\"speed_ratio\":%.3f}\n", model.c_str(),
              history * 0.1, field(lines["model"], "agents_per_s") / field(lines["preset"], "agents_per_s"));
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    if (argc >= 2 && std::string(argv[1]) == "--one") {
      if (argc != 8) return 2;  // --one PRESET KIND HISTORY AGENTS THREADS REPEATS
      return run_one(argv[2], argv[3], std::atoi(argv[4]), std::strtoul(argv[5], nullptr, 10), std::atoi(argv[6]),
                     std::atoi(argv[7]));
    }
    // The children's libgomp reads this at start-up: waiting threads sleep instead of spinning, so
    // a second thread does not stall every op when another process holds the other core.
    setenv("OMP_WAIT_POLICY", "PASSIVE", 0);
    bool quick = false;
    int threads = 2;
    std::size_t agents_cpu = 1024, agents_paper = 16;
    std::vector<std::string> presets{"cpu", "paper"};
    std::string model;
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      const auto value = [&] {
        if (i + 1 >= argc) {
          std::fprintf(stderr, "predictor_bench: %s needs a value\n", a.c_str());
          std::exit(2);
        }
        return std::string(argv[++i]);
      };
      if (a == "--quick") quick = true;
      else if (a == "--threads") threads = std::atoi(value().c_str());
      else if (a == "--agents-cpu") agents_cpu = std::strtoul(value().c_str(), nullptr, 10);
      else if (a == "--agents-paper") agents_paper = std::strtoul(value().c_str(), nullptr, 10);
      else if (a == "--preset") presets = {value()};
      else if (a == "--model") model = value();
      else {
        std::fprintf(stderr, "usage: predictor_bench [--quick] [--threads N] [--agents-cpu N] [--agents-paper N] [--preset P] [--model NAME|FILE]\n");
        return 2;
      }
    }
    // The smoke run: few agents, and the paper preset only at 1 s of history.
    if (quick) agents_cpu = 32, agents_paper = 2;
    const int repeats = quick ? 1 : 2;
    if (!model.empty()) return run_model_against_preset(argv[0], model, agents_cpu, threads, repeats);
    bool ok = true;
    for (const std::string& preset : presets)
      for (int history : {10, 30, 100}) {
        if (quick && preset == "paper" && history != 10) continue;
        std::map<std::string, std::string> lines;
        for (const char* kind : {"catf", "catf_l"}) {
          const std::size_t agents = preset == "paper" ? agents_paper : agents_cpu;
          const std::string line = spawn_one(argv[0], {preset, kind, std::to_string(history), std::to_string(agents),
                                                       std::to_string(threads), std::to_string(repeats)});
          if (line.empty()) {
            std::fprintf(stderr, "predictor_bench: the %s %s history %d run failed\n", preset.c_str(), kind, history);
            ok = false;
            continue;
          }
          std::printf("%s\n", line.c_str());
          std::fflush(stdout);
          lines[kind] = line;
        }
        if (lines.size() != 2) continue;
        const double speed = field(lines["catf_l"], "agents_per_s") / field(lines["catf"], "agents_per_s");
        const double memory = field(lines["catf"], "inference_peak_mib") / field(lines["catf_l"], "inference_peak_mib");
        std::printf("{\"compare\":\"catf_l_vs_catf\",\"preset\":\"%s\",\"history_s\":%.1f,\"tokens\":%d,"
                    "\"speedup\":%.3f,\"memory_ratio\":%.3f,\"paper_speedup\":1.6,\"paper_memory_ratio\":1.8,"
                    "\"reaches_paper_speed\":%s,\"reaches_paper_memory\":%s}\n",
                    preset.c_str(), history * 0.1, history + 1, speed, memory, speed >= 1.6 ? "true" : "false",
                    memory >= 1.8 ? "true" : "false");
        std::fflush(stdout);
      }
    return ok ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "predictor_bench: %s\n", e.what());
    return 1;
  }
}
