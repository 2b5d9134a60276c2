// Training killed at any moment (SIGKILL: no chance to clean up, possibly in the middle of a
// checkpoint write) loses at most the epoch in progress: the resume file on disk always loads,
// and `catf train --resume` carries on from the last saved epoch.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <thread>

#include "catf/predictor/predictor.h"
#include "test_support.h"

namespace fs = std::filesystem;

namespace {

// Starts catf with the arguments; returns its pid.
pid_t spawn_catf(const std::vector<std::string>& args, const fs::path& log) {
  const pid_t pid = fork();
  if (pid == 0) {
    const std::string bin = catf::test::bin_path("catf");
    std::vector<char*> argv = {const_cast<char*>(bin.c_str())};
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    FILE* out = std::freopen(log.c_str(), "w", stderr);
    (void)out;
    execv(bin.c_str(), argv.data());
    _exit(127);
  }
  return pid;
}

int epochs_in(const fs::path& resume) {
  const catf::predictor::ModelInfo info = catf::predictor::read_model_info(resume.string());  // throws if corrupted
  const std::string key = "\"epochs\":";
  const std::size_t at = info.trained.find(key);
  return at == std::string::npos ? -1 : std::atoi(info.trained.c_str() + at + key.size());
}

TEST(CrashSafety, KilledTrainingResumesFromTheLastSavedEpoch) {
  const fs::path dir = catf::test::temp_dir("crash");
  const catf::test::CliRun town = catf::test::run_catf("generate --seed 3 --duration 90 --out " + (dir / "town").string());
  ASSERT_EQ(town.status, 0) << town.err;
  const std::string model = (dir / "m.catf").string();
  const std::vector<std::string> train = {"train", "--map", (dir / "town/map.geojson").string(), "--tracks",
                                          (dir / "town/tracks.csv").string(), "--epochs", "40", "--batch", "16",
                                          "--max-samples", "96", "--val-limit", "32", "--quiet", "--out", model};
  const fs::path resume = model + ".resume";
  // Kill three times at different moments after at least one epoch was saved, resuming each time.
  int saved = 0;
  for (int round = 0; round < 3; ++round) {
    std::vector<std::string> args = train;
    if (round > 0) args.push_back("--resume");
    const pid_t pid = spawn_catf(args, dir / ("log" + std::to_string(round)));
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    auto mtime = fs::exists(resume) ? fs::last_write_time(resume) : fs::file_time_type{};
    bool saved_one = false;
    while (!saved_one && std::chrono::steady_clock::now() < deadline) {
      saved_one = fs::exists(resume) && fs::last_write_time(resume) != mtime;  // a new epoch was saved
      if (!saved_one) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    if (!saved_one) ::kill(pid, SIGKILL);
    ASSERT_TRUE(saved_one) << "round " << round << " saved no epoch within 120 s";
    std::this_thread::sleep_for(std::chrono::milliseconds(137 * round));  // somewhere in the next epoch
    ::kill(pid, SIGKILL);
    int status = 0;
    ::waitpid(pid, &status, 0);
    ASSERT_TRUE(fs::exists(resume)) << "no epoch was saved in round " << round;
    const int now = epochs_in(resume);  // must load: never a half-written file
    EXPECT_GT(now, saved) << "round " << round << ": the resumed run saved no new epoch";
    saved = now;
  }
  const catf::test::CliRun finish = catf::test::run_catf(
      "train --map " + (dir / "town/map.geojson").string() + " --tracks " + (dir / "town/tracks.csv").string() +
      " --epochs " + std::to_string(saved + 1) + " --batch 16 --max-samples 96 --val-limit 32 --quiet --resume --json --out " +
      model);
  ASSERT_EQ(finish.status, 0) << finish.err;
  EXPECT_NE(finish.out.find("\"resumed\":true"), std::string::npos) << finish.out;
  EXPECT_NE(finish.out.find("\"last_epoch\":" + std::to_string(saved + 1)), std::string::npos) << finish.out;
  EXPECT_NO_THROW(catf::predictor::Predictor::load(model));
  fs::remove_all(dir);
}

}  // namespace
