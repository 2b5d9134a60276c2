// Index files: a mapped round trip, and every kind of bad file refused with the file named,
// including crafted ones whose checksum is right but whose references are not.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include "catf/map/error.h"
#include "catf/map/grid_index.h"
#include "grid_file.h"
#include "grid_layout.h"
#include "grid_test_maps.h"
#include "test_support.h"

namespace catf::map {
namespace {

using namespace test_grid;

class GridFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test::temp_dir("grid_file");
    path_ = (dir_ / "map.catfidx").string();
    index_ = std::make_unique<GridIndex>(GridIndex::build(map_));
    index_->save(path_);
    std::ifstream in(path_, std::ios::binary);
    bytes_.assign(std::istreambuf_iterator<char>(in), {});
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  // Loads `content` from a file and expects MapError naming it and containing `why`.
  void expect_refused(const std::string& content, const std::string& why) {
    const std::string bad = (dir_ / "bad.catfidx").string();
    test::write_text(bad, content);
    test::expect_error<MapError>([&] { GridIndex::load(bad); }, {"bad.catfidx", why});
  }

  // The file with one u32 of an array changed and the checksum made right again.
  std::string crafted(detail::FileArray array, std::size_t index, std::uint32_t value) const {
    std::string b = bytes_;
    detail::FileHeader h;
    std::memcpy(&h, b.data(), sizeof(h));
    std::memcpy(b.data() + h.offset[array] + 4 * index, &value, 4);
    const std::uint64_t sum = detail::file_checksum(b.data(), b.size() - 8);
    std::memcpy(b.data() + b.size() - 8, &sum, 8);
    return b;
  }

  DrivableMap map_ = awkward_map(12);
  std::filesystem::path dir_;
  std::string path_, bytes_;
  std::unique_ptr<GridIndex> index_;
};

TEST_F(GridFile, MappedRoundTripAnswersTheSame) {
  const GridIndex loaded = GridIndex::load(path_);
  const GridIndex copied = GridIndex::load_from_memory(bytes_, "in memory");
  EXPECT_EQ(loaded.stats().boundary_cells, index_->stats().boundary_cells);
  EXPECT_EQ(loaded.stats().boundary_edge_refs, index_->stats().boundary_edge_refs);
  EXPECT_EQ(loaded.stats().blocks, index_->stats().blocks);
  EXPECT_EQ(loaded.stats().edges, index_->stats().edges);
  const std::vector<Point> pts = probe_points(map_, *index_, 12);
  std::vector<std::uint8_t> a(pts.size()), b(pts.size()), c(pts.size());
  index_->drivable(pts.data(), pts.size(), a.data());
  loaded.drivable(pts.data(), pts.size(), b.data());
  copied.drivable(pts.data(), pts.size(), c.data());
  EXPECT_EQ(a, b);
  EXPECT_EQ(a, c);
  for (std::size_t k = 0; k < pts.size(); k += 7) ASSERT_EQ(loaded.drivable(pts[k].x, pts[k].y), a[k] != 0);
}

TEST_F(GridFile, OldVersionsAreRefusedWithAdvice) {
  std::string old = bytes_;
  old[8] = 2;  // version 2: the layout before tiles
  expect_refused(old, "version 2, this build reads version 4 (written by an older catf; rebuild it with `catf index`)");
  old[8] = 3;  // version 3: run starts without sub-cells
  expect_refused(old, "version 3, this build reads version 4 (written by an older catf");
  expect_refused(std::string("CATFGRID\x02\0\0\0", 12), "version 2");
}

TEST_F(GridFile, TruncatedAndCorruptedFilesAreRefused) {
  for (std::size_t size : {std::size_t{0}, std::size_t{7}, std::size_t{100}, bytes_.size() / 2, bytes_.size() - 1})
    expect_refused(bytes_.substr(0, size), size == 0 ? "empty" : size == 7 ? "wrong magic" : "truncated");
  expect_refused(bytes_ + "x", "truncated or extended");
  for (std::size_t at = 16; at < bytes_.size(); at += bytes_.size() / 13) {
    std::string flipped = bytes_;
    flipped[at] ^= 0x20;
    expect_refused(flipped, at < sizeof(detail::FileHeader) ? "" : "checksum mismatch");
  }
}

TEST_F(GridFile, CraftedReferencesAreRefusedDespiteTheChecksum) {
  detail::FileHeader h;
  std::memcpy(&h, bytes_.data(), sizeof(h));
  ASSERT_GT(h.count[detail::kWords], 4u);
  // The first run's first chain, pointed past the vertices.
  std::uint32_t head;
  std::memcpy(&head, bytes_.data() + h.offset[detail::kWords], 4);
  const std::size_t chain = detail::first_chain(&head, 0);
  expect_refused(crafted(detail::kWords, chain, detail::kChainVertexMask), "edge chain beyond the vertices");
  expect_refused(crafted(detail::kRunStarts, 0, 3), "run start out of range");
  expect_refused(crafted(detail::kRunStarts, 1, 0xffffffffu), "bad sub-cell states");  // the first run's sub-cells
  expect_refused(crafted(detail::kWords, 0, 0), "empty boundary run");
  expect_refused(crafted(detail::kWords, 0, 1u << 30), "");  // more polygons than words
  expect_refused(crafted(detail::kGroups, 4, 5), "tile blocks out of order");  // group 0's first_block
  expect_refused(crafted(detail::kBlocks, 4, 0xffffffffu), "");                // block 0's boundary bits
}

}  // namespace
}  // namespace catf::map
