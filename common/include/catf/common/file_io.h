// Whole-file reads and atomic writes, shared by every part.
//
// read_file reads a file into memory in chunks. A gzip file (recognised by its content, the magic
// bytes 1f 8b, whatever its name) is decompressed as it is read, and each decoded chunk is
// checked before the next is read: against the size limit, the compression ratio no real file
// reaches (a decompression bomb) and, for text, bytes no text format holds and over-long lines.
// So a file that cannot be valid is refused after its first bad chunk, in a few megabytes, and a
// valid one is held once, never as two whole copies. Errors (catf::Error) name the file and say
// what went wrong: a directory, a missing file, a limit passed (with the place), a truncated or
// corrupt gzip stream. The limits a person can raise are in docs/reliability.md.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

#include "catf/common/error.h"

namespace catf {

// Text inputs above this size, after decompression, are refused (docs/reliability.md, "Limits").
inline constexpr std::size_t kMaxTextBytes = std::size_t{2} << 30;

struct ReadOptions {
  std::size_t max_bytes = kMaxTextBytes;  // after decompression
  std::string what = "file";                     // for messages: "map", "tracks file", ...
  bool gunzip = true;  // false for binary formats of catf's own (index, model) and raw zarr chunks
  // Text (maps, tracks, predictions, manifests): a NUL or another control byte but tab, line
  // feed, vertical tab, form feed and carriage return is refused where it is read.
  bool text = false;
  // Line-based text (CSV, manifests): a line longer than this is refused once it passes it (0: no limit).
  std::size_t max_line = 0;
};

// The limits people with unusual files may raise, from the environment (catf::Error for a
// value that is not a number): CATF_MAX_LINE_BYTES (default 1 MiB) and CATF_MAX_GZIP_RATIO
// (default 200, 0 for none: decoded bytes per compressed byte, judged past 64 MiB of output;
// real maps and recordings compress 5-25 times, a bomb about 1,000).
std::size_t max_line_bytes();
double max_gzip_ratio();

// Options for a text input: `lines` for line-based formats (the line limit applies).
ReadOptions text_input(std::string what, bool lines, std::size_t max_bytes = kMaxTextBytes);

std::string read_file(const std::string& path, const ReadOptions& limits = {});
// The first `bytes` bytes of the file's content (decompressed when it is gzip), or all of it
// when it is shorter: to tell a format by its start without reading the rest.
std::string read_head(const std::string& path, std::size_t bytes, const ReadOptions& limits = {});

// Runs f(), a catf::Error from it becoming a part's own error type (MapError, DataError, ...)
// with the same message.
template <class E, class F>
auto rethrow_as(F&& f) {
  try {
    return f();
  } catch (const E&) {
    throw;
  } catch (const Error& e) {
    throw E(e.what());
  }
}
template <class E>
std::string read_file_as(const std::string& path, const ReadOptions& limits = {}) {
  return rethrow_as<E>([&] { return read_file(path, limits); });
}

// True when the bytes start like a gzip stream.
bool is_gzip(std::string_view bytes);

// Decompresses a whole gzip stream (several concatenated members are one stream, as gzip -d
// reads them); `name` appears in errors. Throws catf::Error past max_bytes of output.
std::string gunzip(std::string_view compressed, const std::string& name, const ReadOptions& limits = {});

// Writes `data` to a unique temporary file beside `path`, flushes it to disk (fsync), renames it
// over `path` and syncs the directory: a reader sees the old file or the new one, never a part,
// even after a crash. A symbolic link at `path` is followed: its target is replaced and the link
// stays. Throws catf::Error naming `path`.
void write_file_atomically(const std::string& path, std::string_view data);

// Removes the temporary files of the atomic writes in progress, so that a process ended by a
// signal leaves none behind (the files they would replace stay as they were). Async-signal-safe.
void remove_partial_writes();
// For a program's main: SIGINT, SIGTERM and SIGHUP, where they have their default action,
// remove_partial_writes() and then end the process as before. Ignored or handled signals keep
// their disposition.
void remove_partial_writes_on_signals();

// "dir/name.csv.gz" -> "name" (the extension and a compression suffix removed).
std::string file_stem(const std::string& path);

}  // namespace catf
