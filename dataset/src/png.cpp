// PNG files through zlib (8-bit, non-interlaced), written atomically. Hand-written rather than
// OpenCV's imgcodecs, whose Debian build pulls in some 120 shared libraries (GDAL and friends)
// that every run of catf would then load.
#include <zlib.h>

#include <cstring>

#include "catf/dataset/raster.h"
#include "io_util.h"

namespace catf::dataset {
namespace {

void put32(std::string& out, std::uint32_t v) {
  const char b[4] = {static_cast<char>(v >> 24), static_cast<char>(v >> 16), static_cast<char>(v >> 8), static_cast<char>(v)};
  out.append(b, 4);
}

std::uint32_t get32(const unsigned char* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) | p[3];
}

void chunk(std::string& out, const char* type, const std::string& data) {
  put32(out, static_cast<std::uint32_t>(data.size()));
  const std::size_t start = out.size();
  out.append(type, 4);
  out += data;
  put32(out, static_cast<std::uint32_t>(crc32(0, reinterpret_cast<const Bytef*>(out.data() + start), static_cast<uInt>(out.size() - start))));
}

const char kSignature[8] = {'\x89', 'P', 'N', 'G', '\r', '\n', '\x1a', '\n'};

}  // namespace

void write_png(const std::string& path, const Image& image) {
  if (image.width < 1 || image.height < 1 || image.rgb.size() != static_cast<std::size_t>(image.width) * image.height * 3)
    throw DataError(path + ": image has no pixels or a wrong buffer size");
  const std::size_t row = static_cast<std::size_t>(image.width) * 3;
  std::string raw;
  raw.reserve((row + 1) * static_cast<std::size_t>(image.height));
  for (int v = 0; v < image.height; ++v) {  // filter 1 (Sub) on every row
    const std::uint8_t* p = image.rgb.data() + static_cast<std::size_t>(v) * row;
    raw += '\x01';
    for (std::size_t i = 0; i < row; ++i) raw += static_cast<char>(i < 3 ? p[i] : static_cast<std::uint8_t>(p[i] - p[i - 3]));
  }
  uLongf size = compressBound(static_cast<uLong>(raw.size()));
  std::string z(size, '\0');
  if (compress2(reinterpret_cast<Bytef*>(z.data()), &size, reinterpret_cast<const Bytef*>(raw.data()), static_cast<uLong>(raw.size()), 6) != Z_OK)
    throw DataError(path + ": PNG compression failed");
  z.resize(size);
  std::string png(kSignature, 8), ihdr;
  put32(ihdr, static_cast<std::uint32_t>(image.width));
  put32(ihdr, static_cast<std::uint32_t>(image.height));
  ihdr += std::string("\x08\x02\x00\x00\x00", 5);  // 8 bits, RGB, deflate, adaptive filters, no interlace
  chunk(png, "IHDR", ihdr);
  chunk(png, "IDAT", z);
  chunk(png, "IEND", "");
  catf::write_file_atomically(path, png);
}

Image read_png(const std::string& path) {
  const std::string bytes = read_file_as<DataError>(path, {std::size_t{1} << 30, "PNG file", false});
  const auto* b = reinterpret_cast<const unsigned char*>(bytes.data());
  if (bytes.size() < 8 || std::memcmp(b, kSignature, 8) != 0) throw DataError(path + ": not a PNG file");
  std::size_t pos = 8;
  std::uint32_t w = 0, h = 0;
  int channels = 0;
  std::string idat;
  bool end = false;
  while (!end) {
    if (pos + 12 > bytes.size()) throw DataError(path + ": truncated PNG");
    const std::uint32_t len = get32(b + pos);
    if (len > bytes.size() - pos - 12) throw DataError(path + ": truncated PNG chunk");
    const std::string type(bytes.data() + pos + 4, 4);
    const unsigned char* data = b + pos + 8;
    if (crc32(0, b + pos + 4, len + 4) != get32(data + len)) throw DataError(path + ": PNG chunk " + type + " fails its CRC");
    if (type == "IHDR") {
      if (len != 13) throw DataError(path + ": bad IHDR");
      w = get32(data), h = get32(data + 4);
      const int depth = data[8], color = data[9], interlace = data[12];
      channels = color == 0 ? 1 : color == 2 ? 3 : color == 4 ? 2 : color == 6 ? 4 : 0;
      if (depth != 8 || channels == 0 || interlace != 0)
        throw DataError(path + ": only 8-bit grey, grey+alpha, RGB or RGBA PNGs without interlacing are supported");
      if (w == 0 || h == 0 || static_cast<std::uint64_t>(w) * h > (std::uint64_t{1} << 28)) throw DataError(path + ": PNG size out of range");
    } else if (type == "IDAT") {
      idat.append(reinterpret_cast<const char*>(data), len);
    } else if (type == "IEND") {
      end = true;
    }
    pos += 12 + len;
  }
  if (!channels) throw DataError(path + ": PNG without IHDR");
  const std::size_t stride = static_cast<std::size_t>(w) * static_cast<std::size_t>(channels);
  std::vector<unsigned char> raw((stride + 1) * h);
  uLongf size = static_cast<uLongf>(raw.size());
  if (uncompress(raw.data(), &size, reinterpret_cast<const Bytef*>(idat.data()), static_cast<uLong>(idat.size())) != Z_OK ||
      size != raw.size())
    throw DataError(path + ": corrupt PNG image data");
  std::vector<unsigned char> pix(stride * h);
  const std::size_t bpp = static_cast<std::size_t>(channels);
  for (std::size_t y = 0; y < h; ++y) {
    const unsigned char filter = raw[y * (stride + 1)];
    const unsigned char* in = raw.data() + y * (stride + 1) + 1;
    unsigned char* out = pix.data() + y * stride;
    const unsigned char* up = y ? out - stride : nullptr;
    for (std::size_t i = 0; i < stride; ++i) {
      const int a = i >= bpp ? out[i - bpp] : 0, u = up ? up[i] : 0, c = (up && i >= bpp) ? up[i - bpp] : 0;
      int pred = 0;
      switch (filter) {
        case 0: pred = 0; break;
        case 1: pred = a; break;
        case 2: pred = u; break;
        case 3: pred = (a + u) / 2; break;
        case 4: {
          const int p = a + u - c, pa = std::abs(p - a), pb = std::abs(p - u), pc = std::abs(p - c);
          pred = pa <= pb && pa <= pc ? a : pb <= pc ? u : c;
          break;
        }
        default: throw DataError(path + ": bad PNG filter type");
      }
      out[i] = static_cast<unsigned char>(in[i] + pred);
    }
  }
  Image img;
  img.width = static_cast<int>(w);
  img.height = static_cast<int>(h);
  img.rgb.resize(static_cast<std::size_t>(w) * h * 3);
  for (std::size_t p = 0; p < static_cast<std::size_t>(w) * h; ++p) {
    const unsigned char* s = pix.data() + p * bpp;
    for (int k = 0; k < 3; ++k) img.rgb[p * 3 + static_cast<std::size_t>(k)] = channels >= 3 ? s[k] : s[0];
  }
  return img;
}

}  // namespace catf::dataset
