#include "catf/common/file_io.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <signal.h>

#include "fd.h"
#include "partial_writes.h"

namespace catf {

using detail::Fd;

// The file a write to `path` replaces: a symbolic link is followed (as the shell's `>` does), so
// the link stays and its target gets the new content. At most 40 links, as the kernel allows.
std::filesystem::path write_target(const std::string& path) {
  namespace fs = std::filesystem;
  fs::path p(path);
  std::error_code ec;
  for (int hops = 0; fs::is_symlink(fs::symlink_status(p, ec)); ++hops) {
    if (hops == 40) throw Error(path + ": cannot write (too many levels of symbolic links)");
    const fs::path link = fs::read_symlink(p, ec);
    if (ec) break;
    p = link.is_absolute() ? link : p.parent_path() / link;
  }
  return p;
}

namespace {

// A temporary file's name starts ".NAME.tmp.PID." (NAME's first 200 bytes: the pid, a counter
// and the time keep it unique and within the system's 255-byte limit).
std::string temporary_prefix(const std::filesystem::path& target) {
  return "." + target.filename().string().substr(0, 200) + ".tmp.";
}

// Removes the temporary files of earlier writes of `target` whose process is gone (killed, or
// its machine lost power): a write to a path cleans up after the writes of that path before it.
// A live process's file is kept, and so is one whose pid a new process has taken (rare).
void remove_stale_temporaries(const std::filesystem::path& dir, const std::filesystem::path& target) {
  namespace fs = std::filesystem;
  const std::string prefix = temporary_prefix(target);
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.compare(0, prefix.size(), prefix) != 0) continue;
    const std::size_t dot = name.find('.', prefix.size());
    if (dot == std::string::npos) continue;
    const std::string pid_text = name.substr(prefix.size(), dot - prefix.size());
    if (pid_text.empty() || pid_text.size() > 9 || pid_text.find_first_not_of("0123456789") != std::string::npos) continue;
    const pid_t pid = static_cast<pid_t>(std::stol(pid_text));
    if (pid == ::getpid() || pid <= 0 || ::kill(pid, 0) == 0 || errno != ESRCH) continue;
    if (fs::is_regular_file(fs::symlink_status(it->path(), ec))) ::unlink(it->path().c_str());
  }
}

}  // namespace

void write_file_atomically(const std::string& path, std::string_view data) {
  namespace fs = std::filesystem;
  static std::atomic<unsigned> counter{0};
  const fs::path target = write_target(path);
  const fs::path dir = target.parent_path().empty() ? fs::path(".") : target.parent_path();
  const auto stamp = std::chrono::steady_clock::now().time_since_epoch().count();
  const fs::path tmp = dir / (temporary_prefix(target) + std::to_string(::getpid()) + "." + std::to_string(counter++) +
                              "." + std::to_string(stamp % 1000000007));
  struct Registered {  // while the temporary file exists
    int slot = -1;
    ~Registered() { detail::release_partial_write(slot); }
  } registered;
  const auto fail = [&](const std::string& what) {
    const int e = errno;
    ::unlink(tmp.c_str());
    throw Error(path + ": " + what + " (" + std::strerror(e) + ")");
  };
  {
    // Registered before it is created: a signal between the two would otherwise leave the
    // temporary file behind (the handler unlinks a name that does not exist yet harmlessly).
    registered.slot = detail::register_partial_write(tmp.c_str());
    Fd fd(::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644));
    if (fd.get() < 0) throw Error(path + ": cannot write (" + std::strerror(errno) + ")");
    std::size_t done = 0;
    while (done < data.size()) {
      const ssize_t w = ::write(fd.get(), data.data() + done, data.size() - done);
      if (w < 0) {
        if (errno == EINTR) continue;
        fail("write failed");
      }
      done += static_cast<std::size_t>(w);
    }
    if (::fsync(fd.get()) != 0) fail("cannot flush to disk");
    if (::close(fd.release()) != 0) fail("write failed on close");
  }
  if (::rename(tmp.c_str(), target.c_str()) != 0) fail("cannot rename the temporary file into place");
  Fd d(::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC));
  if (d.get() >= 0) ::fsync(d.get());  // the rename itself reaches the disk
  remove_stale_temporaries(dir, target);
}

std::string file_stem(const std::string& path) {
  std::filesystem::path p(path);
  while (!p.empty() && p.filename().empty()) p = p.parent_path();  // "dir/" -> "dir"
  std::string name = p.filename().string();
  for (const char* suffix : {".gz"}) {
    const std::size_t n = std::strlen(suffix);
    if (name.size() > n && name.compare(name.size() - n, n, suffix) == 0) name.resize(name.size() - n);
  }
  return std::filesystem::path(name).stem().string();
}

}  // namespace catf
