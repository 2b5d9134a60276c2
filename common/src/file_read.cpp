// Whole-file reads: plain or gzip (by content), decoded in chunks, each chunk checked before the
// next is read, so that an input that cannot be valid is refused after its first bad chunk.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "catf/common/file_io.h"
#include "fd.h"

namespace catf {
namespace {

constexpr std::size_t kChunk = std::size_t{1} << 18;  // read and inflate 256 KiB at a time
// The compression ratio is judged only past this much output: a small file may compress better.
constexpr std::size_t kRatioGrace = std::size_t{64} << 20;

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

// A positive number from the environment, or `fallback` when the variable is unset.
double env_limit(const char* name, double fallback, bool zero_allowed) {
  const char* text = std::getenv(name);
  if (!text || !*text) return fallback;
  char* end = nullptr;
  const double v = std::strtod(text, &end);
  if (*end != '\0' || !(v >= 0.0) || (v == 0.0 && !zero_allowed) || v > 1e18)
    throw Error(std::string(name) + "=" + text + ": not a " + (zero_allowed ? "number >= 0" : "positive number"));
  return v;
}

// The decoded bytes so far, bounded by the limit, with the text checks run on each new piece.
class Output {
 public:
  Output(const std::string& path, const ReadOptions& limits, std::size_t stop_at)
      : path_(path), limits_(limits), stop_at_(stop_at),
        max_line_(limits.max_line), ratio_(limits.gunzip ? max_gzip_ratio() : 0.0) {}

  // Room for at least `want` more bytes (fewer near the limit), growing geometrically.
  std::pair<char*, std::size_t> room(std::size_t want) {
    const std::size_t cap = std::min(limits_.max_bytes, stop_at_) + 1;
    if (bytes_.size() - have_ < want && bytes_.size() < cap)
      bytes_.resize(std::min(cap, std::max(bytes_.size() * 2, have_ + want)));
    return {bytes_.data() + have_, bytes_.size() - have_};
  }
  // Address space only: the pages are touched as the bytes arrive.
  void reserve(std::size_t n) { bytes_.reserve(std::min({n, limits_.max_bytes, stop_at_}) + 1); }

  // Takes the n bytes just written into room(); `consumed` is the compressed bytes read so far
  // (0 for a plain file). Returns false once stop_at bytes are in.
  bool commit(std::size_t n, std::size_t consumed, bool decompressed) {
    if (limits_.text) check_text(bytes_.data() + have_, n);
    have_ += n;
    if (have_ >= stop_at_) return false;
    if (have_ > limits_.max_bytes) too_large(path_, limits_, decompressed);
    if (decompressed && ratio_ > 0.0 && have_ > kRatioGrace && static_cast<double>(have_) > ratio_ * static_cast<double>(consumed))
      throw Error(path_ + ": the " + limits_.what + " decompresses to more than " + std::to_string(static_cast<long long>(ratio_)) +
                  " times its compressed size (" + std::to_string(have_) + " bytes from " + std::to_string(consumed) +
                  "), which no real file does: a decompression bomb? (CATF_MAX_GZIP_RATIO raises the limit)");
    return true;
  }
  std::string take() {
    bytes_.resize(std::min(have_, stop_at_));
    return std::move(bytes_);
  }

 private:
  // Text: no byte that no text format holds; lines no longer than the limit.
  void check_text(const char* p, std::size_t n) {
    for (std::size_t k = 0; k < n; ++k) {
      const auto c = static_cast<unsigned char>(p[k]);
      if (c >= 0x20) continue;
      const std::size_t at = have_ + k;
      if (c == '\n') {
        if (max_line_ && at - line_start_ > max_line_) long_line();
        ++line_;
        line_start_ = at + 1;
      } else if (c != '\t' && c != '\r' && c != '\v' && c != '\f') {
        char code[8];
        std::snprintf(code, sizeof code, "0x%02x", c);
        throw Error(path_ + ": byte " + std::to_string(at) + " (line " + std::to_string(line_) + ") is " + code +
                    (c == 0 ? " (NUL)" : "") + ", which a text " + limits_.what + " cannot hold: not a text file");
      }
    }
    if (max_line_ && have_ + n - line_start_ > max_line_) long_line();
  }
  [[noreturn]] void long_line() const {
    throw Error(path_ + ": line " + std::to_string(line_) + " is longer than the " + size_text(max_line_) +
                " limit for a line (CATF_MAX_LINE_BYTES raises it)");
  }

  const std::string& path_;
  const ReadOptions& limits_;
  const std::size_t stop_at_;
  const std::size_t max_line_;
  const double ratio_;
  std::string bytes_;
  std::size_t have_ = 0, line_ = 1, line_start_ = 0;
};

// Compressed bytes from a file descriptor in chunks, or from memory at once.
class Source {
 public:
  Source(int fd, const std::string& path) : fd_(fd), path_(path) {}
  explicit Source(std::string_view bytes, const std::string& path) : memory_(bytes), path_(path) {}

  // The next piece; empty at the end.
  std::string_view next() {
    if (fd_ < 0) {
      const std::string_view out = memory_;
      memory_ = {};
      return out;
    }
    buffer_.resize(kChunk);
    for (;;) {
      const ssize_t r = ::read(fd_, buffer_.data(), buffer_.size());
      if (r >= 0) return {buffer_.data(), static_cast<std::size_t>(r)};
      if (errno != EINTR) throw Error(path_ + ": read error (" + std::strerror(errno) + ")");
    }
  }

 private:
  int fd_ = -1;
  std::string_view memory_;
  std::string buffer_;
  const std::string& path_;
};

// Inflates every gzip member from `source` into `out`; `first` is what was already read of it.
void inflate_all(Source& source, std::string_view first, Output& out, const std::string& name) {
  z_stream z{};
  if (inflateInit2(&z, 16 + MAX_WBITS) != Z_OK) throw Error(name + ": cannot start gzip decompression");
  struct End {
    z_stream& z;
    ~End() { inflateEnd(&z); }
  } end{z};
  std::string_view in = first;
  std::size_t consumed = 0;      // compressed bytes before `in`
  bool between_members = false;  // after a member's end: zero padding, or the next member
  for (;;) {
    if (in.empty()) {
      in = source.next();
      if (in.empty()) {
        if (between_members) return;
        throw Error(name + ": truncated gzip stream (the file ends inside the compressed data)");
      }
    }
    if (between_members) {
      while (!in.empty() && in.front() == '\0') in.remove_prefix(1), ++consumed;
      if (in.empty()) continue;
      if (static_cast<unsigned char>(in.front()) != 0x1f)
        throw Error(name + ": unexpected bytes after the gzip stream at byte " + std::to_string(consumed));
      inflateReset(&z);
      between_members = false;
    }
    z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(in.data()));
    z.avail_in = static_cast<uInt>(std::min<std::size_t>(in.size(), UINT32_MAX));
    const std::size_t offered = z.avail_in;
    const auto [room, room_size] = out.room(kChunk);
    z.next_out = reinterpret_cast<Bytef*>(room);
    z.avail_out = static_cast<uInt>(std::min(room_size, kChunk));  // checked a chunk at a time
    const std::size_t space = z.avail_out;
    const int rc = inflate(&z, Z_NO_FLUSH);
    const std::size_t used = offered - z.avail_in;
    in.remove_prefix(used);
    consumed += used;
    if (!out.commit(space - z.avail_out, consumed, true)) return;
    if (rc == Z_STREAM_END) {
      between_members = true;
      continue;
    }
    if (rc == Z_DATA_ERROR) throw Error(name + ": corrupt gzip stream (" + (z.msg ? z.msg : "bad data") + ")");
    if (rc == Z_MEM_ERROR) throw Error(name + ": out of memory while decompressing");
    if (rc != Z_OK && rc != Z_BUF_ERROR) throw Error(name + ": gzip decompression failed (zlib code " + std::to_string(rc) + ")");
  }
}

// gzip's trailer holds the last member's size mod 2^32: a hint for the output's size, believed
// only as far as the ratio limit allows, so a forged one costs nothing.
std::size_t gzip_size_hint(int fd, std::size_t file_size) {
  unsigned char tail[4];
  if (file_size < 18 || ::pread(fd, tail, 4, static_cast<off_t>(file_size - 4)) != 4) return 0;
  const std::size_t isize = tail[0] | (tail[1] << 8) | (tail[2] << 16) | (std::size_t{tail[3]} << 24);
  const double ratio = max_gzip_ratio();
  const double bound = ratio > 0.0 ? ratio * static_cast<double>(file_size) : static_cast<double>(UINT32_MAX);
  return static_cast<double>(isize) <= bound ? isize : 0;
}

std::string read_path(const std::string& path, const ReadOptions& limits, std::size_t stop_at) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0)
    throw Error(path + ": cannot open the " + limits.what + " (" + std::strerror(errno) + ")");
  if (S_ISDIR(st.st_mode)) throw Error(path + ": is a directory, not a " + limits.what);
  detail::Fd fd(::open(path.c_str(), O_RDONLY | O_CLOEXEC));
  if (fd.get() < 0) throw Error(path + ": cannot open the " + limits.what + " (" + std::strerror(errno) + ")");
  const bool regular = S_ISREG(st.st_mode);
  const std::size_t size = regular ? static_cast<std::size_t>(st.st_size) : 0;
  // A compressed file is at most as large as its content; decompression checks the rest.
  if (regular && size > limits.max_bytes && stop_at > limits.max_bytes) too_large(path, limits, false);
  Source source(fd.get(), path);
  Output out(path, limits, stop_at);
  std::string_view first = source.next();
  if (limits.gunzip && is_gzip(first)) {
    if (regular) out.reserve(gzip_size_hint(fd.get(), size));
    const std::string head(first);  // `first` lives in the source's buffer, which the next read reuses
    inflate_all(source, head, out, path);
    return out.take();
  }
  if (regular) out.reserve(size);
  while (!first.empty()) {
    for (std::string_view piece = first; !piece.empty();) {
      const auto [room, room_size] = out.room(piece.size());
      const std::size_t n = std::min(room_size, piece.size());
      std::memcpy(room, piece.data(), n);
      if (!out.commit(n, 0, false)) return out.take();
      piece.remove_prefix(n);
    }
    first = source.next();
  }
  return out.take();
}

}  // namespace

std::size_t max_line_bytes() {
  return static_cast<std::size_t>(env_limit("CATF_MAX_LINE_BYTES", static_cast<double>(std::size_t{1} << 20), false));
}

double max_gzip_ratio() { return env_limit("CATF_MAX_GZIP_RATIO", 200.0, true); }

ReadOptions text_input(std::string what, bool lines, std::size_t max_bytes) {
  ReadOptions o;
  o.max_bytes = max_bytes;
  o.what = std::move(what);
  o.text = true;
  o.max_line = lines ? max_line_bytes() : 0;
  return o;
}

bool is_gzip(std::string_view bytes) {
  return bytes.size() >= 2 && static_cast<unsigned char>(bytes[0]) == 0x1f && static_cast<unsigned char>(bytes[1]) == 0x8b;
}

std::string gunzip(std::string_view in, const std::string& name, const ReadOptions& limits) {
  Source source(in, name);
  Output out(name, limits, static_cast<std::size_t>(-1));
  inflate_all(source, {}, out, name);
  return out.take();
}

std::string read_file(const std::string& path, const ReadOptions& limits) {
  return read_path(path, limits, static_cast<std::size_t>(-1));
}

std::string read_head(const std::string& path, std::size_t bytes, const ReadOptions& limits) {
  return read_path(path, limits, bytes);
}

}  // namespace catf
