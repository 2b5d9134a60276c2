// Process-wide settings for the predictor's speed: the allocator, libtorch's threads, denormals.
#pragma once

namespace catf::predictor {

// Sets the process's malloc to keep freed memory for reuse: libtorch allocates and frees big
// buffers at every layer, and each page given back to the kernel faults again when it is
// touched next (10-15 us a page on this project's VMs). One arena for every thread (M_ARENA_MAX
// 1: glibc deletes a thread arena's heap as soon as it is empty), no mmap for big blocks
// (M_MMAP_MAX 0: blocks over 32 MiB were always mapped and unmapped), and the heap trimmed only
// past 1 GiB free (M_TRIM_THRESHOLD). Inference was 3.6-4x faster for it (docs/benchmarks.md).
// Call once, early: arenas that threads made before it stay (so before starting threads is best;
// Python's catf._predictor calls it when it loads). The process then keeps its peak heap.
void tune_allocator();
// Whether tune_allocator() has run in this process (Python's catf.allocator_tuned()).
bool allocator_tuned();
// Threads for libtorch's intra-op parallelism (and nothing else). 0 (auto): every core when OMP_WAIT_POLICY=PASSIVE
// is in the environment, else 1 (libgomp's default spinning makes 2 threads on a loaded 2-core
// machine several times slower than 1; docs/cli.md, "Threads"). Returns the number set.
int set_threads(int threads);
int threads();  // libtorch's intra-op threads now
bool passive_wait_policy();  // OMP_WAIT_POLICY=passive in the environment
// Flushes denormal floats to zero in this thread and the threads it starts later: tiny
// gradients and Adam moments late in training are about 100x slower on x86 as denormals. The
// commands call it once, early; a library user decides.
void flush_denormals();

}  // namespace catf::predictor
