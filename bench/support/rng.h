// A small seeded generator over catf's SplitMix64 stream (one 64-bit state, unlike catf::Rng's
// xoshiro): the same stream on every platform and standard library, so generated maps and
// workloads stay as they were measured.
#pragma once

#include <cmath>
#include <cstdint>

#include "catf/common/random.h"

namespace catf::bench {

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : state_(seed) {}

  std::uint64_t next() { return splitmix64(state_); }
  double uniform() { return splitmix64_uniform(state_); }  // [0, 1)
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  // [lo, hi] inclusive.
  int integer(int lo, int hi) { return lo + static_cast<int>(next() % static_cast<std::uint64_t>(hi - lo + 1)); }
  bool chance(double p) { return uniform() < p; }
  double normal() {  // Box-Muller; one draw per call keeps the stream simple
    const double u = 1.0 - uniform();  // (0, 1]
    return std::sqrt(-2.0 * std::log(u)) * std::cos(6.283185307179586 * uniform());
  }

 private:
  std::uint64_t state_;
};

}  // namespace catf::bench
