#pragma once
// StateArchive: one visitor over a component's mutable state that measures it, writes it into a
// caller's buffer, hashes it, checks a saved copy or reads one back, so that each component lists its
// state once (a static visitState(archive, self) next to its members) and the five uses cannot drift
// apart. EmotionController::saveState/restoreState build on it (docs/engine-integration.md, "Saving and
// restoring"). The byte layout is fixed: integers as 64-bit, floats and doubles as their IEEE bits,
// flags as one byte, all little-endian whatever the host; vectors and strings after their 64-bit size,
// an optional as a flag and a value (a default one when empty).
// Nothing here allocates, except reading a string longer than the one it replaces.
#include <algorithm>
#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <optional>
#include <span>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include <eemc/core/math.hpp>

namespace eemc::detail {

// FNV-1a, 64-bit: a checksum against damage (not against an attacker: the reader still bounds every
// index it reads).
inline constexpr std::uint64_t kFnvOffset = 14695981039346656037ull;
inline std::uint64_t fnv1a(std::span<const std::byte> bytes, std::uint64_t h = kFnvOffset) {
  for (std::byte b : bytes) h = (h ^ static_cast<std::uint64_t>(b)) * 1099511628211ull;
  return h;
}

class StateArchive {
 public:
  enum class Mode { kMeasure, kWrite, kHash, kCheck, kRead };

  static StateArchive measuring() { return StateArchive(Mode::kMeasure); }
  static StateArchive writing(std::span<std::byte> out) {
    StateArchive a(Mode::kWrite);
    a.out_ = out;
    return a;
  }
  static StateArchive hashing() { return StateArchive(Mode::kHash); }
  // kCheck reads and bounds every value but changes nothing: a restore checks the whole blob first, so
  // that a bad one leaves the controller as it was. kRead then applies it.
  static StateArchive checking(std::span<const std::byte> in) { return StateArchive(Mode::kCheck, in); }
  static StateArchive reading(std::span<const std::byte> in) { return StateArchive(Mode::kRead, in); }

  bool loading() const { return mode_ == Mode::kCheck || mode_ == Mode::kRead; }
  bool applying() const { return mode_ == Mode::kRead; }
  std::size_t size() const { return pos_; }  // bytes measured, written or read so far
  std::uint64_t hash() const { return hash_; }
  bool ok() const { return !problem_; }
  // What was wrong with the bytes read (a static string), or null.
  const char* problem() const { return problem_; }
  void fail(const char* what) {
    if (!problem_) problem_ = what;
  }

  template <class... T>
  void operator()(T&... v) {
    (field(v), ...);
  }

  // An index or count: on reading it must lie in [lo, hi], else `what` is the problem (a crafted blob
  // whose checksum holds must still not index out of range).
  template <class T>
  void bounded(T& v, std::int64_t lo, std::int64_t hi, const char* what) {
    checked(
        v, [lo, hi](std::int64_t x) { return x >= lo && x <= hi; }, what);
  }
  // An integer that on reading must satisfy `allowed`, else `what` is the problem.
  template <class T, class Allowed>
  void checked(T& v, Allowed allowed, const char* what) {
    static_assert(std::is_integral_v<std::remove_const_t<T>>);
    std::int64_t x = loading() ? 0 : static_cast<std::int64_t>(v);
    scalar(x);
    if (!loading() || !ok()) return;
    if (!allowed(x)) return fail(what);
    if constexpr (!std::is_const_v<T>)
      if (applying()) v = static_cast<std::remove_const_t<T>>(x);
  }
  // A number that on reading must lie in [lo, hi] (NaN does not).
  template <class T>
  void within(T& v, double lo, double hi, const char* what) {
    static_assert(std::is_floating_point_v<std::remove_const_t<T>>);
    std::remove_const_t<T> x = loading() ? 0 : v;
    scalar(x);
    if (!loading() || !ok()) return;
    if (!(x >= lo && x <= hi)) return fail(what);
    if constexpr (!std::is_const_v<T>)
      if (applying()) v = x;
  }
  template <class E>
  void enumeration(E& v, std::remove_const_t<E> last, const char* what) {
    using U = std::underlying_type_t<std::remove_const_t<E>>;
    U x = static_cast<U>(v);
    bounded(x, 0, static_cast<std::int64_t>(last), what);
    if constexpr (!std::is_const_v<E>)
      if (applying() && ok()) v = static_cast<std::remove_const_t<E>>(x);
  }

 private:
  explicit StateArchive(Mode mode, std::span<const std::byte> in = {}) : mode_(mode), in_(in) {}

  template <class T>
  void field(T& v) {
    using U = std::remove_const_t<T>;
    if constexpr (std::is_same_v<U, bool>) {
      std::uint8_t b = v ? 1 : 0;
      bytes(&b, 1);
      if (loading() && ok() && b > 1) fail("a flag that is neither 0 nor 1");
      if constexpr (!std::is_const_v<T>)
        if (applying()) v = b == 1;
    } else if constexpr (std::is_enum_v<U>) {
      static_assert(sizeof(U) == 0, "an enum is saved with enumeration(value, last, what)");
    } else if constexpr (std::is_arithmetic_v<U>) {
      // Integers widen to 64 bits so that a blob does not depend on the host's int and size_t.
      using Wide = std::conditional_t<std::is_floating_point_v<U>, U, std::conditional_t<std::is_signed_v<U>, std::int64_t, std::uint64_t>>;
      Wide x = loading() ? Wide{} : static_cast<Wide>(v);
      scalar(x);
      if constexpr (std::is_integral_v<U>)
        if (loading() && ok() && !std::in_range<U>(x)) return fail("an integer out of its type's range");
      if constexpr (!std::is_const_v<T>)
        if (applying()) v = static_cast<U>(x);
    } else if constexpr (std::is_same_v<U, Vec3>) {
      field(v.x), field(v.y), field(v.z);
    } else if constexpr (std::is_same_v<U, Quat>) {
      field(v.w), field(v.x), field(v.y), field(v.z);
    } else if constexpr (std::is_array_v<U>) {
      for (auto& e : v) field(e);
    } else if constexpr (IsStdArray<U>::value) {
      for (auto& e : v) field(e);
    } else if constexpr (IsVector<U>::value) {
      // Sizes are fixed by the configuration, which the blob's header has matched already.
      std::uint64_t n = v.size();
      scalar(n);
      if (loading() && ok() && n != v.size()) return fail("a buffer of another size (another configuration)");
      for (auto& e : v) field(e);
    } else if constexpr (IsOptional<U>::value) {
      // The value's bytes are there either way (a default one when empty), so that a state's size does
      // not depend on what is engaged.
      std::uint8_t has = v.has_value() ? 1 : 0;  // read even when checking: it decides what follows
      bytes(&has, 1);
      if (loading() && ok() && has > 1) return fail("a flag that is neither 0 nor 1");
      if (!ok()) return;
      if (!loading()) {
        if (has) {
          field(*v);
        } else {
          const typename U::value_type none{};
          field(none);
        }
      } else if constexpr (!std::is_const_v<T>) {
        if (applying() && has) {
          if (!v) v.emplace();
          field(*v);
        } else {
          typename U::value_type scratch{};  // checked, then dropped
          field(scratch);
          if (applying() && ok()) v.reset();
        }
      }
    } else if constexpr (std::is_same_v<U, std::string>) {
      std::uint64_t n = v.size();
      scalar(n);
      if (!ok()) return;
      if (loading()) {
        if (n > in_.size() - pos_) return fail("a text running past the end");
        if constexpr (!std::is_const_v<T>)
          if (applying()) v.assign(reinterpret_cast<const char*>(in_.data() + pos_), static_cast<std::size_t>(n));
        pos_ += static_cast<std::size_t>(n);
      } else {
        bytes(const_cast<char*>(v.data()), v.size());
      }
    } else {
      U::visitState(*this, v);
    }
  }

  template <class T>
  struct IsStdArray : std::false_type {};
  template <class E, std::size_t N>
  struct IsStdArray<std::array<E, N>> : std::true_type {};
  template <class T>
  struct IsVector : std::false_type {};
  template <class E, class A>
  struct IsVector<std::vector<E, A>> : std::true_type {};
  template <class T>
  struct IsOptional : std::false_type {};
  template <class E>
  struct IsOptional<std::optional<E>> : std::true_type {};

  // A 64- or 32-bit value, little-endian in the blob.
  template <class W>
  void scalar(W& x) {
    using Bits = std::conditional_t<sizeof(W) == 8, std::uint64_t, std::uint32_t>;
    static_assert(sizeof(W) == sizeof(Bits));
    std::array<std::byte, sizeof(W)> b{};
    if (!loading()) {
      const Bits u = std::bit_cast<Bits>(x);
      for (std::size_t i = 0; i < b.size(); ++i) b[i] = static_cast<std::byte>((u >> (8 * i)) & 0xff);
    }
    bytes(b.data(), b.size());
    if (loading() && ok()) {
      Bits u = 0;
      for (std::size_t i = 0; i < b.size(); ++i) u |= static_cast<Bits>(std::to_integer<unsigned>(b[i])) << (8 * i);
      x = std::bit_cast<W>(u);
    }
  }

  // Raw bytes to or from the blob (in place when loading).
  void bytes(void* p, std::size_t n) {
    if (!ok()) return;
    const std::span<std::byte> s(static_cast<std::byte*>(p), n);
    switch (mode_) {
      case Mode::kMeasure:
        break;
      case Mode::kWrite:
        if (n > out_.size() - pos_) return fail("the buffer is too small");
        std::memcpy(out_.data() + pos_, p, n);
        break;
      case Mode::kHash:
        hash_ = fnv1a(s, hash_);
        break;
      case Mode::kCheck:
      case Mode::kRead:
        if (n > in_.size() - pos_) return fail("the state ends early");
        std::memcpy(p, in_.data() + pos_, n);
        break;
    }
    pos_ += n;
  }

  Mode mode_;
  std::span<const std::byte> in_;
  std::span<std::byte> out_;
  std::size_t pos_ = 0;
  std::uint64_t hash_ = kFnvOffset;
  const char* problem_ = nullptr;
};

}  // namespace eemc::detail
