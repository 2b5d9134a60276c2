#include "catf/common/file_io.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <filesystem>

#include "partial_writes.h"

namespace catf {
namespace {

std::string size_text(std::size_t bytes) {
  if (bytes >= (std::size_t{1} << 30) && bytes % (std::size_t{1} << 30) == 0)
    return std::to_string(bytes >> 30) + " GiB";
  if (bytes >= (std::size_t{1} << 20) && bytes % (std::size_t{1} << 20) == 0)
    return std::to_string(bytes >> 20) + " MiB";
  return std::to_string(bytes) + " bytes";
}

[[noreturn]] void too_large(const std::string& path, const ReadOptions& limits, bool decompressed) {
  throw Error(path + ": " + limits.what + " is larger than the " + size_text(limits.max_bytes) + " limit" +
              (decompressed ? " once decompressed" : ""));
}

class Fd {
 public:
  explicit Fd(int fd) : fd_(fd) {}
  ~Fd() {
    if (fd_ >= 0) ::close(fd_);
  }
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  int get() const { return fd_; }
  int release() {
    const int fd = fd_;
    fd_ = -1;
    return fd;
  }

 private:
  int fd_;
};

// Reads everything from fd, at most limit + 1 bytes (one more tells that the limit was passed).
std::string read_all(int fd, std::size_t expected, std::size_t limit, const std::string& path) {
  std::string out;
  out.resize(std::min(expected, limit) + 1);
  std::size_t have = 0;
  for (;;) {
    if (have == out.size()) {
      if (out.size() > limit) break;
      out.resize(std::min(limit + 1, std::max<std::size_t>(out.size() * 2, 1 << 16)));
    }
    const ssize_t r = ::read(fd, out.data() + have, out.size() - have);
    if (r < 0) {
      if (errno == EINTR) continue;
      throw Error(path + ": read error (" + std::strerror(errno) + ")");
    }
    if (r == 0) break;
    have += static_cast<std::size_t>(r);
  }
  out.resize(have);
  return out;
}

}  // namespace

bool is_gzip(std::string_view bytes) {
  return bytes.size() >= 2 && static_cast<unsigned char>(bytes[0]) == 0x1f && static_cast<unsigned char>(bytes[1]) == 0x8b;
}

std::string gunzip(std::string_view in, const std::string& name, const ReadOptions& limits) {
  if (in.size() > UINT32_MAX) throw Error(name + ": compressed data over 4 GiB is not supported");
  z_stream z{};
  if (inflateInit2(&z, 16 + MAX_WBITS) != Z_OK) throw Error(name + ": cannot start gzip decompression");
  const auto fail = [&](const std::string& what) {
    inflateEnd(&z);
    throw Error(name + ": " + what);
  };
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(in.data()));
  z.avail_in = static_cast<uInt>(in.size());
  std::string out(std::min(limits.max_bytes + 1, std::max<std::size_t>(in.size() * 4, 1 << 16)), '\0');
  std::size_t have = 0;
  for (;;) {
    if (have == out.size()) {
      if (out.size() > limits.max_bytes) {
        inflateEnd(&z);
        too_large(name, limits, true);
      }
      out.resize(std::min(limits.max_bytes + 1, out.size() * 2));
    }
    const std::size_t room = std::min<std::size_t>(out.size() - have, UINT32_MAX);
    z.next_out = reinterpret_cast<Bytef*>(out.data() + have);
    z.avail_out = static_cast<uInt>(room);
    const int rc = inflate(&z, Z_NO_FLUSH);
    have += room - z.avail_out;
    if (rc == Z_STREAM_END) {
      // Another member may follow (concatenated gzip files, as gzip -d reads them); zero padding
      // after the last one is ignored.
      std::size_t next = in.size() - z.avail_in;
      while (next < in.size() && in[next] == '\0') ++next;
      if (next == in.size()) break;
      if (!is_gzip(in.substr(next))) fail("unexpected bytes after the gzip stream at byte " + std::to_string(next));
      inflateReset(&z);
      z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(in.data() + next));
      z.avail_in = static_cast<uInt>(in.size() - next);
      continue;
    }
    if (rc == Z_DATA_ERROR) fail(std::string("corrupt gzip stream (") + (z.msg ? z.msg : "bad data") + ")");
    if (rc == Z_MEM_ERROR) fail("out of memory while decompressing");
    if (rc == Z_BUF_ERROR && z.avail_in == 0) fail("truncated gzip stream (the file ends inside the compressed data)");
    if (rc != Z_OK && rc != Z_BUF_ERROR) fail("gzip decompression failed (zlib code " + std::to_string(rc) + ")");
  }
  inflateEnd(&z);
  if (have > limits.max_bytes) too_large(name, limits, true);
  out.resize(have);
  return out;
}

std::string read_file(const std::string& path, const ReadOptions& limits) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0)
    throw Error(path + ": cannot open the " + limits.what + " (" + std::strerror(errno) + ")");
  if (S_ISDIR(st.st_mode)) throw Error(path + ": is a directory, not a " + limits.what);
  Fd fd(::open(path.c_str(), O_RDONLY | O_CLOEXEC));
  if (fd.get() < 0) throw Error(path + ": cannot open the " + limits.what + " (" + std::strerror(errno) + ")");
  const bool regular = S_ISREG(st.st_mode);
  const std::size_t size = regular ? static_cast<std::size_t>(st.st_size) : 0;
  // A compressed file is at most as large as its content; decompression checks the rest.
  if (regular && size > limits.max_bytes) too_large(path, limits, false);
  std::string bytes = read_all(fd.get(), regular ? size : (1 << 16), limits.max_bytes, path);
  if (bytes.size() > limits.max_bytes) too_large(path, limits, false);
  if (limits.gunzip && is_gzip(bytes)) return gunzip(bytes, path, limits);
  return bytes;
}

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

void write_file_atomically(const std::string& path, std::string_view data) {
  namespace fs = std::filesystem;
  static std::atomic<unsigned> counter{0};
  const fs::path target = write_target(path);
  const fs::path dir = target.parent_path().empty() ? fs::path(".") : target.parent_path();
  const auto stamp = std::chrono::steady_clock::now().time_since_epoch().count();
  // The temporary name adds up to 36 bytes to the file's; a name near the system's 255-byte limit
  // keeps its first 200 in it (the pid, counter and time keep it unique).
  const fs::path tmp = dir / ("." + target.filename().string().substr(0, 200) + ".tmp." + std::to_string(::getpid()) +
                              "." + std::to_string(counter++) + "." + std::to_string(stamp % 1000000007));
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
    Fd fd(::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644));
    if (fd.get() < 0) throw Error(path + ": cannot write (" + std::strerror(errno) + ")");
    registered.slot = detail::register_partial_write(tmp.c_str());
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
