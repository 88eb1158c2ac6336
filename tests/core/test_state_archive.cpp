// StateArchive (core/state_archive.hpp): one visitor measures, writes, hashes, checks and reads a
// component's state; the byte layout is pinned, and bad bytes are refused without changing anything.
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <optional>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include <eemc/core/state_archive.hpp>

using eemc::Quat;
using eemc::Vec3;
using eemc::detail::StateArchive;

namespace {

enum class Colour { kRed, kGreen, kBlue };

struct Sample {
  bool flag = false;
  int count = 0;
  std::size_t at = 0;
  float f = 0.0f;
  double d = 0.0;
  Vec3 v{0.0};
  Quat q{1, 0, 0, 0};
  std::array<double, 2> pair{};
  double raw[2]{};
  std::vector<float> ring = std::vector<float>(3, 0.0f);
  std::optional<Vec3> maybe;
  std::string text;
  Colour colour = Colour::kRed;

  template <class A, class Self>
  static void visitState(A& a, Self& s) {
    a(s.flag, s.count);
    a.bounded(s.at, 0, 2, "the position is out of range");
    a(s.f, s.d, s.v, s.q, s.pair, s.raw, s.ring, s.maybe, s.text);
    a.enumeration(s.colour, Colour::kBlue, "the colour is out of range");
  }
};

Sample filled() {
  Sample s;
  s.flag = true;
  s.count = -7;
  s.at = 2;
  s.f = 0.25f;
  s.d = -1.5e-300;
  s.v = Vec3(1, 2, 3);
  s.q = Quat(0.5, 0.5, -0.5, 0.5);
  s.pair = {4.0, 5.0};
  s.raw[0] = 6.0;
  s.raw[1] = 7.0;
  s.ring = {8.0f, 9.0f, 10.0f};
  s.maybe = Vec3(11, 12, 13);
  s.text = "why it failed";
  s.colour = Colour::kBlue;
  return s;
}

std::vector<std::byte> save(const Sample& s) {
  auto m = StateArchive::measuring();
  Sample::visitState(m, s);
  std::vector<std::byte> out(m.size());
  auto w = StateArchive::writing(out);
  Sample::visitState(w, s);
  REQUIRE(w.ok());
  REQUIRE(w.size() == out.size());
  return out;
}

bool same(const Sample& a, const Sample& b) {
  return a.flag == b.flag && a.count == b.count && a.at == b.at && a.f == b.f && a.d == b.d && a.v == b.v && a.q == b.q && a.pair == b.pair &&
         a.raw[0] == b.raw[0] && a.raw[1] == b.raw[1] && a.ring == b.ring && a.maybe == b.maybe && a.text == b.text && a.colour == b.colour;
}

// Checks, then reads; returns the problem (null when the bytes were taken).
const char* load(std::span<const std::byte> in, Sample& s) {
  auto c = StateArchive::checking(in);
  Sample::visitState(c, s);
  if (!c.ok()) return c.problem();
  auto r = StateArchive::reading(in);
  Sample::visitState(r, s);
  REQUIRE(r.ok());
  return nullptr;
}

std::uint64_t word(const std::vector<std::byte>& b, std::size_t at) {
  std::uint64_t x = 0;
  for (std::size_t i = 0; i < 8; ++i) x |= static_cast<std::uint64_t>(std::to_integer<unsigned>(b[at + i])) << (8 * i);
  return x;
}

}  // namespace

TEST_CASE("StateArchive: what is written reads back exactly, and measuring counts the bytes written", "[state]") {
  const Sample a = filled();
  const std::vector<std::byte> bytes = save(a);
  Sample b;
  REQUIRE(load(bytes, b) == nullptr);
  CHECK(same(a, b));
  CHECK(save(b) == bytes);
  // An empty optional and an empty text read back as such over full ones.
  Sample c = a;
  c.maybe.reset();
  c.text.clear();
  Sample d = a;
  REQUIRE(load(save(c), d) == nullptr);
  CHECK(same(c, d));
  CHECK(save(c).size() == bytes.size() - a.text.size());  // an empty optional takes its full room
}

TEST_CASE("StateArchive: the byte layout is fixed: 64-bit integers, IEEE bits, one-byte flags, little-endian", "[state]") {
  const std::vector<std::byte> bytes = save(filled());
  CHECK(std::to_integer<int>(bytes[0]) == 1);               // flag
  CHECK(word(bytes, 1) == static_cast<std::uint64_t>(-7));  // int, widened
  CHECK(word(bytes, 9) == 2);                               // size_t index
  std::uint32_t fbits = 0;                                  // float: its own 4 bytes
  for (std::size_t i = 0; i < 4; ++i) fbits |= static_cast<std::uint32_t>(std::to_integer<unsigned>(bytes[17 + i])) << (8 * i);
  CHECK(fbits == 0x3e800000u);
  double d = 0.0;
  const std::uint64_t dbits = word(bytes, 21);
  std::memcpy(&d, &dbits, 8);
  CHECK(d == -1.5e-300);
  // 1 + 8 + 8 + 4 + 8, then Vec3 (24), Quat (32, w first), two pairs (32), the ring (8 + 12), the
  // optional (1 + 24), the text (8 + 13), the colour (8).
  CHECK(bytes.size() == 29 + 24 + 32 + 32 + 20 + 25 + 21 + 8);
  double w = 0.0;
  const std::uint64_t wbits = word(bytes, 29 + 24);
  std::memcpy(&w, &wbits, 8);
  CHECK(w == 0.5);
}

TEST_CASE("StateArchive: bad bytes are refused by name, and checking changes nothing", "[state][errors]") {
  const Sample a = filled();
  const std::vector<std::byte> good = save(a);
  const Sample before;
  auto refused = [&](std::vector<std::byte> bytes, const char* problem) {
    Sample s = before;
    const char* got = load(bytes, s);
    REQUIRE(got != nullptr);
    CHECK(std::string(got) == problem);
    CHECK(same(s, before));  // a refused blob leaves the object as it was
  };
  SECTION("short") {
    std::vector<std::byte> cut(good.begin(), good.end() - 1);
    refused(cut, "the state ends early");
  }
  SECTION("a flag neither 0 nor 1") {
    std::vector<std::byte> b = good;
    b[0] = std::byte{2};
    refused(b, "a flag that is neither 0 nor 1");
  }
  SECTION("an index past its bound") {
    std::vector<std::byte> b = good;
    b[9] = std::byte{3};
    refused(b, "the position is out of range");
  }
  SECTION("an integer beyond its type") {
    std::vector<std::byte> b = good;
    b[1 + 5] = std::byte{1};  // -7 with bit 40 cleared: a negative no int holds
    refused(b, "an integer out of its type's range");
  }
  SECTION("a buffer of another size") {
    Sample longer = a;
    longer.ring.push_back(1.0f);
    refused(save(longer), "a buffer of another size (another configuration)");
  }
  SECTION("an enum past its last value") {
    std::vector<std::byte> b = good;
    b[b.size() - 8] = std::byte{3};
    refused(b, "the colour is out of range");
  }
  SECTION("a text running past the end") {
    Sample t = a;
    t.text.clear();
    std::vector<std::byte> b = save(t);
    b[b.size() - 16] = std::byte{100};  // the text's size, just before the colour
    refused(b, "a text running past the end");
  }
}

TEST_CASE("StateArchive: writing into a buffer too small fails instead of overrunning it", "[state][errors]") {
  const Sample a = filled();
  const std::size_t room = save(a).size() - 1;
  std::vector<std::byte> guarded(room + 16, std::byte{0x5a});
  auto w = StateArchive::writing(std::span<std::byte>(guarded).first(room));
  Sample::visitState(w, a);
  CHECK_FALSE(w.ok());
  CHECK(std::string(w.problem()) == "the buffer is too small");
  for (std::size_t i = room; i < guarded.size(); ++i) CHECK(guarded[i] == std::byte{0x5a});
}

TEST_CASE("StateArchive: hashing sees every field", "[state]") {
  auto hashOf = [](const Sample& s) {
    auto h = StateArchive::hashing();
    Sample::visitState(h, s);
    return h.hash();
  };
  const Sample a = filled();
  CHECK(hashOf(a) == hashOf(filled()));
  CHECK(hashOf(a) == eemc::detail::fnv1a(save(a)));
  Sample b = a;
  b.raw[1] = 7.000000000000001;
  CHECK(hashOf(b) != hashOf(a));
  b = a;
  b.text = "why it failed.";
  CHECK(hashOf(b) != hashOf(a));
}

TEST_CASE("State archive: an integer its own check refuses is refused by name, and changes nothing", "[state]") {
  // The synthesis' stage must be one its configuration runs: checked() with a predicate.
  auto visit = [](auto& a, int& stage) {
    a.checked(
        stage, [](std::int64_t k) { return k == 0 || k == 3; }, "the stage is not one this runs");
  };
  int stage = 3;
  auto m = StateArchive::measuring();
  visit(m, stage);
  std::vector<std::byte> bytes(m.size());
  auto w = StateArchive::writing(bytes);
  visit(w, stage);
  REQUIRE(w.ok());
  int restored = 0;
  auto r = StateArchive::reading(bytes);
  visit(r, restored);
  CHECK(r.ok());
  CHECK(restored == 3);
  bytes[0] = std::byte{2};  // little-endian: the stage now says 2
  int untouched = 0;
  auto c = StateArchive::checking(bytes);
  visit(c, untouched);
  REQUIRE_FALSE(c.ok());
  CHECK(std::string(c.problem()) == "the stage is not one this runs");
  auto r2 = StateArchive::reading(bytes);
  visit(r2, untouched);
  CHECK_FALSE(r2.ok());
  CHECK(untouched == 0);
}
