// tune_allocator, set_threads, flush_denormals (catf/predictor/runtime.h).
#include "catf/predictor/runtime.h"

#include <malloc.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cstdlib>
#include <string>
#include <thread>

#include <torch/torch.h>

namespace catf::predictor {

namespace {
std::atomic<bool> tuned{false};
}  // namespace

void tune_allocator() {
  // libtorch frees and re-allocates the same sizes at every layer of every batch: keep them in
  // one heap (the header says why each).
  mallopt(M_ARENA_MAX, 1);
  mallopt(M_MMAP_MAX, 0);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  tuned.store(true);
}

bool allocator_tuned() { return tuned.load(); }

bool passive_wait_policy() {
  const char* p = std::getenv("OMP_WAIT_POLICY");
  if (!p) return false;
  std::string v(p);
  for (char& c : v) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return v == "passive";
}

void flush_denormals() { at::globalContext().setFlushDenormal(true); }

int set_threads(int threads) {
  // Auto: libgomp's threads spin at every barrier by default, and when another process holds the
  // second core each of the hundreds of small parallel ops of a batch waits for a time slice:
  // measured here, 2 threads under load ran 7x slower than 1. With OMP_WAIT_POLICY=PASSIVE
  // (read by libgomp at start-up, so it must be in the environment) they degrade gracefully, and
  // auto takes every core.
  const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int n = threads > 0 ? threads : (passive_wait_policy() ? cores : 1);
  torch::set_num_threads(n);
  return n;
}

int threads() { return torch::get_num_threads(); }

}  // namespace catf::predictor
