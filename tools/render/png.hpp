#pragma once
// PNG encoding of an RGB image (8 bits per channel, colour type 2, no interlace): per-row adaptive
// filter (None/Sub/Up/Average/Paeth, smallest sum of absolute differences), zlib deflate for IDAT,
// CRC-32 per chunk. writePngFile() writes a temporary file and renames it, so a failure never
// leaves a partial PNG.
#include <array>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include <zlib.h>

#include <eemc/bvh/bvh.hpp>  // writeFileAtomically
#include <eemc/core/result.hpp>

#include "image.hpp"

namespace eemc::render {

namespace detail {
inline void putU32(std::string& out, std::uint32_t v) {
  out.push_back(static_cast<char>(v >> 24));
  out.push_back(static_cast<char>(v >> 16));
  out.push_back(static_cast<char>(v >> 8));
  out.push_back(static_cast<char>(v));
}
inline void putChunk(std::string& out, const char type[4], const std::uint8_t* data, std::size_t size) {
  putU32(out, static_cast<std::uint32_t>(size));
  const std::size_t start = out.size();
  out.append(type, 4);
  out.append(reinterpret_cast<const char*>(data), size);
  const uLong crc = ::crc32(0L, reinterpret_cast<const Bytef*>(out.data() + start), static_cast<uInt>(size + 4));
  putU32(out, static_cast<std::uint32_t>(crc));
}
inline int paeth(int a, int b, int c) {
  const int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
  return (pa <= pb && pa <= pc) ? a : (pb <= pc ? b : c);
}
}  // namespace detail

// The filtered scanlines (one filter byte + 3*width bytes per row), before compression.
inline std::vector<std::uint8_t> pngFilteredScanlines(const Image& img) {
  const std::size_t stride = static_cast<std::size_t>(img.width()) * 3;
  std::vector<std::uint8_t> out;
  out.reserve((stride + 1) * img.height());
  std::array<std::vector<std::uint8_t>, 5> cand;
  for (auto& c : cand) c.resize(stride);
  const std::uint8_t* data = img.data().data();
  for (int y = 0; y < img.height(); ++y) {
    const std::uint8_t* row = data + y * stride;
    const std::uint8_t* up = y > 0 ? row - stride : nullptr;
    for (std::size_t i = 0; i < stride; ++i) {
      const int a = i >= 3 ? row[i - 3] : 0, b = up ? up[i] : 0, c = (up && i >= 3) ? up[i - 3] : 0, x = row[i];
      cand[0][i] = static_cast<std::uint8_t>(x);
      cand[1][i] = static_cast<std::uint8_t>(x - a);
      cand[2][i] = static_cast<std::uint8_t>(x - b);
      cand[3][i] = static_cast<std::uint8_t>(x - (a + b) / 2);
      cand[4][i] = static_cast<std::uint8_t>(x - detail::paeth(a, b, c));
    }
    int best = 0;
    long bestCost = -1;
    for (int f = 0; f < 5; ++f) {
      long cost = 0;
      for (std::uint8_t v : cand[f]) cost += v < 128 ? v : 256 - v;
      if (bestCost < 0 || cost < bestCost) {
        bestCost = cost;
        best = f;
      }
    }
    out.push_back(static_cast<std::uint8_t>(best));
    out.insert(out.end(), cand[best].begin(), cand[best].end());
  }
  return out;
}

inline Result<std::string> encodePng(const Image& img, int compressionLevel = 9) {
  if (img.width() <= 0 || img.height() <= 0) return makeError(ErrorCode::kInvalidArgument, "PNG: image is empty");
  const std::vector<std::uint8_t> raw = pngFilteredScanlines(img);
  uLongf size = compressBound(static_cast<uLong>(raw.size()));
  std::vector<std::uint8_t> z(size);
  if (compress2(z.data(), &size, raw.data(), static_cast<uLong>(raw.size()), compressionLevel) != Z_OK)
    return makeError(ErrorCode::kIoError, "PNG: zlib compression failed");
  z.resize(size);

  std::string out("\x89PNG\r\n\x1a\n", 8);
  std::string ihdr;
  detail::putU32(ihdr, static_cast<std::uint32_t>(img.width()));
  detail::putU32(ihdr, static_cast<std::uint32_t>(img.height()));
  ihdr += std::string("\x08\x02\x00\x00\x00", 5);  // depth 8, RGB, deflate, adaptive filter, no interlace
  detail::putChunk(out, "IHDR", reinterpret_cast<const std::uint8_t*>(ihdr.data()), ihdr.size());
  detail::putChunk(out, "IDAT", z.data(), z.size());
  detail::putChunk(out, "IEND", nullptr, 0);
  return out;
}

inline Status writePngFile(const std::string& path, const Image& img, const FileWriteOptions& options = {}) {
  auto png = encodePng(img);
  if (!png) return Error{png.error().code, path + ": " + png.error().message};
  return writeFileAtomically(path, *png, options);
}

}  // namespace eemc::render
