// Whole-file reads and atomic writes, shared by every part.
//
// read_file reads a regular file into memory. A gzip file (recognised by its content, the magic
// bytes 1f 8b, whatever its name) is decompressed as it is read: the limit applies to the
// decompressed bytes, so a small file that would expand past it is refused as soon as it does,
// without exhausting memory. Errors (catf::Error) name the file and say what went wrong: a
// directory, a missing file, a file over the limit, a truncated or corrupt gzip stream.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

#include "catf/common/error.h"

namespace catf {

struct ReadOptions {
  std::size_t max_bytes = std::size_t{2} << 30;  // 2 GiB, after decompression
  std::string what = "file";                     // for messages: "map", "tracks file", ...
  bool gunzip = true;  // false for binary formats of catf's own (index, model) and raw zarr chunks
};

std::string read_file(const std::string& path, const ReadOptions& limits = {});

// The same, throwing a part's own error type (MapError, DataError, ...) with the same message.
template <class E>
std::string read_file_as(const std::string& path, const ReadOptions& limits = {}) {
  try {
    return read_file(path, limits);
  } catch (const E&) {
    throw;
  } catch (const Error& e) {
    throw E(e.what());
  }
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
