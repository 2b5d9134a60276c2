// catf train as ranks of a c10d/Gloo group on 127.0.0.1, as users start them: the same weights
// as one process, resuming across ranks, clean failures without a peer; catf model-info.
#include <gtest/gtest.h>

#include <cstdlib>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "test_support.h"

namespace {

namespace fs = std::filesystem;
using catf::test::json_value;

// A small town, 20 steps of the global batch 32, no dropout: seconds per run.
// A resumed run keeps its dropout (kResume).
const std::string kResume = "train --town-duration 120 --town-vehicles 30 --batch 32 --epochs 3 --val-limit 64 --quiet --json";
const std::string kTrain = kResume + " --dropout 0";

// A port of this test process's own, so that suites running side by side do not meet.
int port(int offset) { return 20000 + static_cast<int>(::getpid() % 20000) + offset; }

struct RankRuns {
  int status[2] = {-1, -1};
  std::string err[2];
};

// Ranks 0 and 1 of a world of 2 at once, each with one libtorch thread, writing dir/OUT.
RankRuns two_ranks(const fs::path& dir, const std::string& args, int master_port) {
  std::string line;
  for (int r = 0; r < 2; ++r) {
    const std::string p = (dir / ("rank" + std::to_string(r))).string();
    line += "(" + catf::test::bin_path("catf") + " " + args + " --threads 1 --world-size 2 --rank " + std::to_string(r) +
            " --master 127.0.0.1:" + std::to_string(master_port) + " > " + p + ".out 2> " + p + ".err; echo $? > " + p +
            ".rc) & ";
  }
  catf::test::run_command("OMP_WAIT_POLICY=PASSIVE sh -c '" + line + "wait'");
  RankRuns runs;
  for (int r = 0; r < 2; ++r) {
    const fs::path p = dir / ("rank" + std::to_string(r));
    const std::string rc = catf::test::read_text(p.string() + ".rc");
    runs.status[r] = rc.empty() ? -1 : std::stoi(rc);
    runs.err[r] = catf::test::read_text(p.string() + ".err");
  }
  return runs;
}

double param_l2(const fs::path& model) {
  const catf::test::CliRun info = catf::test::run_catf("model-info " + model.string() + " --json");
  EXPECT_EQ(info.status, 0) << info.err;
  return json_value(info.out, "param_l2");
}

TEST(CliDistributed, TwoRanksEndWithTheWeightsOfOneProcess) {
  const fs::path dir = catf::test::temp_dir("dist_same");
  // One process of two copies (one per thread): the same shares of each batch as two ranks.
  const catf::test::CliRun one = catf::test::run_command(
      "OMP_WAIT_POLICY=PASSIVE " + catf::test::bin_path("catf") + " " + kTrain + " --max-steps 20 --threads 2 --out " +
      (dir / "one.catf").string());
  ASSERT_EQ(one.status, 0) << one.err;
  const RankRuns two = two_ranks(dir, kTrain + " --max-steps 20 --out " + (dir / "two.catf").string(), port(0));
  ASSERT_EQ(two.status[0], 0) << two.err[0];
  ASSERT_EQ(two.status[1], 0) << two.err[1];
  const double a = param_l2(dir / "one.catf"), b = param_l2(dir / "two.catf");
  EXPECT_GT(a, 0.0);
  EXPECT_NEAR(b, a, 1e-4 * a);
  // Rank 0 alone writes the files; each rank prints its own --json line.
  EXPECT_TRUE(fs::exists(dir / "two.catf.resume"));
  const std::string rank0 = catf::test::read_text(dir / "rank0.out"), rank1 = catf::test::read_text(dir / "rank1.out");
  EXPECT_EQ(json_value(rank0, "rank"), 0.0);
  EXPECT_EQ(json_value(rank1, "rank"), 1.0);
  EXPECT_EQ(json_value(rank0, "steps"), 20.0);
  EXPECT_EQ(json_value(rank1, "steps"), 20.0);
  // The all-reduce's time: part of a rank's training time (each its own), none in one process.
  EXPECT_GT(json_value(rank0, "allreduce_seconds"), 0.0);
  EXPECT_GT(json_value(rank1, "allreduce_seconds"), 0.0);
  EXPECT_LT(json_value(rank0, "allreduce_seconds"), json_value(rank0, "train_seconds"));
  EXPECT_EQ(json_value(one.out, "allreduce_seconds"), 0.0);
  // 20 steps, then nothing more (the epoch it cut counts).
  EXPECT_EQ(json_value(catf::test::read_text(dir / "rank0.out"), "last_epoch"), json_value(one.out, "last_epoch"));
  // By default the gradients go in one all-reduce after the backward pass. Many small buckets
  // sent during it change when they travel, not what arrives: the same weights.
  EXPECT_EQ(json_value(rank0, "allreduce_buckets"), 1.0);
  EXPECT_EQ(json_value(rank0, "allreduce_overlapped"), 0.0);
  EXPECT_EQ(json_value(one.out, "allreduce_buckets"), 0.0);
  const RankRuns small = two_ranks(dir, kTrain + " --max-steps 20 --bucket-mb 0.01 --out " + (dir / "small.catf").string(), port(6));
  ASSERT_EQ(small.status[0] + small.status[1], 0) << small.err[0] << small.err[1];
  const std::string small0 = catf::test::read_text(dir / "rank0.out");
  EXPECT_GT(json_value(small0, "allreduce_buckets"), 10.0);
  EXPECT_GT(json_value(small0, "allreduce_overlapped"), 0.5);  // one copy a rank: most leave before the end
  EXPECT_NEAR(param_l2(dir / "small.catf"), a, 1e-4 * a);
  // Resuming across ranks: 10 steps, then --resume to 20, on both ranks, and as one process.
  const std::string out1 = " --out " + (dir / "one_r.catf").string(), out2 = " --out " + (dir / "two_r.catf").string();
  ASSERT_EQ(catf::test::run_command("OMP_WAIT_POLICY=PASSIVE " + catf::test::bin_path("catf") + " " + kTrain +
                                    " --max-steps 10 --threads 2" + out1).status, 0);
  ASSERT_EQ(catf::test::run_command("OMP_WAIT_POLICY=PASSIVE " + catf::test::bin_path("catf") + " " + kResume +
                                    " --max-steps 20 --threads 2 --resume" + out1).status, 0);
  RankRuns first = two_ranks(dir, kTrain + " --max-steps 10" + out2, port(1));
  ASSERT_EQ(first.status[0] + first.status[1], 0) << first.err[0] << first.err[1];
  RankRuns resumed = two_ranks(dir, kResume + " --max-steps 20 --resume" + out2, port(2));
  ASSERT_EQ(resumed.status[0], 0) << resumed.err[0];
  ASSERT_EQ(resumed.status[1], 0) << resumed.err[1];
  EXPECT_NE(catf::test::read_text(dir / "rank0.out").find("\"resumed\":true"), std::string::npos) << catf::test::read_text(dir / "rank0.out");
  const double c = param_l2(dir / "one_r.catf"), d = param_l2(dir / "two_r.catf");
  EXPECT_NEAR(d, c, 1e-4 * c);
  fs::remove_all(dir);
}

TEST(CliDistributed, AMissingPeerEndsTheRankWithAClearError) {
  const fs::path dir = catf::test::temp_dir("dist_missing");
  const std::string out = " --max-steps 5 --threads 1 --dist-timeout 2 --out " + (dir / "m.catf").string();
  // Rank 1 without a master; rank 0 without rank 1.
  const catf::test::CliRun lone1 = catf::test::run_catf(kTrain + out + " --world-size 2 --rank 1 --master 127.0.0.1:" +
                                                        std::to_string(port(3)));
  EXPECT_EQ(lone1.status, 1);
  EXPECT_NE(lone1.err.find("rank 1 of 2: rank 0 was not reachable at 127.0.0.1:"), std::string::npos) << lone1.err;
  const catf::test::CliRun lone0 = catf::test::run_catf(kTrain + out + " --world-size 2 --rank 0 --master 127.0.0.1:" +
                                                        std::to_string(port(4)));
  EXPECT_EQ(lone0.status, 1);
  EXPECT_NE(lone0.err.find("rank 0 of 2: the other ranks did not all join"), std::string::npos) << lone0.err;
  EXPECT_FALSE(fs::exists(dir / "m.catf"));
  // --resume without a checkpoint: rank 0 says so and stops before the rendezvous; rank 1, which
  // has no file to read, gives up on rank 0 within its timeout.
  const RankRuns none = two_ranks(dir, kResume + " --resume --dist-timeout 3 --out " + (dir / "none.catf").string(), port(5));
  EXPECT_EQ(none.status[0], 1);
  EXPECT_EQ(none.status[1], 1);
  EXPECT_NE(none.err[0].find("none.catf.resume"), std::string::npos) << none.err[0];
  EXPECT_NE(none.err[1].find("rank 0 was not reachable"), std::string::npos) << none.err[1];
  // Usage: ranks outside the world, a master without a port, rank or bucket flags without a world,
  // a negative bucket.
  EXPECT_EQ(catf::test::run_catf(kTrain + " --world-size 2 --rank 2").status, 2);
  EXPECT_EQ(catf::test::run_catf(kTrain + " --world-size 2 --rank 0 --master localhost").status, 2);
  EXPECT_EQ(catf::test::run_catf(kTrain + " --rank 1").status, 2);
  EXPECT_EQ(catf::test::run_catf(kTrain + " --bucket-mb 1").status, 2);
  EXPECT_EQ(catf::test::run_catf(kTrain + " --world-size 2 --bucket-mb -1").status, 2);
  EXPECT_EQ(catf::test::run_catf(kTrain + " --max-steps -1").status, 2);
  EXPECT_EQ(catf::test::run_command("WORLD_SIZE=x " + catf::test::bin_path("catf") + " " + kTrain).status, 2);
  fs::remove_all(dir);
}

TEST(CliModelInfo, KindPresetParametersNormAndChecksum) {
  const catf::test::CliRun info = catf::test::run_catf("model-info catf_cpu --json");
  ASSERT_EQ(info.status, 0) << info.err;
  EXPECT_NE(info.out.find("\"kind\":\"catf\""), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("\"preset\":\"cpu\""), std::string::npos);
  EXPECT_GT(json_value(info.out, "parameters"), 100000);
  EXPECT_GT(json_value(info.out, "param_l2"), 0.0);
  const std::size_t at = info.out.find("\"checksum\":\"");
  ASSERT_NE(at, std::string::npos);
  EXPECT_EQ(info.out.find('"', at + 12) - (at + 12), 16u);  // 16 hex digits
  // Eq. 9's learned weights: two positive numbers that training moved away from 1; none for an ensemble.
  const std::size_t w = info.out.find("\"loss_weights\":[");
  ASSERT_NE(w, std::string::npos) << info.out;
  char* end = nullptr;
  const double w_c = std::strtod(info.out.c_str() + w + 16, &end);
  ASSERT_EQ(*end, ',') << info.out;
  const double w_o = std::strtod(end + 1, &end);
  ASSERT_EQ(*end, ']') << info.out;
  EXPECT_GT(w_c, 0.0);
  EXPECT_GT(w_o, 0.0);
  EXPECT_NE(w_o, 1.0);
  const catf::test::CliRun ensemble = catf::test::run_catf("model-info catf_cpu_ensemble --json");
  ASSERT_EQ(ensemble.status, 0) << ensemble.err;
  EXPECT_NE(ensemble.out.find("\"loss_weights\":[]"), std::string::npos) << ensemble.out;
  // A damaged file is refused, naming it.
  const fs::path dir = catf::test::temp_dir("model_info");
  const fs::path bad = dir / "bad.catf";
  fs::copy_file(catf::test::source_path("data/models/catf_town_cpu.catf"), bad);
  {
    std::fstream f(bad, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(200);
    f.put('\x7f');
  }
  const catf::test::CliRun damaged = catf::test::run_catf("model-info " + bad.string());
  EXPECT_EQ(damaged.status, 1);
  EXPECT_NE(damaged.err.find(bad.string()), std::string::npos) << damaged.err;
  EXPECT_EQ(catf::test::run_catf("model-info").status, 2);
  fs::remove_all(dir);
}

}  // namespace
