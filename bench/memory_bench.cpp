// memory_bench: what this machine's memory gives one core, by working-set size, so that the
// index's rates on large maps (map_bench) can be read against it. For each size it prints one
// JSON line:
//   chase_ns            the latency of one load: a pointer chase through a random cyclic order
//                       of the array's cache lines (each load's address is the one before's value)
//   random_lines_per_s  independent loads of random lines (addresses known ahead): what a batch
//                       that overlaps its misses can get at best
//   chase_vs_smallest   chase_ns over the smallest size's (in L1), measured in the same run
//   huge_page_bytes     how much of the process's memory the kernel backed with huge pages
// The arrays are advised onto transparent huge pages, as the index's are.
//
//   build/bin/memory_bench [--max-mib N]   (default 256)
#include <sys/mman.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <numeric>
#include <random>
#include <string>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;
constexpr std::size_t kLine = 64;

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

long long huge_page_bytes() {
  std::ifstream f("/proc/self/smaps_rollup");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind("AnonHugePages:", 0) == 0) return std::atoll(line.c_str() + 14) * 1024;
  return -1;
}

struct Result {
  double chase_ns, random_lines_per_s;
  long long huge;
};

Result measure(std::size_t bytes, std::mt19937_64& rng) {
  const std::size_t lines = bytes / kLine;
  // Mapped afresh and aligned to 2 MiB, so that every size can have huge pages (the heap's
  // allocations would depend on what was freed before).
  const std::size_t align = std::size_t{2} << 20, mapped = bytes + align;
  void* region = mmap(nullptr, mapped, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (region == MAP_FAILED) throw std::bad_alloc();
  auto* a = reinterpret_cast<std::uint32_t*>((reinterpret_cast<std::uintptr_t>(region) + align - 1) & ~(align - 1));
  madvise(a, bytes, MADV_HUGEPAGE);
  // A random cyclic order of the lines; each line's first word names the next.
  std::vector<std::uint32_t> order(lines);
  std::iota(order.begin(), order.end(), 0u);
  std::shuffle(order.begin(), order.end(), rng);
  for (std::size_t i = 0; i < lines; ++i) a[std::size_t{order[i]} * (kLine / 4)] = order[(i + 1) % lines];
  const std::size_t steps = 2'000'000;
  std::uint32_t at = order[0];
  for (std::size_t k = 0; k < lines; ++k) at = a[std::size_t{at} * (kLine / 4)];  // one lap to warm
  Clock::time_point t = Clock::now();
  for (std::size_t k = 0; k < steps; ++k) at = a[std::size_t{at} * (kLine / 4)];
  const double chase = seconds_since(t) / steps * 1e9;
  std::vector<std::uint32_t> random(4'000'000);
  for (std::uint32_t& r : random) r = static_cast<std::uint32_t>(rng() % lines);
  std::uint64_t sum = at;
  t = Clock::now();
  for (std::uint32_t r : random) sum += a[std::size_t{r} * (kLine / 4)];
  const double lines_per_s = random.size() / seconds_since(t);
  const long long huge = huge_page_bytes();
  volatile std::uint64_t keep = sum;
  (void)keep;
  munmap(region, mapped);
  return {chase, lines_per_s, huge};
}

}  // namespace

int main(int argc, char** argv) {
  std::size_t max_mib = 256;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--max-mib") && i + 1 < argc) {
      max_mib = std::strtoul(argv[++i], nullptr, 10);
    } else {
      std::fprintf(stderr, "usage: memory_bench [--max-mib N]\n");
      return 2;
    }
  }
  std::mt19937_64 rng(1);
  double smallest = 0.0;
  for (std::size_t bytes = std::size_t{16} << 10; bytes <= (max_mib << 20); bytes *= 2) {
    const Result r = measure(bytes, rng);
    if (smallest == 0.0) smallest = r.chase_ns;
    std::printf("{\"bytes\":%zu,\"mib\":%.4g,\"chase_ns\":%.2f,\"random_lines_per_s\":%.4g,\"chase_vs_smallest\":%.2f,"
                "\"huge_page_bytes\":%lld}\n",
                bytes, bytes / 1048576.0, r.chase_ns, r.random_lines_per_s, r.chase_ns / smallest, r.huge);
    std::fflush(stdout);
  }
  return 0;
}
