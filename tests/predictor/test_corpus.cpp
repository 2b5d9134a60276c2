// Corpora of recordings: manifests, splits by whole file, the feature cache, weights and strides.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>

#include "catf/common/container.h"
#include "catf/predictor/corpus.h"
#include "feature_cache.h"
#include "test_support.h"

namespace cp = catf::predictor;
namespace fs = std::filesystem;

namespace {

const std::string kDemoMap = catf::test::source_path("data/maps/demo_town.geojson");

cp::FeatureSpec spec() {
  cp::FeatureSpec s;
  s.history = 10;
  s.future = 50;
  s.raster_size = 16;
  s.raster_resolution = 2.0;
  return s;
}

struct Files {
  fs::path dir;
  std::string manifest;
  explicit Files(int n, int frames = 80) : dir(catf::test::temp_dir("corpus")) {
    std::string text = "# a test corpus\n\n";
    for (int k = 0; k < n; ++k) {
      const std::string name = "rec_" + std::to_string(k) + ".csv";
      catf::test::write_text(dir / name, catf::test::demo_road_tracks(frames, 2 + k % 3, k));
      text += "  " + fs::relative(kDemoMap, dir).string() + "   " + name + "   # recording " + std::to_string(k) + "\n";
    }
    manifest = (dir / "corpus.txt").string();
    catf::test::write_text(manifest, text);
  }
  ~Files() { fs::remove_all(dir); }
};

}  // namespace

TEST(Corpus, ManifestPathsAreRelativeToItAndBadLinesNameTheLine) {
  const Files files(3);
  const std::vector<cp::RecordingFile> r = cp::read_manifest(files.manifest);
  ASSERT_EQ(r.size(), 3u);
  EXPECT_EQ(fs::canonical(r[0].map), fs::canonical(kDemoMap));
  EXPECT_EQ(fs::path(r[2].tracks).filename(), "rec_2.csv");
  EXPECT_EQ(r[1].key, "rec_1.csv");
  EXPECT_EQ(r[1].stride, 0);
  EXPECT_EQ(r[1].weight, 1);
  const std::string bad = (files.dir / "bad.txt").string();
  catf::test::write_text(bad, "# fine\n" + kDemoMap + " rec_0.csv stride=2 weight=3\n" + kDemoMap + "\n");
  catf::test::expect_error<catf::Error>([&] { cp::read_manifest(bad); }, {"bad.txt: line 3", "MAP TRACKS"});
  catf::test::write_text(bad, kDemoMap + " rec_0.csv speed=2\n");
  catf::test::expect_error<catf::Error>([&] { cp::read_manifest(bad); }, {"bad.txt: line 1", "speed=2"});
  catf::test::write_text(bad, kDemoMap + " nowhere.csv\n");
  catf::test::expect_error<catf::Error>([&] { cp::read_manifest(bad); }, {"bad.txt: line 1", "nowhere.csv", "does not exist"});
  catf::test::write_text(bad, "# nothing\n");
  catf::test::expect_error<catf::Error>([&] { cp::read_manifest(bad); }, {"bad.txt", "lists no recording"});
  catf::test::write_text(bad, kDemoMap + " rec_0.csv\n" + kDemoMap + " rec_1.csv\n" + kDemoMap + " ./rec_0.csv weight=2\n");
  catf::test::expect_error<catf::Error>([&] { cp::read_manifest(bad); },
                                        {"bad.txt: line 3", "rec_0.csv", "listed again (first on line 1)", "weight=W"});
  catf::test::write_text(bad, kDemoMap + " rec_0.csv stride=2 weight=3\n");
  EXPECT_EQ(cp::read_manifest(bad)[0].stride, 2);
  EXPECT_EQ(cp::read_manifest(bad)[0].weight, 3);
}

TEST(Corpus, WholeFilesGoToOneSplitAndTheCacheGivesTheSameFeatures) {
  const Files files(12);
  cp::CorpusOptions o;
  o.cache_dir = (files.dir / "cache").string();
  cp::Corpus built(cp::read_manifest(files.manifest), spec(), o);
  ASSERT_TRUE(built.split_by_file());
  EXPECT_EQ(built.maps().size(), 1u);  // twelve files, one map loaded once
  const cp::Features all = built.features(catf::dataset::Split::None);
  std::size_t sum = 0;
  std::map<catf::dataset::Split, std::set<std::string>> scenes;
  for (catf::dataset::Split s : {catf::dataset::Split::Train, catf::dataset::Split::Val, catf::dataset::Split::Test}) {
    const cp::Features f = built.features(s);
    sum += f.count;
    for (const std::string& id : f.scene_id) scenes[s].insert(id);
    EXPECT_GT(f.count, 0u);
  }
  EXPECT_EQ(sum, all.count);
  // No recording has samples in two splits.
  for (const std::string& id : scenes[catf::dataset::Split::Train]) {
    EXPECT_FALSE(scenes[catf::dataset::Split::Val].count(id)) << id;
    EXPECT_FALSE(scenes[catf::dataset::Split::Test].count(id)) << id;
  }
  EXPECT_EQ(built.cache_misses(), 12u);
  // A second corpus reads every file's features from the cache: the same bytes.
  cp::Corpus cached(cp::read_manifest(files.manifest), spec(), o);
  const cp::Features again = cached.features(catf::dataset::Split::None);
  EXPECT_EQ(cached.cache_hits(), 12u);
  EXPECT_EQ(cached.cache_misses(), 0u);
  EXPECT_EQ(again.count, all.count);
  EXPECT_EQ(again.history, all.history);
  EXPECT_EQ(again.raster, all.raster);
  EXPECT_EQ(again.future, all.future);
  EXPECT_EQ(again.scene_id, all.scene_id);
  EXPECT_EQ(again.agent_id, all.agent_id);
  EXPECT_FALSE(all.raster.empty());
  // A corrupted entry is rebuilt, with a warning, and gives the same features.
  for (const auto& e : fs::directory_iterator(o.cache_dir)) {
    const auto middle = static_cast<std::streamoff>(fs::file_size(e.path()) / 2);  // inside the rasters
    std::fstream f(e.path(), std::ios::in | std::ios::out | std::ios::binary);
    f.seekg(middle);
    const char byte = static_cast<char>(f.get());
    f.seekp(middle);
    f.put(static_cast<char>(byte ^ 0x5a));
  }
  std::vector<std::string> warnings;
  o.warn = [&](const std::string& w) { warnings.push_back(w); };
  cp::Corpus repaired(cp::read_manifest(files.manifest), spec(), o);
  EXPECT_EQ(repaired.features(catf::dataset::Split::None).history, all.history);
  EXPECT_EQ(repaired.cache_misses(), 12u);
  ASSERT_EQ(warnings.size(), 12u);
  EXPECT_NE(warnings[0].find("checksum mismatch"), std::string::npos) << warnings[0];
  // Another spec is another cache entry, not a wrong one.
  cp::FeatureSpec other = spec();
  other.raster_size = 0;
  cp::Corpus no_raster(cp::read_manifest(files.manifest), other, o);
  EXPECT_EQ(no_raster.features(catf::dataset::Split::None).count, all.count);
  EXPECT_EQ(no_raster.cache_misses(), 12u);
  // With the neighbours' states: another entry, which reads back the same.
  other.neighbours = true;
  cp::Corpus with_neighbours(cp::read_manifest(files.manifest), other, o);
  const cp::Features n = with_neighbours.features(catf::dataset::Split::None);
  EXPECT_EQ(with_neighbours.cache_misses(), 12u);
  ASSERT_EQ(n.neighbours.size(), n.history.size());
  EXPECT_GT(*std::max_element(n.neighbours.begin(), n.neighbours.end()), 0.0f);
  cp::Corpus neighbours_again(cp::read_manifest(files.manifest), other, o);
  EXPECT_EQ(neighbours_again.features(catf::dataset::Split::None).neighbours, n.neighbours);
  EXPECT_EQ(neighbours_again.cache_hits(), 12u);
}

TEST(Corpus, AForgedSampleCountIsRefusedBeforeItSizesAnything) {
  // A cache entry whose checksum is right but whose count says 2^62 samples (it was an allocation
  // that failed with "vector::_M_default_append" and escaped the rebuild).
  catf::predictor::internal::FilePart part;
  part.features.spec = spec();
  const std::string bytes = catf::predictor::internal::encode_part(part, "key");
  const catf::ContainerFormat format = {{'C', 'A', 'T', 'F', 'F', 'E', 'A', 'T'}, 3, 12, "feature cache"};
  std::vector<std::string_view> sections = catf::decode_sections(format, bytes, "x");
  std::string header(sections[0]);
  ASSERT_EQ(header.rfind("count=0 ", 0), 0u) << header;
  header.replace(0, 7, "count=4611686018427387904");
  sections[0] = header;
  catf::test::expect_error<catf::Error>(
      [&] { catf::predictor::internal::decode_part(catf::encode_sections(format, sections), spec(), "key", "c.catffeat"); },
      {"c.catffeat", "count 4611686018427387904 does not match its frame ids"});
}

TEST(Corpus, ACacheEntryUnderAnotherEntrysNameIsRebuiltNotBelieved) {
  const Files files(2);
  cp::CorpusOptions o;
  o.cache_dir = (files.dir / "cache").string();
  std::vector<std::string> warnings;
  o.warn = [&](const std::string& w) { warnings.push_back(w); };
  cp::Corpus first(cp::read_manifest(files.manifest), spec(), o);
  const cp::Features want = first.features(catf::dataset::Split::None);
  // Recording 1's entry replaced by recording 0's bytes (a copy under the wrong name).
  std::vector<fs::path> entries;
  for (const auto& e : fs::directory_iterator(o.cache_dir)) entries.push_back(e.path());
  std::sort(entries.begin(), entries.end());
  ASSERT_EQ(entries.size(), 2u);
  ASSERT_NE(entries[0].filename().string().find("rec_0"), std::string::npos);
  fs::copy_file(entries[0], entries[1], fs::copy_options::overwrite_existing);
  cp::Corpus again(cp::read_manifest(files.manifest), spec(), o);
  const cp::Features got = again.features(catf::dataset::Split::None);
  EXPECT_EQ(got.history, want.history) << "recording 1's own features, rebuilt";
  EXPECT_EQ(got.agent_id, want.agent_id);
  ASSERT_FALSE(warnings.empty());
  EXPECT_NE(warnings.back().find("built from other inputs"), std::string::npos) << warnings.back();
}

TEST(Corpus, ACacheEntryThatIsNotARegularFileIsNeitherReadNorWrittenThrough) {
  const Files files(1);
  cp::CorpusOptions o;
  o.cache_dir = (files.dir / "cache").string();
  std::vector<std::string> warnings;
  o.warn = [&](const std::string& w) { warnings.push_back(w); };
  {
    cp::Corpus first(cp::read_manifest(files.manifest), spec(), o);
    first.features(catf::dataset::Split::None);
  }
  // Each entry becomes a link to a file of someone else's: catf must not read or replace it.
  const std::string victim = (files.dir / "victim.txt").string();
  catf::test::write_text(victim, "not catf's\n");
  std::size_t links = 0;
  for (const auto& e : fs::directory_iterator(o.cache_dir)) {
    fs::remove(e.path());
    fs::create_symlink(victim, e.path());
    ++links;
  }
  ASSERT_EQ(links, 1u);
  cp::Corpus again(cp::read_manifest(files.manifest), spec(), o);
  const cp::Features f = again.features(catf::dataset::Split::None);
  EXPECT_GT(f.count, 0u) << "built in memory";
  EXPECT_EQ(catf::test::read_text(victim), "not catf's\n");
  ASSERT_FALSE(warnings.empty());
  EXPECT_NE(warnings.back().find("not a regular file"), std::string::npos) << warnings.back();
}

TEST(Corpus, FewFilesAreSplitInTimeAndWeightsRepeatTrainingSamples) {
  const Files files(2, 500);  // each time block longer than a window (history + future)
  cp::CorpusOptions o;
  cp::Corpus corpus(cp::read_manifest(files.manifest), spec(), o);
  EXPECT_FALSE(corpus.split_by_file());
  std::vector<cp::RecordingFile> r = cp::read_manifest(files.manifest);
  const std::size_t train = corpus.features(catf::dataset::Split::Train).count;
  const std::size_t val = corpus.features(catf::dataset::Split::Val).count;
  ASSERT_GT(train, 1u);
  ASSERT_GT(val, 0u);
  r[0].weight = 3;
  r[1].weight = 3;
  cp::Corpus weighted(r, spec(), o);
  // By reference: each sample once, visited 3 times an epoch, file by file as copies were laid out.
  std::vector<std::size_t> visits;
  const cp::Features w = weighted.features(catf::dataset::Split::Train, 0, &visits);
  EXPECT_EQ(w.count, train);
  ASSERT_EQ(visits.size(), 3 * train);
  std::vector<int> seen(train, 0);
  for (std::size_t v : visits) ++seen.at(v);
  EXPECT_EQ(std::count(seen.begin(), seen.end(), 3), static_cast<long>(train));
  EXPECT_EQ(visits[0], 0u);
  EXPECT_EQ(visits[1], 1u);
  EXPECT_EQ(corpus.features(catf::dataset::Split::Train, 0, &visits).count, train);
  EXPECT_EQ(visits.size(), train) << "weight 1: one visit each";
  EXPECT_EQ(weighted.features(catf::dataset::Split::Val).count, val);  // evaluation takes each once
  // stride=5 samples twice as often as the default 10.
  r[0].weight = r[1].weight = 1;
  r[0].stride = r[1].stride = 5;
  cp::Corpus dense(r, spec(), o);
  const std::size_t every10 = corpus.features(catf::dataset::Split::None).count;
  const std::size_t every5 = dense.features(catf::dataset::Split::None).count;
  EXPECT_GE(every5, 2 * every10 - 4);
  // Scene ids name the file uniquely.
  const cp::Features f = corpus.features(catf::dataset::Split::None);
  std::set<std::string> ids(f.scene_id.begin(), f.scene_id.end());
  EXPECT_EQ(ids.size(), 2u);
  EXPECT_TRUE(ids.count(files.dir.filename().string() + "/rec_0")) << *ids.begin();
}
