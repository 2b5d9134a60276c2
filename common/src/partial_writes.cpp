#include "partial_writes.h"

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cstring>

#include "catf/common/file_io.h"

namespace catf {
namespace {

// A fixed table, so that the signal handler reads no heap and takes no lock.
struct Slot {
  std::atomic<bool> taken{false};
  std::atomic<bool> live{false};  // set once `path` is complete
  char path[4096];
};
constexpr int kSlots = 64;
Slot slots[kSlots];

void on_signal(int sig) {
  remove_partial_writes();
  ::signal(sig, SIG_DFL);  // then end as the signal would have
  ::raise(sig);
}

}  // namespace

namespace detail {

int register_partial_write(const char* path) {
  const std::size_t n = std::strlen(path);
  if (n >= sizeof(Slot::path)) return -1;
  for (int k = 0; k < kSlots; ++k) {
    bool expected = false;
    if (!slots[k].taken.compare_exchange_strong(expected, true)) continue;
    std::memcpy(slots[k].path, path, n + 1);
    slots[k].live.store(true);
    return k;
  }
  return -1;
}

void release_partial_write(int slot) {
  if (slot < 0) return;
  slots[slot].live.store(false);
  slots[slot].taken.store(false);
}

}  // namespace detail

void remove_partial_writes() {
  for (Slot& s : slots)
    if (s.live.load()) ::unlink(s.path);  // async-signal-safe; a file renamed into place is not there
}

void remove_partial_writes_on_signals() {
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
    struct sigaction old {};
    if (::sigaction(sig, nullptr, &old) != 0 || old.sa_handler != SIG_DFL) continue;  // kept: ignored or handled
    struct sigaction now {};
    now.sa_handler = on_signal;
    sigemptyset(&now.sa_mask);
    ::sigaction(sig, &now, nullptr);
  }
}

}  // namespace catf
