// Checking an index file's bytes and pointing an index at them (internal).
#pragma once

#include <cstddef>
#include <string>

#include "grid_layout.h"

namespace catf::map::detail {

// Points g's views into data[0, size) (a mapped or 8-byte aligned file; it must outlive g) after
// checking the header, the checksum of every byte, the bounds of every array and every
// reference a query follows; fills g's stats. Throws MapError naming `name` otherwise.
void bind_file(GridIndex::Impl& g, const char* data, std::size_t size, const std::string& name);

}  // namespace catf::map::detail
