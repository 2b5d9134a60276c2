// The temporary files of atomic writes in progress (internal to file_io.cpp): registered while
// they exist, so that a signal that ends the process can remove them (file_io.h).
#pragma once

namespace catf::detail {

// Registers `path` (a file just created); returns a slot for release_partial_write, or -1 when
// the registry is full or the path too long (the write goes on, unregistered).
int register_partial_write(const char* path);
void release_partial_write(int slot);

}  // namespace catf::detail
