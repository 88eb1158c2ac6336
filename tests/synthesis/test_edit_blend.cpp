// The blend between edits: a smooth step over the transition time, every edit still fading kept with
// its share, the shares always summing to the blend's total.
#include <optional>
#include <vector>

#include <catch2/catch.hpp>

#include <eemc/synthesis/edit_blend.hpp>

using namespace eemc;

namespace {
SynthesizedEdit editAt(float p) {
  SynthesizedEdit e;
  e.pad = {p, 0.0f, 0.0f};
  return e;
}
// (pleasure of each visited edit, its share) and the total.
struct Visit {
  std::vector<std::pair<float, double>> shares;
  double total = 0.0;
};
Visit visit(const EditBlend& b) {
  Visit v;
  v.total = b.forEach([&](const SynthesizedEdit& e, double share) { v.shares.emplace_back(e.pad.p, share); });
  return v;
}
}  // namespace

TEST_CASE("Edit blend: an edit fades in by a smooth step and then holds", "[blend]") {
  EditBlend b(0.5);
  CHECK(visit(b).total == 0.0);  // nothing to show yet
  b.begin(editAt(0.5f));
  CHECK(b.progress() == 0.0);
  b.advance(0.25);
  CHECK(b.progress() == Approx(0.5));
  b.advance(0.05);
  const double x = 0.6;
  CHECK(b.progress() == Approx(x * x * (3 - 2 * x)));
  b.advance(10.0);
  CHECK(b.progress() == 1.0);
  const Visit v = visit(b);
  REQUIRE(v.shares.size() == 1);
  CHECK(v.shares[0].first == 0.5f);
  CHECK(v.total == 1.0);
}

TEST_CASE("Edit blend: switching mid-transition keeps the old edits' shares, summing to one", "[blend]") {
  EditBlend b(1.0);
  b.begin(editAt(0.1f));
  b.complete();
  b.begin(editAt(0.2f));
  b.advance(0.5);
  b.begin(editAt(0.3f));  // 0.1 and 0.2 both still on screen
  b.advance(0.3);
  const Visit v = visit(b);
  REQUIRE(v.shares.size() == 3);
  CHECK(v.total == Approx(1.0));
  CHECK(v.shares.back().first == 0.3f);
  CHECK(b.current()->pad.p == 0.3f);
  // More switches than it keeps: the weakest are dropped and the rest still sum to one.
  for (int k = 0; k < 6; ++k) {
    b.begin(editAt(0.4f + 0.05f * static_cast<float>(k)));
    b.advance(0.1);
  }
  const Visit many = visit(b);
  CHECK(many.shares.size() <= EditBlend::kMaxFading + 1);
  CHECK(many.total == Approx(1.0).epsilon(1e-12));
}

TEST_CASE("Edit blend: clearing fades the edit out; a zero transition is immediate", "[blend]") {
  EditBlend b(0.5);
  b.begin(editAt(0.5f));
  b.complete();
  b.begin(std::nullopt);
  b.advance(0.25);
  CHECK(visit(b).total == Approx(0.5));
  b.advance(0.25);
  CHECK(visit(b).total == Approx(0.0).margin(1e-12));
  CHECK_FALSE(b.current().has_value());

  EditBlend at(0.0);
  at.begin(editAt(0.7f));
  CHECK(at.progress() == 1.0);
  CHECK(visit(at).total == 1.0);
}
