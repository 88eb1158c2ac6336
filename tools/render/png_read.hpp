#pragma once
// Reading back the PNGs we write (8-bit RGB, non-interlaced): for checkers and tools. Verifies
// the signature, chunk CRCs and IHDR, inflates IDAT with zlib and undoes the scanline filters.
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <zlib.h>

#include <eemc/core/result.hpp>

#include "image.hpp"

namespace eemc::render {

inline Result<Image> decodePng(const std::string& bytes, const std::string& name = "PNG") {
  auto bad = [&](const std::string& why) { return makeError(ErrorCode::kParseError, name + ": " + why); };
  if (bytes.size() < 8 || bytes.compare(0, 8, std::string("\x89PNG\r\n\x1a\n", 8)) != 0) return bad("not a PNG file");
  const auto* b = reinterpret_cast<const std::uint8_t*>(bytes.data());
  auto u32 = [&](std::size_t i) { return (std::uint32_t(b[i]) << 24) | (std::uint32_t(b[i + 1]) << 16) | (std::uint32_t(b[i + 2]) << 8) | b[i + 3]; };
  std::size_t pos = 8;
  int width = 0, height = 0;
  std::vector<std::uint8_t> idat;
  bool end = false;
  while (!end) {
    if (pos + 12 > bytes.size()) return bad("truncated chunk");
    const std::uint32_t len = u32(pos);
    if (len > bytes.size() - pos - 12) return bad("truncated chunk");
    const std::string type = bytes.substr(pos + 4, 4);
    if (u32(pos + 8 + len) != static_cast<std::uint32_t>(::crc32(0L, b + pos + 4, len + 4))) return bad("CRC mismatch in " + type);
    const std::uint8_t* d = b + pos + 8;
    if (type == "IHDR") {
      if (len != 13) return bad("bad IHDR");
      width = static_cast<int>(u32(pos + 8));
      height = static_cast<int>(u32(pos + 12));
      if (d[8] != 8 || d[9] != 2 || d[12] != 0) return bad("only 8-bit RGB non-interlaced PNGs are read");
      if (width <= 0 || height <= 0 || width > 16384 || height > 16384) return bad("image size out of range");
    } else if (type == "IDAT") {
      idat.insert(idat.end(), d, d + len);
    } else if (type == "IEND") {
      end = true;
    }
    pos += 12 + len;
  }
  if (width == 0) return bad("no IHDR");
  const std::size_t stride = static_cast<std::size_t>(width) * 3;
  std::vector<std::uint8_t> raw((stride + 1) * height);
  uLongf rawSize = static_cast<uLongf>(raw.size());
  if (uncompress(raw.data(), &rawSize, idat.data(), static_cast<uLong>(idat.size())) != Z_OK || rawSize != raw.size())
    return bad("IDAT does not inflate to the image size");
  Image img(width, height);
  std::uint8_t* out = img.data().data();
  for (int y = 0; y < height; ++y) {
    const std::uint8_t filter = raw[y * (stride + 1)];
    if (filter > 4) return bad("bad scanline filter");
    const std::uint8_t* in = &raw[y * (stride + 1) + 1];
    std::uint8_t* row = out + y * stride;
    const std::uint8_t* up = y > 0 ? row - stride : nullptr;
    for (std::size_t i = 0; i < stride; ++i) {
      const int a = i >= 3 ? row[i - 3] : 0, u = up ? up[i] : 0, c = (up && i >= 3) ? up[i - 3] : 0;
      int pred = 0;
      if (filter == 1)
        pred = a;
      else if (filter == 2)
        pred = u;
      else if (filter == 3)
        pred = (a + u) >> 1;
      else if (filter == 4) {
        const int p = a + u - c, pa = std::abs(p - a), pb = std::abs(p - u), pc = std::abs(p - c);
        pred = (pa <= pb && pa <= pc) ? a : (pb <= pc ? u : c);
      }
      row[i] = static_cast<std::uint8_t>(in[i] + pred);
    }
  }
  return img;
}

inline Result<Image> readPngFile(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return makeError(ErrorCode::kIoError, path + ": cannot open");
  const std::string bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  return decodePng(bytes, path);
}

}  // namespace eemc::render
