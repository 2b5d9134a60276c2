#include "zarr.h"

#include <blosc.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "catf/dataset/error.h"
#include "io_util.h"

namespace catf::dataset::detail {
namespace {

using nlohmann::json;

constexpr std::size_t kMaxItem = 1 << 20;          // bytes per record
constexpr std::size_t kMaxChunkBytes = std::size_t{1} << 31;
// Decoded bytes per stored byte one read may take (docs/reliability.md): blosc's LZ4 and BloscLZ
// reach about 255, its zlib about 1,032; l5kit's arrays store 3-10 times less than they hold.
constexpr double kMaxZarrRatio = 1024.0;

std::vector<std::uint8_t> base64(const std::string& s, const std::string& where) {
  static const std::string alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::vector<std::uint8_t> out;
  unsigned buffer = 0;
  int bits = 0;
  for (const char c : s) {
    if (c == '=') break;
    const std::size_t v = alphabet.find(c);
    if (v == std::string::npos) throw DataError(where + ": fill_value is not base64");
    buffer = (buffer << 6) | static_cast<unsigned>(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<std::uint8_t>((buffer >> bits) & 0xFF));
    }
  }
  return out;
}

// "<f8" -> kind 'f', size 8. Refuses big-endian and unknown kinds.
void parse_typestr(const std::string& t, ZarrField& f, const std::string& where) {
  if (t.size() < 3) throw DataError(where + ": dtype '" + t + "' is not a numpy type string");
  const char order = t[0];
  f.kind = t[1];
  std::size_t n = 0;
  for (std::size_t i = 2; i < t.size(); ++i) {
    if (t[i] < '0' || t[i] > '9' || n > kMaxItem) throw DataError(where + ": dtype '" + t + "' has a bad size");
    n = n * 10 + static_cast<std::size_t>(t[i] - '0');
  }
  if (n == 0) throw DataError(where + ": dtype '" + t + "' has size 0");
  switch (f.kind) {
    case 'f':
      if (n != 4 && n != 8) throw DataError(where + ": float dtype '" + t + "' (only 4 and 8 bytes)");
      break;
    case 'i':
    case 'u':
      if (n != 1 && n != 2 && n != 4 && n != 8) throw DataError(where + ": integer dtype '" + t + "'");
      break;
    case 'b':
      if (n != 1) throw DataError(where + ": bool dtype '" + t + "'");
      break;
    case 'U': n *= 4; break;
    case 'S':
    case 'V': break;
    default: throw DataError(where + ": dtype kind '" + std::string(1, f.kind) + "' in '" + t + "' is not supported");
  }
  if (order == '>' && n > 1 && f.kind != 'S' && f.kind != 'V') throw DataError(where + ": big-endian dtype '" + t + "' is not supported");
  if (order != '<' && order != '|' && order != '=' && order != '>') throw DataError(where + ": dtype '" + t + "' has no byte order");
  f.size = n;
}

std::size_t checked_size(const json& j, const std::string& where) {
  if (!j.is_number_integer() || j.get<long long>() < 0) throw DataError(where + " is not a non-negative integer");
  return static_cast<std::size_t>(j.get<long long>());
}

// One field of a structured dtype: [name, type] or [name, type, shape].
ZarrField structured_field(const json& d, const std::string& name) {
  if (!d.is_array() || d.size() < 2 || d.size() > 3 || !d[0].is_string() || !d[1].is_string())
    throw DataError(name + ": a structured dtype entry is not [name, type] or [name, type, shape]");
  ZarrField f;
  f.name = d[0].get<std::string>();
  parse_typestr(d[1].get<std::string>(), f, name + ": field " + f.name);
  if (d.size() == 3) {
    if (!d[2].is_array()) throw DataError(name + ": field " + f.name + ": shape is not an array");
    for (const json& s : d[2]) {
      const std::size_t v = checked_size(s, name + ": field " + f.name + " shape");
      if (v > kMaxItem) throw DataError(name + ": field " + f.name + ": shape too large");
      f.count *= v;
      if (f.count > kMaxItem) throw DataError(name + ": field " + f.name + ": shape too large");
    }
  }
  return f;
}

// The dtype's fields, laid out one after the other: a type string (one unnamed field) or a list;
// `itemsize`: the bytes of a record.
std::vector<ZarrField> fields_of(const json& dtype, const std::string& name, std::size_t& itemsize) {
  std::vector<ZarrField> fields;
  if (dtype.is_string()) {
    ZarrField f;
    f.name = "";
    parse_typestr(dtype.get<std::string>(), f, name);
    fields.push_back(f);
  } else if (dtype.is_array()) {
    for (const json& d : dtype) fields.push_back(structured_field(d, name));
  } else {
    throw DataError(name + ": dtype is neither a type string nor a list of fields");
  }
  std::size_t offset = 0;
  for (ZarrField& f : fields) {
    f.offset = offset;
    offset += f.size * f.count;
    if (offset > kMaxItem) throw DataError(name + ": records larger than 1 MiB are not supported");
  }
  itemsize = offset;
  return fields;
}

// Whether the chunks are blosc-compressed (else stored raw); any other compressor is refused.
bool blosc_compressed(const json& comp, const std::string& name) {
  if (comp.is_null()) return false;
  if (comp.is_object() && comp.contains("id") && comp["id"] == "blosc") return true;
  const bool named = comp.is_object() && comp.contains("id") && comp["id"].is_string();
  throw DataError(name + ": compressor '" + (named ? comp["id"].get<std::string>() : std::string("?")) +
                  "' is not supported (blosc or none)");
}

}  // namespace

ZarrArray ZarrArray::open(const std::string& directory) {
  const std::string meta = (std::filesystem::path(directory) / ".zarray").string();
  std::error_code ec;
  if (!std::filesystem::exists(meta, ec)) throw DataError(directory + ": not a zarr array (no .zarray)");
  return from_metadata(read_file_as<DataError>(meta, text_input("zarr metadata", false, std::size_t{64} << 20)), meta, directory);
}

ZarrArray ZarrArray::from_metadata(const std::string& text, const std::string& name, const std::string& directory) {
  json j;
  try {
    j = json::parse(text);
  } catch (const std::exception& e) {
    throw DataError(name + ": malformed JSON (" + e.what() + ")");
  }
  if (!j.is_object()) throw DataError(name + ": not a JSON object");
  ZarrArray a;
  a.name_ = name;
  a.directory_ = directory;
  try {
    // Checked as an integer before reading it: converting a huge float to int is undefined.
    const auto format = j.find("zarr_format");
    if (format == j.end() || !format->is_number_integer() || format->get<long long>() != 2)
      throw DataError(name + ": zarr_format is not 2");
    const json& shape = j.at("shape");
    const json& chunks = j.at("chunks");
    if (!shape.is_array() || shape.size() != 1 || !chunks.is_array() || chunks.size() != 1)
      throw DataError(name + ": only one-dimensional arrays are supported (shape and chunks of length 1)");
    a.length_ = checked_size(shape[0], name + ": shape[0]");
    a.chunk_ = checked_size(chunks[0], name + ": chunks[0]");
    if (a.chunk_ == 0) throw DataError(name + ": chunks[0] is 0");
    if (j.contains("order") && j["order"] != "C" && j["order"] != "F") throw DataError(name + ": order is neither C nor F");
    if (j.contains("filters") && !j["filters"].is_null() && !(j["filters"].is_array() && j["filters"].empty()))
      throw DataError(name + ": filters are not supported");
    a.fields_ = fields_of(j.at("dtype"), name, a.itemsize_);
    if (a.itemsize_ == 0) throw DataError(name + ": empty dtype");
    if (a.chunk_ > kMaxChunkBytes / a.itemsize_) throw DataError(name + ": chunks larger than 2 GiB are not supported");
    a.blosc_ = blosc_compressed(j.at("compressor"), name);
    a.fill_.assign(a.itemsize_, 0);
    if (j.contains("fill_value") && j["fill_value"].is_string()) {
      const std::vector<std::uint8_t> fill = base64(j["fill_value"].get<std::string>(), name);
      if (fill.size() == a.itemsize_) a.fill_ = fill;
    }
  } catch (const json::exception& e) {
    throw DataError(name + ": " + e.what());
  }
  return a;
}

const ZarrField& ZarrArray::field(const std::string& name, char kind, std::size_t count) const {
  for (const ZarrField& f : fields_) {
    if (f.name != name) continue;
    if (f.kind != kind || f.count != count)
      throw DataError(name_ + ": field '" + name + "' has kind '" + std::string(1, f.kind) + "' x " + std::to_string(f.count) +
                      ", expected '" + std::string(1, kind) + "' x " + std::to_string(count));
    return f;
  }
  throw DataError(name_ + ": no field '" + name + "' in the dtype");
}

void ZarrArray::decode_chunk(const std::string& stored, const std::string& chunk_name, std::vector<std::uint8_t>& out) const {
  // The sizes are checked against the stored chunk before the buffer is sized from .zarray.
  const std::size_t want = chunk_ * itemsize_;
  if (!blosc_) {
    if (stored.size() != want)
      throw DataError(chunk_name + ": raw chunk has " + std::to_string(stored.size()) + " bytes, expected " + std::to_string(want));
    out.assign(stored.begin(), stored.end());
    return;
  }
  std::size_t nbytes = 0;
  if (stored.size() < BLOSC_MIN_HEADER_LENGTH || blosc_cbuffer_validate(stored.data(), stored.size(), &nbytes) != 0)
    throw DataError(chunk_name + ": not a valid blosc buffer");
  if (nbytes != want)
    throw DataError(chunk_name + ": blosc chunk holds " + std::to_string(nbytes) + " bytes, expected " + std::to_string(want) +
                    " (" + std::to_string(chunk_) + " records of " + std::to_string(itemsize_) + ")");
  out.resize(want);
  const int n = blosc_decompress_ctx(stored.data(), out.data(), out.size(), 1);
  if (n < 0 || static_cast<std::size_t>(n) != want) throw DataError(chunk_name + ": blosc decompression failed (" + std::to_string(n) + ")");
}

void ZarrArray::read(std::size_t begin, std::size_t end, std::vector<std::uint8_t>& out) const {
  if (begin > end || end > length_) throw DataError(name_ + ": records [" + std::to_string(begin) + ", " + std::to_string(end) + ") out of range");
  // The shape in .zarray is the file's word (missing chunks read as the fill value): a read is
  // bounded before it is allocated, so a forged shape is an error naming the array.
  constexpr std::size_t kMaxReadBytes = std::size_t{8} << 30;
  if (end - begin > kMaxReadBytes / itemsize_)
    throw DataError(name_ + ": " + std::to_string(end - begin) + " records of " + std::to_string(itemsize_) +
                    " bytes are more than the 8 GiB one read may take (its .zarray's shape)");
  // Nor may it ask for more than its chunks can hold: past 64 MiB, at most kMaxZarrRatio times the
  // bytes its chunk files in the range store (a few bytes of metadata and no chunks asked for
  // gigabytes of fill values before).
  const std::size_t want = (end - begin) * itemsize_;
  if (want > (std::size_t{64} << 20)) {
    std::size_t stored = 0;
    for (std::size_t k = begin / chunk_; k * chunk_ < end; ++k) {
      std::error_code ec;
      const std::uintmax_t size = std::filesystem::file_size(std::filesystem::path(directory_) / std::to_string(k), ec);
      if (!ec) stored += static_cast<std::size_t>(size);
    }
    if (static_cast<double>(want) > kMaxZarrRatio * static_cast<double>(stored))
      throw DataError(name_ + ": its .zarray's shape asks for " + std::to_string(end - begin) + " records (" +
                      std::to_string(want) + " bytes) but its chunks in that range store " + std::to_string(stored) +
                      " bytes, more than " + std::to_string(static_cast<int>(kMaxZarrRatio)) + " times as much: a forged shape?");
  }
  out.resize(want);
  std::vector<std::uint8_t> chunk;
  for (std::size_t k = begin / chunk_; k * chunk_ < end; ++k) {
    const std::filesystem::path file = std::filesystem::path(directory_) / std::to_string(k);
    const std::size_t lo = std::max(begin, k * chunk_), hi = std::min(end, (k + 1) * chunk_);
    std::error_code ec;
    if (!std::filesystem::exists(file, ec)) {
      for (std::size_t r = lo; r < hi; ++r) std::memcpy(out.data() + (r - begin) * itemsize_, fill_.data(), itemsize_);
      continue;
    }
    decode_chunk(read_file_as<DataError>(file.string(), {std::size_t{2} << 30, "zarr chunk", false}), file.string(), chunk);
    std::memcpy(out.data() + (lo - begin) * itemsize_, chunk.data() + (lo - k * chunk_) * itemsize_, (hi - lo) * itemsize_);
  }
}

double field_double(const std::uint8_t* rec, const ZarrField& f, std::size_t i) {
  const std::uint8_t* p = rec + f.offset + i * f.size;
  if (f.kind == 'f') {
    if (f.size == 4) {
      float v;
      std::memcpy(&v, p, 4);
      return v;
    }
    double v;
    std::memcpy(&v, p, 8);
    return v;
  }
  if (f.kind == 'u') return static_cast<double>(field_uint(rec, f, i));
  return static_cast<double>(field_int(rec, f, i));
}

std::int64_t field_int(const std::uint8_t* rec, const ZarrField& f, std::size_t i) {
  const std::uint8_t* p = rec + f.offset + i * f.size;
  if (f.kind == 'u') return static_cast<std::int64_t>(field_uint(rec, f, i));
  switch (f.size) {
    case 1: { std::int8_t v; std::memcpy(&v, p, 1); return v; }
    case 2: { std::int16_t v; std::memcpy(&v, p, 2); return v; }
    case 4: { std::int32_t v; std::memcpy(&v, p, 4); return v; }
    default: { std::int64_t v; std::memcpy(&v, p, 8); return v; }
  }
}

std::uint64_t field_uint(const std::uint8_t* rec, const ZarrField& f, std::size_t i) {
  const std::uint8_t* p = rec + f.offset + i * f.size;
  switch (f.size) {
    case 1: return *p;
    case 2: { std::uint16_t v; std::memcpy(&v, p, 2); return v; }
    case 4: { std::uint32_t v; std::memcpy(&v, p, 4); return v; }
    default: { std::uint64_t v; std::memcpy(&v, p, 8); return v; }
  }
}

std::string field_text(const std::uint8_t* rec, const ZarrField& f) {
  std::string out;
  const std::uint8_t* p = rec + f.offset;
  if (f.kind == 'U') {
    for (std::size_t c = 0; c + 4 <= f.size; c += 4) {
      std::uint32_t cp;
      std::memcpy(&cp, p + c, 4);
      if (cp == 0) break;
      if (cp < 0x80) out += static_cast<char>(cp);
      else if (cp < 0x800) out += static_cast<char>(0xC0 | (cp >> 6)), out += static_cast<char>(0x80 | (cp & 0x3F));
      else if (cp < 0x10000) out += static_cast<char>(0xE0 | (cp >> 12)), out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F)), out += static_cast<char>(0x80 | (cp & 0x3F));
      else out += '?';
    }
  } else {
    for (std::size_t c = 0; c < f.size && p[c]; ++c) out += static_cast<char>(p[c]);
  }
  return out;
}

}  // namespace catf::dataset::detail
