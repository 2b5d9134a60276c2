// Helpers shared by the test suites: where the shared data and the built tools are.
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <iterator>

#include <nlohmann/json.hpp>

namespace catf::test {

// Runs f and expects it to throw an E (by default any std::exception) whose message contains every
// needle; no exception, or an exception of another type, fails the test.
template <class E = std::exception, class F>
void expect_error(F&& f, const std::vector<std::string>& needles) {
  try {
    f();
    ADD_FAILURE() << "no exception; expected one mentioning '" << (needles.empty() ? "" : needles.front()) << "'";
  } catch (const std::exception& e) {
    const std::string what = e.what();
    if (!dynamic_cast<const E*>(&e)) {
      ADD_FAILURE() << "an exception of another type: " << what;
      return;
    }
    for (const std::string& n : needles) EXPECT_NE(what.find(n), std::string::npos) << "'" << n << "' not in: " << what;
  }
}

// Path of a file under ../shared/data, or "" when it is absent.
inline std::string shared_data(const std::string& relative) {
  const std::filesystem::path p = std::filesystem::path(CATF_SHARED_DATA) / relative;
  return std::filesystem::exists(p) ? p.string() : std::string();
}

inline std::string source_path(const std::string& relative) {
  return (std::filesystem::path(CATF_SOURCE_DIR) / relative).string();
}

inline std::string bin_path(const std::string& name) {
  return (std::filesystem::path(CATF_BIN_DIR) / name).string();
}

// A fresh directory under the system temp dir, removed by the caller if wanted.
inline std::filesystem::path temp_dir(const std::string& name) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("catf_test_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

inline void write_text(const std::filesystem::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

// A whole file's bytes ("" if it cannot be opened).
inline std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// An INTERACTION CSV of `cars` cars driving east at 5 m/s on the demo town's main road (y = -2
// and 2), for `frames` frames at 10 Hz; car c starts at x = -100 + dx + 12 c.
inline std::string demo_road_tracks(int frames, int cars = 1, double dx = 0.0) {
  std::string out = "track_id,frame_id,timestamp_ms,agent_type,x,y,vx,vy,psi_rad,length,width\n";
  for (int c = 0; c < cars; ++c)
    for (int f = 1; f <= frames; ++f) {
      char row[160];
      std::snprintf(row, sizeof row, "%d,%d,%d,car,%.3f,%.1f,5,0,0,4.5,1.8\n", c + 1, f, f * 100,
                    -100.0 + dx + 12.0 * c + 0.5 * f, c % 2 ? 2.0 : -2.0);
      out += row;
    }
  return out;
}

// What a run of the built catf printed and how it ended.
struct CliRun {
  int status = -1;  // exit status, -1 if it did not exit normally
  std::string out, err;
};

// Runs a command line (quoted by the caller where needed), capturing stdout and stderr.
inline CliRun run_command(const std::string& command) {
  static int runs = 0;
  const std::filesystem::path dir = temp_dir("cli_run_" + std::to_string(++runs));
  const std::string err_path = (dir / "stderr").string();
  CliRun run;
  FILE* pipe = popen((command + " 2>" + err_path).c_str(), "r");
  char buffer[4096];
  std::size_t n;
  while ((n = fread(buffer, 1, sizeof(buffer), pipe)) > 0) run.out.append(buffer, n);
  const int status = pclose(pipe);
  run.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream err(err_path);
  run.err.assign(std::istreambuf_iterator<char>(err), {});
  std::filesystem::remove_all(dir);
  return run;
}

// Runs the built catf with `args` (shell words, quoted by the caller where needed).
inline CliRun run_catf(const std::string& args) { return run_command(bin_path("catf") + " " + args); }

}  // namespace catf::test

namespace catf::test {

// A command's JSON line, parsed; a failed check and an empty object when it is not JSON.
inline nlohmann::json parse_json(const std::string& text) {
  try {
    return nlohmann::json::parse(text);
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not JSON: " << text << " (" << e.what() << ")";
    return nlohmann::json::object();
  }
}

// The number at `key` of a JSON object, looked for at the top and then in nested objects; NaN
// when it is absent or not a number.
inline double json_number_at(const nlohmann::json& j, const std::string& key) {
  if (!j.is_object()) return std::nan("");
  if (const auto it = j.find(key); it != j.end()) return it->is_number() ? it->get<double>() : std::nan("");
  for (const auto& item : j.items()) {
    const double v = json_number_at(item.value(), key);
    if (!std::isnan(v)) return v;
  }
  return std::nan("");
}

// The same on a JSON line (parsed as JSON).
inline double json_value(const std::string& json, const std::string& key) { return json_number_at(parse_json(json), key); }

}  // namespace catf::test

// Skips the current test with a clear message when a shared data file is missing.
#define CATF_SHARED_OR_SKIP(var, relative)                                                \
  const std::string var = ::catf::test::shared_data(relative);                            \
  if (var.empty()) GTEST_SKIP() << "shared data " << relative << " not found beside the " \
                                << "checkout (../shared/data); skipping"
