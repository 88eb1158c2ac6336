#pragma once
// An independent PNG reader for tests (8-bit RGB, non-interlaced only): checks the signature, the
// chunk CRCs (bitwise CRC-32, not the writer's), IHDR and the chunk order, inflates IDAT with zlib
// and undoes the five scanline filters. Fails the calling test on any defect.
#include <cstdint>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <zlib.h>
#include <catch2/catch.hpp>

namespace eemc::test {

struct DecodedPng {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  // rows top to bottom
  int chunks = 0;
  std::array<std::uint8_t, 3> at(int x, int y) const {
    const std::size_t i = (static_cast<std::size_t>(y) * width + x) * 3;
    return {rgb[i], rgb[i + 1], rgb[i + 2]};
  }
};

inline std::uint32_t bitwiseCrc32(const std::uint8_t* p, std::size_t n) {
  std::uint32_t c = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < n; ++i) {
    c ^= p[i];
    for (int k = 0; k < 8; ++k) c = (c & 1u) ? (c >> 1) ^ 0xEDB88320u : c >> 1;
  }
  return c ^ 0xFFFFFFFFu;
}

inline DecodedPng decodePng(const std::string& bytes) {
  DecodedPng out;
  const auto* b = reinterpret_cast<const std::uint8_t*>(bytes.data());
  REQUIRE(bytes.size() > 8);
  REQUIRE(bytes.compare(0, 8, std::string("\x89PNG\r\n\x1a\n", 8)) == 0);
  auto u32 = [&](std::size_t i) { return (std::uint32_t(b[i]) << 24) | (std::uint32_t(b[i + 1]) << 16) | (std::uint32_t(b[i + 2]) << 8) | b[i + 3]; };
  std::size_t pos = 8;
  std::vector<std::uint8_t> idat;
  bool sawIhdr = false, sawIend = false;
  while (pos < bytes.size()) {
    REQUIRE(pos + 12 <= bytes.size());
    const std::uint32_t len = u32(pos);
    REQUIRE(pos + 12 + len <= bytes.size());
    const std::string type = bytes.substr(pos + 4, 4);
    CHECK(u32(pos + 8 + len) == bitwiseCrc32(b + pos + 4, len + 4));
    const std::uint8_t* data = b + pos + 8;
    if (out.chunks == 0) REQUIRE(type == "IHDR");
    if (type == "IHDR") {
      REQUIRE(len == 13);
      out.width = static_cast<int>(u32(pos + 8));
      out.height = static_cast<int>(u32(pos + 12));
      REQUIRE(data[8] == 8);  // bit depth
      REQUIRE(data[9] == 2);  // RGB
      REQUIRE(data[10] == 0);
      REQUIRE(data[11] == 0);
      REQUIRE(data[12] == 0);  // no interlace
      sawIhdr = true;
    } else if (type == "IDAT") {
      idat.insert(idat.end(), data, data + len);
    } else if (type == "IEND") {
      REQUIRE(len == 0);
      sawIend = true;
    }
    ++out.chunks;
    pos += 12 + len;
    if (sawIend) break;
  }
  REQUIRE(sawIhdr);
  REQUIRE(sawIend);
  REQUIRE(pos == bytes.size());
  REQUIRE(out.width > 0);
  REQUIRE(out.height > 0);
  const std::size_t stride = static_cast<std::size_t>(out.width) * 3;
  std::vector<std::uint8_t> raw((stride + 1) * out.height);
  uLongf rawSize = static_cast<uLongf>(raw.size());
  REQUIRE(uncompress(raw.data(), &rawSize, idat.data(), static_cast<uLong>(idat.size())) == Z_OK);
  REQUIRE(rawSize == raw.size());
  out.rgb.resize(stride * out.height);
  for (int y = 0; y < out.height; ++y) {
    const std::uint8_t filter = raw[y * (stride + 1)];
    REQUIRE(filter <= 4);
    const std::uint8_t* in = &raw[y * (stride + 1) + 1];
    std::uint8_t* row = &out.rgb[y * stride];
    const std::uint8_t* up = y > 0 ? row - stride : nullptr;
    for (std::size_t i = 0; i < stride; ++i) {
      const int a = i >= 3 ? row[i - 3] : 0, u = up ? up[i] : 0, c = (up && i >= 3) ? up[i - 3] : 0;
      int pred = 0;
      switch (filter) {
        case 1:
          pred = a;
          break;
        case 2:
          pred = u;
          break;
        case 3:
          pred = (a + u) >> 1;
          break;
        case 4: {
          const int p = a + u - c, pa = std::abs(p - a), pb = std::abs(p - u), pc = std::abs(p - c);
          pred = (pa <= pb && pa <= pc) ? a : (pb <= pc ? u : c);
          break;
        }
        default:
          break;
      }
      row[i] = static_cast<std::uint8_t>(in[i] + pred);
    }
  }
  return out;
}

inline DecodedPng decodePngFile(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  INFO("PNG file: " << path);
  REQUIRE(f.good());
  const std::string bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  return decodePng(bytes);
}

}  // namespace eemc::test
