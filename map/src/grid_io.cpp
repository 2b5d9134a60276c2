// Saving and loading a built index (layout: grid_file.h). Loading maps the file and points the
// index's views into it: nothing is parsed into new arrays or copied, but every byte is
// checksummed and every reference a query follows is checked (grid_validate.cpp) first.
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <string>

#include "catf/common/file_io.h"
#include "catf/map/error.h"
#include "grid_file.h"
#include "grid_layout.h"
#include "grid_validate.h"

namespace catf::map {
namespace {

using detail::FileHeader;

std::size_t aligned(std::size_t n) { return (n + detail::kArrayAlign - 1) / detail::kArrayAlign * detail::kArrayAlign; }

template <typename T>
void place(std::string& out, FileHeader& h, detail::FileArray a, const detail::View<T>& v) {
  h.count[a] = v.size;
  h.offset[a] = aligned(out.size());
  out.resize(h.offset[a]);
  out.append(reinterpret_cast<const char*>(v.data), v.size * sizeof(T));
}

// Unmaps on release.
struct Mapping {
  Mapping(void* a, std::size_t n) : address(a), size(n) {}
  Mapping(const Mapping&) = delete;
  Mapping& operator=(const Mapping&) = delete;
  ~Mapping() { ::munmap(address, size); }
  void* address;
  std::size_t size;
};

std::shared_ptr<const void> map_file(const std::string& path, std::size_t& size) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw MapError(path + ": cannot open the index file: " + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    throw MapError(path + ": not a regular file");
  }
  size = static_cast<std::size_t>(st.st_size);
  if (size == 0) {
    ::close(fd);
    throw MapError(path + ": not a valid catf index file: empty");
  }
  // Populated now: the checksum reads every page anyway, and queries then never fault.
  void* address = ::mmap(nullptr, size, PROT_READ, MAP_PRIVATE | MAP_POPULATE, fd, 0);
  const int mmap_errno = errno;
  ::close(fd);
  if (address == MAP_FAILED) throw MapError(path + ": cannot map the index file: " + std::strerror(mmap_errno));
  return std::make_shared<Mapping>(address, size);
}

}  // namespace

void GridIndex::save(const std::string& path) const {
  const Impl& g = *impl_;
  FileHeader h{};
  std::memcpy(h.magic, detail::kFileMagic, sizeof(h.magic));
  h.version = detail::kFileVersion;
  h.endian = detail::kEndianMark;
  h.x0 = g.x0, h.y0 = g.y0, h.cell_size = g.cell_size, h.margin = g.margin, h.build_ms = g.stats.build_ms;
  const double extent[4] = {g.map_extent.min_x, g.map_extent.min_y, g.map_extent.max_x, g.map_extent.max_y};
  std::memcpy(h.extent, extent, sizeof(extent));
  h.nx = g.nx, h.ny = g.ny;
  h.polygons = g.stats.polygons, h.edges = g.stats.edges, h.edge_refs = g.stats.boundary_edge_refs;
  std::string out(sizeof(FileHeader), '\0');
  place(out, h, detail::kCornerX, g.corner_x);
  place(out, h, detail::kCornerY, g.corner_y);
  place(out, h, detail::kGroups, g.groups);
  place(out, h, detail::kBlocks, g.blocks);
  place(out, h, detail::kRunStarts, g.run_starts);
  place(out, h, detail::kWords, g.words);
  place(out, h, detail::kVertices, g.vertices);
  out.resize(aligned(out.size()));
  h.file_size = out.size() + sizeof(std::uint64_t);
  std::memcpy(out.data(), &h, sizeof(h));
  const std::uint64_t checksum = detail::file_checksum(out.data(), out.size());
  out.append(reinterpret_cast<const char*>(&checksum), sizeof(checksum));
  // Atomic: a reader sees the old file or the whole new one, never a part.
  try {
    write_file_atomically(path, out);
  } catch (const Error& e) {
    throw MapError(std::string("cannot write the index: ") + e.what());
  }
}

bool GridIndex::is_index_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char magic[sizeof(detail::kFileMagic)] = {};
  in.read(magic, sizeof(magic));
  return in.gcount() == static_cast<std::streamsize>(sizeof(magic)) &&
         std::memcmp(magic, detail::kFileMagic, sizeof(magic)) == 0;
}

GridIndex GridIndex::load(const std::string& path) {
  std::size_t size = 0;
  std::shared_ptr<const void> mapping = map_file(path, size);
  const char* data = static_cast<const char*>(static_cast<const Mapping*>(mapping.get())->address);
  auto impl = std::make_unique<Impl>();
  detail::bind_file(*impl, data, size, path);
  impl->mapping = std::move(mapping);
  return GridIndex(std::move(impl));
}

GridIndex GridIndex::load_from_memory(const std::string& bytes, const std::string& name) {
  // An aligned copy, so the views may point into it as into a mapped file.
  auto copy = std::make_shared<std::vector<std::uint64_t>>((bytes.size() + 7) / 8);
  if (!bytes.empty()) std::memcpy(copy->data(), bytes.data(), bytes.size());  // an empty vector's data() may be null
  auto impl = std::make_unique<Impl>();
  detail::bind_file(*impl, reinterpret_cast<const char*>(copy->data()), bytes.size(), name);
  impl->mapping = std::move(copy);
  return GridIndex(std::move(impl));
}

}  // namespace catf::map
