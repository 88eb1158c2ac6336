// The six posture rules (heuristic_rules.hpp): each moves what it should by the stated amount.
#include <catch2/catch.hpp>

#include <eemc/edit/heuristic_rules.hpp>

using namespace eemc;

TEST_CASE("Rules: each rule moves what it says by the stated amount", "[rules]") {
  const double s = 0.9;
  SECTION("g1 pelvis height") {
    CHECK(rules::pelvisHeight({0, 0, 0}, 1.5, s).y == Approx(0.08 * s * 0.5));
    CHECK(rules::pelvisHeight({0.1, 0.2, 0.3}, 1.0, s) == Vec3(0.1, 0.2, 0.3));
  }
  SECTION("g2 neck base: both branches, continuous through delta = 0") {
    const Vec3 neck(0, 0.5, 0.05);
    const Vec3 a = rules::neckBase(neck, 1.2, Pad{-0.5f, 0.8f, 0.9f}, s);  // P < 0, D > 0
    CHECK(a.z == Approx(0.05 + 0.12 * s * 0.2));
    CHECK(a.y == Approx(0.5 - 0.12 * s * 0.2));
    const Vec3 b = rules::neckBase(neck, 1.2, Pad{0.8f, 0.5f, 0.15f}, s);  // delta > 0: k = 0.025
    CHECK(b.z == Approx(0.05 - 0.025 * s * 0.2));
    const Vec3 c = rules::neckBase(neck, 0.8, Pad{-0.6f, 0.7f, -0.8f}, s);  // A > 0, D < 0: k = 0.25
    CHECK(c.y == Approx(0.5 + 0.25 * s * -0.2));
    const Vec3 d = rules::neckBase(neck, 0.8, Pad{-0.6f, -0.4f, -0.3f}, s);  // otherwise k = 0.1
    CHECK(d.z == Approx(0.05 + 0.1 * s * 0.2));
    for (Pad pad : {Pad{-0.5f, 0.8f, 0.9f}, Pad{0.8f, 0.5f, 0.15f}, Pad{-0.6f, 0.7f, -0.8f}}) {
      CHECK(glm::length(rules::neckBase(neck, 1.0 + 1e-9, pad, s) - neck) < 1e-9);
      CHECK(glm::length(rules::neckBase(neck, 1.0 - 1e-9, pad, s) - neck) < 1e-9);
    }
  }
  SECTION("g3 wrists") {
    const Vec3 pelvis(0, 0, 0), wrist(-0.2, -0.1, 0.0), neck(0, 0.5, 0);
    const Vec3 w1 = rules::wristFromHips(wrist, pelvis, 1.4, s);
    CHECK(glm::length(w1 - wrist) == Approx(0.5 * s * 0.4));
    CHECK(glm::dot(glm::normalize(w1 - wrist), glm::normalize(wrist - pelvis)) == Approx(1.0));
    const Vec3 h = neck + Vec3(0, 0, 0.4 * s);
    const Vec3 v = glm::normalize(h - w1);
    const Vec3 toward = rules::wristToChest(w1, neck, 0.6, Pad{0.8f, 0.5f, 0.15f}, s);  // w1 - 0.5 s (c-1) v: toward h
    CHECK(glm::length(toward - (w1 + 0.5 * s * 0.4 * v)) < 1e-12);
    const Vec3 sad = rules::wristToChest(w1, neck, 1.2, Pad{-0.6f, -0.4f, -0.3f}, s);  // A < 0 and D < 0
    CHECK(glm::length(sad - (w1 + 0.5 * s * 0.2 * Vec3(-v.x, v.y, -v.z))) < 1e-12);
  }
  SECTION("g4 elbows keep clear of the mid-plane on their own side") {
    const Vec3 pelvis(0, 0, 0);
    const Vec3 e = rules::elbow({-0.05, 0.2, 0.0}, pelvis, 1.0, s, true);
    CHECK(e.x == Approx(-0.15 * s));
    const Vec3 r = rules::elbow({0.05, 0.2, 0.0}, pelvis, 1.0, s, false);
    CHECK(r.x == Approx(0.15 * s));
    const Vec3 out = rules::elbow({-0.3, 0.2, 0.0}, pelvis, 1.2, s, true);
    CHECK(glm::length(out - Vec3(-0.3, 0.2, 0.0)) == Approx(0.5 * s * 0.2));
  }
  SECTION("g5 feet: clamped, horizontal, symmetric") {
    Vec3 l(-0.1, 0.05, 0.3), r(0.1, 0.08, -0.3);
    rules::feet(l, r, 3.0, s);  // clamps to 1.5
    const Vec3 dir = glm::normalize(Vec3(-0.2, 0, 0.6));
    CHECK(glm::length(l - (Vec3(-0.1, 0.05, 0.3) + 0.2 * s * 0.5 * dir)) < 1e-12);
    CHECK(glm::length(r - (Vec3(0.1, 0.08, -0.3) - 0.2 * s * 0.5 * dir)) < 1e-12);
    CHECK(l.y == 0.05);
  }
  SECTION("g6 neck pitch") {
    CHECK(rules::neckPitch(1.0, Pad{0.2f, 0.0f, 0.0f}) == Approx(0.1));
    CHECK(rules::neckPitch(0.0, Pad{-1.0f, -0.5f, 0.0f}) == Approx(-kPi / 3));
    CHECK(rules::neckPitch(2.0, Pad{1.0f, 0.0f, 0.0f}) == Approx(kPi / 12));
    CHECK(rules::neckPitch(0.5, Pad{-0.5f, 0.8f, 0.9f}) == Approx(-0.1));  // aroused: at least -0.1
  }
}
