// Eight threads sharing one GridIndex: every answer, single and batched, the same as one thread's.
// Run by the ThreadSanitizer stage too (scripts/tsan.sh), which would report a data race.
#include <gtest/gtest.h>

#include <atomic>
#include <random>
#include <thread>
#include <vector>

#include "catf/map/grid_index.h"
#include "grid_test_maps.h"

namespace catf::map {
namespace {

// Both query paths: the plain loop of a small index and the staged batch of one too big for the
// caches (its chunks in a ring per thread).
void expect_threads_agree(const DrivableMap& map, const GridOptions& options) {
  const GridIndex index = GridIndex::build(map, options);
  const std::vector<Point> pts = test_grid::probe_points(map, index, 5);
  std::vector<std::uint8_t> reference(pts.size());
  index.drivable(pts.data(), pts.size(), reference.data());
  std::atomic<std::size_t> mismatches{0}, answers{0};
  std::vector<std::thread> pool;
  for (int t = 0; t < 8; ++t)
    pool.emplace_back([&, t] {
      std::mt19937 rng(static_cast<unsigned>(t));
      std::vector<std::uint8_t> out(pts.size());
      for (int round = 0; round < 6; ++round) {
        // A batch over a random slice (the staged batch and its per-thread ring), then single queries.
        const std::size_t begin = rng() % pts.size(), n = std::min(pts.size() - begin, std::size_t{1} + rng() % 30000);
        index.drivable(pts.data() + begin, n, out.data());
        for (std::size_t k = 0; k < n; ++k) mismatches += out[k] != reference[begin + k];
        for (std::size_t k = 0; k < 2000; ++k) {
          const std::size_t i = rng() % pts.size();
          mismatches += static_cast<std::uint8_t>(index.drivable(pts[i].x, pts[i].y)) != reference[i];
        }
        answers += n + 2000;
      }
    });
  for (std::thread& th : pool) th.join();
  EXPECT_EQ(mismatches.load(), 0u) << "of " << answers.load() << " answers";
  EXPECT_GT(answers.load(), 8u * 6u * 2000u);
}

TEST(GridIndexConcurrency, EightThreadsSharingOneIndexAnswerAsOneDoes) {
  const DrivableMap map = test_grid::awkward_map(5);
  expect_threads_agree(map, {});
  GridOptions fine;
  fine.cell_size = 0.03;  // over 1 MiB of blocks: the staged batch
  expect_threads_agree(map, fine);
}

}  // namespace
}  // namespace catf::map
