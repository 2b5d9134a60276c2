// This process's page faults so far (minor and major). A first touch of a fresh page costs
// 10-15 us on this project's VMs, so benchmarks report how many their timed work took.
#pragma once

#include <sys/resource.h>

namespace catf::bench {

inline double page_faults() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_minflt + u.ru_majflt);
}

}  // namespace catf::bench
