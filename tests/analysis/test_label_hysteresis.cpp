// Hysteresis on the nearest emotion and on "sure": readings that wander across a boundary do not flip.
#include <eemc/analysis/label_hysteresis.hpp>

#include <catch2/catch.hpp>

using namespace eemc;

namespace {
Pad lerp(const Pad& a, const Pad& b, double t) {
  auto mix = [t](float x, float y) { return static_cast<float>(x + t * (y - x)); };
  return {mix(a.p, b.p), mix(a.a, b.a), mix(a.d, b.d)};
}
const Pad kNeutral = findEmotionLabel("neutral")->pad;
const Pad kSad = findEmotionLabel("sad")->pad;
}  // namespace

TEST_CASE("Label hysteresis: the held emotion changes only when another is clearly nearer", "[classifier][hysteresis]") {
  // On the line from Neutral to Sad the nearest label flips at the midpoint; 0.04 of the line either
  // side (0.032 PAD units) is inside the switch margin, 0.1 (0.08) is outside it.
  REQUIRE(nearestEmotionLabel(lerp(kNeutral, kSad, 0.48)).label->display == "Neutral");
  REQUIRE(nearestEmotionLabel(lerp(kNeutral, kSad, 0.52)).label->display == "Sad");
  LabelHysteresis h;
  CHECK(h.held() == nullptr);
  CHECK(h.update(lerp(kNeutral, kSad, 0.3), true)->display == "Neutral");
  CHECK(h.update(lerp(kNeutral, kSad, 0.52), true)->display == "Neutral");  // not clearly nearer
  CHECK(h.update(lerp(kNeutral, kSad, 0.48), true)->display == "Neutral");
  CHECK(h.update(lerp(kNeutral, kSad, 0.6), true)->display == "Sad");   // 0.16 nearer
  CHECK(h.update(lerp(kNeutral, kSad, 0.48), true)->display == "Sad");  // and back: held
  CHECK(h.update(lerp(kNeutral, kSad, 0.4), true)->display == "Neutral");
  h.reset();
  CHECK(h.held() == nullptr);
  CHECK(h.update(lerp(kNeutral, kSad, 0.52), true)->display == "Sad");  // a fresh start takes the nearest
}

TEST_CASE("Label hysteresis: sure is earned at the sure margin and released below a lower one", "[classifier][hysteresis]") {
  // Points from the Sad label toward Neutral, with the label margin they have.
  const Pad sad = kSad;
  auto withMargin = [&](double wanted) {
    double lo = 0.0, hi = 0.5;  // margin falls from deep inside Sad toward the boundary
    for (int i = 0; i < 60; ++i) {
      const double mid = 0.5 * (lo + hi);
      (labelMargin(lerp(sad, kNeutral, mid)) > wanted ? lo : hi) = mid;
    }
    return lerp(sad, kNeutral, 0.5 * (lo + hi));
  };
  const Pad deep = withMargin(0.3), between = withMargin(0.22), shallow = withMargin(0.15);
  REQUIRE(nearestEmotionLabel(shallow).label->display == "Sad");
  LabelHysteresis h;
  h.update(between, true);
  CHECK_FALSE(h.sure());  // 0.22 has not earned it
  h.update(deep, false);
  CHECK_FALSE(h.sure());  // not finished
  h.update(deep, true);
  CHECK(h.sure());
  h.update(between, true);
  CHECK(h.sure());  // kept above the release margin
  h.update(shallow, true);
  CHECK_FALSE(h.sure());  // released
  h.update(between, true);
  CHECK_FALSE(h.sure());  // and must be earned again
}
