// Every command's help, as a user asks for it: catf CMD --help, catf CMD -h, catf help CMD.
#include <gtest/gtest.h>

#include <cctype>
#include <filesystem>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "test_support.h"

namespace {

using catf::test::CliRun;
using catf::test::run_catf;

const std::vector<std::string> kCommands = {"query", "map-info", "index", "offroad-rate", "metrics", "filter",
                                            "dataset stats", "render", "generate", "train", "predict", "eval",
                                            "calibrate", "ensemble", "model-info", "demo"};

TEST(CliHelp, EveryCommandExplainsItselfAndExitsZero) {
  for (const std::string& command : kCommands) {
    SCOPED_TRACE(command);
    for (const std::string& ask : {command + " --help", command + " -h", "help " + command}) {
      const CliRun r = run_catf(ask);
      EXPECT_EQ(r.status, 0) << ask << ": " << r.err;
      EXPECT_NE(r.out.find("usage: catf " + command), std::string::npos) << ask << ": " << r.out;
      EXPECT_NE(r.out.find("example:\n  catf " + command.substr(0, command.find(' '))), std::string::npos) << r.out;
      EXPECT_NE(r.out.find("  --"), std::string::npos) << "no flags listed: " << r.out;
    }
  }
  // The defaults are in the help.
  EXPECT_NE(run_catf("offroad-rate --help").out.find("(default 3)"), std::string::npos);
  EXPECT_NE(run_catf("predict --help").out.find("default catf_cpu"), std::string::npos);
  EXPECT_NE(run_catf("train --help").out.find("--data MANIFEST"), std::string::npos);
  for (const std::string& command : {"train", "eval", "predict"}) {
    const std::string help = run_catf(command + " --help").out;
    EXPECT_NE(help.find("--history S"), std::string::npos) << command;
    EXPECT_NE(help.find("--future S"), std::string::npos) << command;
  }
}

// Whether text names the flag or key as a whole word (--frame, not --frames; agents, not agents_per_s).
bool mentions(const std::string& text, const std::string& name) {
  const auto inside = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_'; };
  for (std::size_t at = text.find(name); at != std::string::npos; at = text.find(name, at + 1)) {
    const std::size_t end = at + name.size();
    if ((at == 0 || !inside(text[at - 1])) && (end == text.size() || !inside(text[end]))) return true;
  }
  return false;
}

// docs/cli.md, the reference the help points to.
std::string cli_reference() {
  const std::string docs = catf::test::read_text(catf::test::source_path("docs/cli.md"));
  EXPECT_FALSE(docs.empty()) << "docs/cli.md";
  return docs;
}

// docs/cli.md is where "Every flag in detail" points: each flag a command's help lists is there.
TEST(CliHelp, EveryListedFlagIsInTheReference) {
  const std::string docs = cli_reference();
  const std::regex flag_line("^  (--[a-z][a-z0-9-]*)");
  for (const std::string& command : kCommands) {
    std::istringstream help(run_catf(command + " --help").out);
    std::size_t flags = 0;
    for (std::string line; std::getline(help, line);) {
      std::smatch m;
      if (!std::regex_search(line, m, flag_line)) continue;
      ++flags;
      EXPECT_TRUE(mentions(docs, m[1].str())) << "catf " << command << " " << m[1] << ": not in docs/cli.md";
    }
    EXPECT_GT(flags, 0u) << command;
  }
}

// Users' scripts read the --json keys: every top-level key a command prints is in docs/cli.md.
TEST(CliHelp, EveryJsonKeyIsInTheReference) {
  const std::string docs = cli_reference();
  const auto dir = catf::test::temp_dir("json_keys");
  const std::string map = catf::test::source_path("data/maps/demo_town.geojson");
  const std::string tracks = (dir / "tracks.csv").string(), pred = (dir / "pred.csv").string();
  const std::string truth = (dir / "truth.csv").string(), points = (dir / "points.csv").string();
  catf::test::write_text(tracks, catf::test::demo_road_tracks(40, 2));
  catf::test::write_text(pred, "scene_id,agent_id,mode,confidence,step,x,y\ns,a,0,0.7,1,20,1\ns,a,0,0.7,2,22,1\n"
                               "s,a,1,0.3,1,20,1\ns,a,1,0.3,2,20,9\n");
  catf::test::write_text(truth, "scene_id,agent_id,step,x,y,avail\ns,a,1,20,1,1\ns,a,2,21,1,1\n");
  catf::test::write_text(points, "x,y\n0,0\n0,40\n");
  const std::string on_map = " --map " + map;
  for (const std::string& command :
       {"query" + on_map + " --points " + points, "map-info" + on_map, "offroad-rate" + on_map + " --pred " + pred,
        "metrics" + on_map + " --pred " + pred + " --truth " + truth,
        "filter" + on_map + " --pred " + pred + " --out " + (dir / "filtered.csv").string(), "dataset stats --tracks " + tracks,
        "generate --out " + (dir / "town").string() + " --duration 5 --vehicles 5 --grid 2x2",
        "predict" + on_map + " --tracks " + tracks + " --out " + (dir / "predicted.csv").string(),
        std::string("model-info catf_cpu")}) {
    SCOPED_TRACE(command);
    const CliRun r = run_catf(command + " --json");
    ASSERT_EQ(r.status, 0) << r.err;
    const nlohmann::json j = catf::test::parse_json(r.out);
    ASSERT_TRUE(j.is_object()) << r.out;
    for (const auto& item : j.items()) {  // waypoints_3 may stand as waypoints_K
      const std::string key = item.key(), per_k = std::regex_replace(key, std::regex("_[0-9]+$"), "_K");
      EXPECT_TRUE(mentions(docs, key) || mentions(docs, per_k)) << key << ": not in docs/cli.md";
    }
  }
  std::filesystem::remove_all(dir);
}

// A flag's value that the library refuses is still the user's mistake: exit 2, the flag's words.
TEST(CliHelp, BadFlagValuesAreUsageErrors) {
  const std::string map = catf::test::source_path("data/maps/demo_town.geojson");
  const std::vector<std::string> commands = {"map-info --map " + map + " --format shapefile",
                                             "dataset stats --tracks " + map + " --tracks-format parquet", "train --dropout 2 --max-steps 1",
                                             "train --activation tanhh"};
  for (const std::string& command : commands) {
    SCOPED_TRACE(command);
    const CliRun r = run_catf(command);
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_NE(r.err.find("--help"), std::string::npos) << r.err;
  }
}

TEST(CliHelp, OverviewVersionAndUnknowns) {
  CliRun r = run_catf("--help");
  EXPECT_EQ(r.status, 0);
  for (const std::string& command : kCommands) EXPECT_NE(r.out.find("  " + command + " "), std::string::npos) << command;
  r = run_catf("");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("usage: catf COMMAND"), std::string::npos);
  r = run_catf("--version");
  EXPECT_EQ(r.status, 0);
  EXPECT_EQ(r.out.rfind("catf ", 0), 0u) << r.out;
  r = run_catf("frobnicate");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("unknown command 'frobnicate'"), std::string::npos) << r.err;
  r = run_catf("help frobnicate");
  EXPECT_EQ(r.status, 2);
  // Unknown flags still exit 2 naming the flag, in both executables.
  for (const std::string& command : {"query", "eval"}) {
    r = run_catf(command + " --frobnicate");
    EXPECT_EQ(r.status, 2) << command;
    EXPECT_NE(r.err.find("'--frobnicate'"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("catf " + command + " --help"), std::string::npos) << r.err;
  }
}

}  // namespace
