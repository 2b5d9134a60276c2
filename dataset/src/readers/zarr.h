// A small reader of one-dimensional zarr v2 arrays with structured dtypes (what l5kit writes):
// .zarray metadata, chunks compressed by blosc (any codec libblosc has) or stored raw, missing
// chunks filled with fill_value. Little-endian fields only.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace catf::dataset::detail {

struct ZarrField {
  std::string name;
  char kind = 'f';              // 'f' float, 'i' signed, 'u' unsigned, 'b' bool, 'U' UCS-4 text, 'S' bytes
  std::size_t size = 0;         // bytes of one element (for 'U': 4 x characters)
  std::size_t count = 1;        // elements (product of the subarray shape)
  std::size_t offset = 0;       // byte offset inside a record
};

class ZarrArray {
 public:
  // Reads DIR/.zarray; throws DataError naming the file on anything unsupported or malformed.
  static ZarrArray open(const std::string& directory);
  static ZarrArray from_metadata(const std::string& json_text, const std::string& name, const std::string& directory);

  std::size_t length() const { return length_; }
  std::size_t chunk_length() const { return chunk_; }
  std::size_t itemsize() const { return itemsize_; }
  const std::vector<ZarrField>& fields() const { return fields_; }
  // The field with this name, checked to be of `kind` with `count` elements (size any of `sizes`).
  const ZarrField& field(const std::string& name, char kind, std::size_t count) const;

  // Records [begin, end) into out (itemsize() bytes each), decompressing the chunks they lie in.
  void read(std::size_t begin, std::size_t end, std::vector<std::uint8_t>& out) const;
  // Decodes the bytes of one chunk file (as stored) into chunk_length() records.
  void decode_chunk(const std::string& stored, const std::string& chunk_name, std::vector<std::uint8_t>& out) const;
  const std::string& name() const { return name_; }

 private:
  std::string name_, directory_;
  std::size_t length_ = 0, chunk_ = 0, itemsize_ = 0;
  std::vector<ZarrField> fields_;
  bool blosc_ = false;
  std::vector<std::uint8_t> fill_;  // one record
};

// Element i of a numeric field of the record at rec, converted.
double field_double(const std::uint8_t* rec, const ZarrField& f, std::size_t i = 0);
std::int64_t field_int(const std::uint8_t* rec, const ZarrField& f, std::size_t i = 0);
std::uint64_t field_uint(const std::uint8_t* rec, const ZarrField& f, std::size_t i = 0);
std::string field_text(const std::uint8_t* rec, const ZarrField& f);

}  // namespace catf::dataset::detail
