#pragma once
// The binary model pack's bytes: its header size, checksum, and the little-endian writer and bounds-checked
// reader the pack codec (model_pack_codec.hpp) is built on.
#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

namespace eemc {

namespace detail {

inline constexpr std::size_t kPackHeaderBytes = 32;

// FNV-1a over little-endian 64-bit words (then the tail bytes): a damaged byte changes it, and it
// runs at memory speed.
inline std::uint64_t packChecksum(std::span<const std::byte> bytes) {
  constexpr std::uint64_t kPrime = 0x100000001b3ull;
  std::uint64_t h = 0xcbf29ce484222325ull;
  std::size_t i = 0;
  for (; i + 8 <= bytes.size(); i += 8) {
    std::uint64_t w = 0;
    for (std::size_t k = 0; k < 8; ++k) w |= static_cast<std::uint64_t>(bytes[i + k]) << (8 * k);
    h = (h ^ w) * kPrime;
  }
  for (; i < bytes.size(); ++i) h = (h ^ static_cast<std::uint64_t>(bytes[i])) * kPrime;
  return h;
}

class PackWriter {
 public:
  void u8(std::uint8_t v) { out_.push_back(static_cast<char>(v)); }
  void u32(std::uint32_t v) {
    for (int i = 0; i < 4; ++i) u8(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void u64(std::uint64_t v) {
    for (int i = 0; i < 8; ++i) u8(static_cast<std::uint8_t>(v >> (8 * i)));
  }
  void i32(std::int32_t v) { u32(static_cast<std::uint32_t>(v)); }
  void f32(float v) { u32(std::bit_cast<std::uint32_t>(v)); }
  void f64(double v) { u64(std::bit_cast<std::uint64_t>(v)); }
  void size(std::size_t n) { u32(static_cast<std::uint32_t>(n)); }
  void str(std::string_view s) {
    size(s.size());
    out_.append(s.data(), s.size());
  }
  std::string& bytes() { return out_; }

 private:
  std::string out_;
};

// Reads the payload front to back. Running past the end sets a sticky failure naming the byte offset
// and the field, after which every read returns zeros, so a reader checks once per section.
class PackReader {
 public:
  PackReader(std::span<const std::byte> bytes, std::size_t base) : bytes_(bytes), base_(base) {}

  bool ok() const { return truncatedAt_.empty(); }
  const std::string& truncation() const { return truncatedAt_; }
  std::size_t remaining() const { return bytes_.size() - pos_; }
  bool atEnd() const { return pos_ == bytes_.size(); }
  std::size_t offset() const { return base_ + pos_; }

  std::uint8_t u8(std::string_view field) {
    if (!take(1, field)) return 0;
    return static_cast<std::uint8_t>(bytes_[pos_++]);
  }
  std::uint32_t u32(std::string_view field) {
    if (!take(4, field)) return 0;
    std::uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(bytes_[pos_++]) << (8 * i);
    return v;
  }
  std::uint64_t u64(std::string_view field) {
    if (!take(8, field)) return 0;
    std::uint64_t v = 0;
    for (int i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(bytes_[pos_++]) << (8 * i);
    return v;
  }
  std::int32_t i32(std::string_view field) { return static_cast<std::int32_t>(u32(field)); }
  float f32(std::string_view field) { return std::bit_cast<float>(u32(field)); }
  double f64(std::string_view field) { return std::bit_cast<double>(u64(field)); }
  // n 32-bit little-endian words (floats or integers) into `out`, as one copy on little-endian hosts.
  template <class T>
  void words(T* out, std::size_t n, std::string_view field) {
    static_assert(sizeof(T) % 4 == 0 && std::is_trivially_copyable_v<T>);
    const std::size_t bytes = n * sizeof(T);
    if (!take(bytes, field)) return;
    if constexpr (std::endian::native == std::endian::little) {
      if (bytes) std::memcpy(static_cast<void*>(out), bytes_.data() + pos_, bytes);
      pos_ += bytes;
    } else {
      // Word by word into the object's bytes (a float or a struct is not a uint32_t to write through).
      auto* dst = reinterpret_cast<unsigned char*>(out);
      for (std::size_t i = 0; i < bytes / 4; ++i) {
        const std::uint32_t w = u32(field);
        std::memcpy(dst + 4 * i, &w, 4);
      }
    }
  }
  std::string str(std::string_view field) {
    const std::uint32_t n = u32(field);
    if (!take(n, field)) return {};
    std::string s(reinterpret_cast<const char*>(bytes_.data() + pos_), n);
    pos_ += n;
    return s;
  }
  // A count of elements of `elementBytes` each, checked against what is left before anyone sizes a
  // vector by it: a damaged count cannot ask for gigabytes.
  std::size_t count(std::size_t elementBytes, std::string_view field) {
    const std::uint32_t n = u32(field);
    if (!ok()) return 0;
    if (elementBytes > 0 && n > remaining() / elementBytes) {
      fail(field, "says " + std::to_string(n) + " entries, more than the " + std::to_string(remaining()) + " bytes left hold");
      return 0;
    }
    return n;
  }
  void fail(std::string_view field, std::string why) {
    if (ok()) truncatedAt_ = "byte " + std::to_string(offset()) + ": " + std::string(field) + ": " + why;
  }

 private:
  bool take(std::size_t n, std::string_view field) {
    if (!ok()) return false;
    if (n > remaining()) {
      fail(field, "the file ends " + std::to_string(n - remaining()) + " bytes short (truncated)");
      return false;
    }
    return true;
  }

  std::span<const std::byte> bytes_;
  std::size_t base_;
  std::size_t pos_ = 0;
  std::string truncatedAt_;
};

}  // namespace detail

}  // namespace eemc
