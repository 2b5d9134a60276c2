// catf view: the page of a synthetic town with its tracks and predictions fetches nothing, and in
// headless Chromium (Debian's chromium, installed by scripts/setup.sh) it draws its agents
// without a script error and shows more than a blank canvas.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>

#include "catf/dataset/raster.h"
#include "test_support.h"

namespace {

using catf::test::run_catf;
using catf::test::run_command;

std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string chromium() {
  for (const char* name : {"chromium", "chromium-browser"})
    if (run_command(std::string("command -v ") + name).status == 0) return name;
  return "";
}

// The body's data-NAME attribute in a dumped DOM, or -1.
long body_attribute(const std::string& dom, const std::string& name) {
  std::smatch m;
  if (!std::regex_search(dom, m, std::regex("data-" + name + "=\"(-?[0-9]+)\""))) return -1;
  return std::stol(m[1]);
}

TEST(CliView, AnAgentTypeOfInvalidUtf8IsReplacedNotAnError) {
  const auto dir = catf::test::temp_dir("view_utf8");
  const std::string town = (dir / "town").string();
  ASSERT_EQ(run_catf("generate --out " + town + " --duration 10 --vehicles 3").status, 0);
  // Every agent's type (INTERACTION's agent_type column) becomes the bytes "car\xff".
  std::string text = read_text(town + "/tracks.csv");
  for (std::size_t at = text.find(",car,"); at != std::string::npos; at = text.find(",car,", at + 6)) text.replace(at, 5, ",car\xff,");
  const std::string tracks = (dir / "bad_type.csv").string();
  std::ofstream(tracks) << text;
  const std::string page = (dir / "view.html").string();
  const catf::test::CliRun view = run_catf("view --map " + town + "/map.geojson --tracks " + tracks + " --out " + page);
  ASSERT_EQ(view.status, 0) << view.err;
  EXPECT_NE(read_text(page).find("car\xef\xbf\xbd"), std::string::npos);  // U+FFFD
  std::filesystem::remove_all(dir);
}

TEST(CliView, APageOfTheTownDrawsItsAgentsOfflineInChromium) {
  const auto dir = catf::test::temp_dir("view");
  const std::string town = (dir / "town").string();
  ASSERT_EQ(run_catf("generate --out " + town + " --duration 30 --vehicles 20").status, 0);
  const std::string map = town + "/map.geojson", tracks = town + "/tracks.csv", pred = (dir / "pred.csv").string();
  const catf::test::CliRun predict = run_catf("predict --model cv --map " + map + " --tracks " + tracks + " --out " + pred);
  ASSERT_EQ(predict.status, 0) << predict.err;
  const std::string page = (dir / "view.html").string();
  const catf::test::CliRun view = run_catf("view --map " + map + " --tracks " + tracks + " --pred " + pred + " --out " + page);
  ASSERT_EQ(view.status, 0) << view.err;
  const std::string html = read_text(page);
  // Self-contained: no script, style or image from elsewhere.
  EXPECT_EQ(html.find("http://"), std::string::npos);
  EXPECT_EQ(html.find("https://"), std::string::npos);
  EXPECT_EQ(html.find("src="), std::string::npos);
  EXPECT_NE(html.find("\"polygons\":[{"), std::string::npos);
  EXPECT_EQ(run_catf("view --map " + map + " --out " + (dir / "x.html").string() + " --tracks " + tracks + " --scene nope").status, 2);

  const std::string browser = chromium();
  if (browser.empty()) GTEST_SKIP() << "chromium not found (scripts/setup.sh installs it): the page was not opened";
  const std::string flags = " --headless --no-sandbox --disable-gpu --disable-dev-shm-usage --no-first-run --hide-scrollbars"
                            " --user-data-dir=" + (dir / "profile").string() + " --window-size=900,700 --virtual-time-budget=3000 ";
  const catf::test::CliRun dom = run_command(browser + flags + "--dump-dom file://" + page);
  ASSERT_EQ(dom.status, 0) << dom.err;
  EXPECT_EQ(body_attribute(dom.out, "errors"), 0) << dom.out.substr(0, 400);
  EXPECT_GT(body_attribute(dom.out, "agents-drawn"), 0) << dom.out.substr(0, 400);
  const std::string shot = (dir / "shot.png").string();
  const catf::test::CliRun png = run_command(browser + flags + "--screenshot=" + shot + " file://" + page);
  ASSERT_EQ(png.status, 0) << png.err;
  const catf::dataset::Image image = catf::dataset::read_png(shot);
  std::set<int> colours;
  std::size_t green = 0;
  for (std::size_t i = 0; i + 2 < image.rgb.size(); i += 3) {
    const std::uint8_t r = image.rgb[i], g = image.rgb[i + 1], b = image.rgb[i + 2];
    colours.insert((r << 16) | (g << 8) | b);
    green += g > 180 && r < 80 && b < 80;  // the agents' boxes
  }
  EXPECT_GT(colours.size(), 20u) << "a blank page";
  EXPECT_GT(green, 20u) << "no agent drawn";
  std::filesystem::remove_all(dir);
}

}  // namespace
