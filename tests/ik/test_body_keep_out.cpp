// Keep-out volumes (body_keep_out.hpp): exact distances, pushes to the surface, and continuity of the
// push as a point or the body moves (the property that keeps hands from jumping between the thighs).
#include <cmath>
#include <random>

#include <catch2/catch.hpp>

#include <eemc/ik/body_keep_out.hpp>

using namespace eemc;

namespace {

// Distance from p to the convex hull of q by brute force: a fine grid of convex combinations.
double bruteDistance(const Vec3& p, const std::array<Vec3, 4>& q) {
  double best = 1e300;
  const int n = 40;
  for (int a = 0; a <= n; ++a)
    for (int b = 0; a + b <= n; ++b)
      for (int c = 0; a + b + c <= n; ++c) {
        const int d = n - a - b - c;
        const Vec3 x = (double(a) * q[0] + double(b) * q[1] + double(c) * q[2] + double(d) * q[3]) / double(n);
        best = std::min(best, glm::length(p - x));
      }
  return best;
}

// Hips and knees of a walking body, the knees `swing` metres apart along the walk.
KeepOutVolume thighs(double swing, double radius = 0.08) {
  return KeepOutVolume::hull(Vec3(-0.09, 0.9, 0.0), Vec3(0.09, 0.9, 0.0), Vec3(-0.1, 0.5, swing / 2), Vec3(0.1, 0.5, -swing / 2), radius);
}

}  // namespace

TEST_CASE("Keep-out: capsule pushes are radial, to the surface; outside points stay", "[keepout]") {
  const KeepOutVolume torso = KeepOutVolume::capsule(Vec3(0, 0.9, 0), Vec3(0, 1.4, 0), 0.1);
  CHECK(distanceToCore(Vec3(0.05, 1.1, 0), torso) == Approx(0.05));
  const Vec3 in(0.05, 1.1, 0.0);
  const Vec3 out = pushOutOfVolume(in, torso, Vec3(1, 0, 0));
  CHECK(glm::length(out - Vec3(0.1, 1.1, 0.0)) < 1e-12);
  CHECK(pushOutOfVolume(Vec3(0.3, 1.1, 0.0), torso, Vec3(1, 0, 0)) == Vec3(0.3, 1.1, 0.0));
  // On the axis: along `outward`.
  CHECK(glm::length(pushOutOfVolume(Vec3(0, 1.2, 0), torso, Vec3(0, 0, 1)) - Vec3(0, 1.2, 0.1)) < 1e-12);
  // Beyond the ends: the end caps are spheres.
  CHECK(distanceToCore(Vec3(0, 1.5, 0), torso) == Approx(0.1));
}

TEST_CASE("Keep-out: hull distances match a brute-force search; inside a solid hull they are negative", "[keepout]") {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-0.4, 0.4);
  const KeepOutVolume v = thighs(0.3);
  for (int i = 0; i < 60; ++i) {
    const Vec3 p(u(rng), 0.7 + u(rng), u(rng));
    const double d = distanceToCore(p, v);
    INFO("p " << p.x << " " << p.y << " " << p.z);
    if (d >= 0.0)
      CHECK(d == Approx(bruteDistance(p, v.points)).margin(3e-3));  // the grid's spacing
    else
      CHECK(bruteDistance(p, v.points) < 3e-3);  // inside: the hull holds p
  }
  CHECK(v.solid);
  CHECK(distanceToCore(v.centre, v) < 0.0);
  // A flat hull (knees side by side) has no inside: distances are never negative.
  const KeepOutVolume flat = thighs(0.0);
  CHECK_FALSE(flat.solid);
  CHECK(distanceToCore(flat.centre, flat) == Approx(0.0).margin(1e-12));
}

TEST_CASE("Keep-out: a hull push lands on the surface and moves continuously with the point and the body", "[keepout]") {
  // A wrist target sweeping across the front of the hips, and the knees swinging under it.
  Vec3 previous(0.0);
  double largestJump = 0.0;
  for (int f = 0; f <= 200; ++f) {
    const double t = f / 200.0;
    const KeepOutVolume v = thighs(0.4 * std::sin(6.0 * t));
    const Vec3 target(-0.15 + 0.3 * t, 0.75, 0.02);
    const Vec3 kept = pushOutOfVolume(target, v, Vec3(0, 0, 1));
    CHECK(distanceToCore(kept, v) >= v.radius - 1e-6);
    if (distanceToCore(target, v) < v.radius) CHECK(distanceToCore(kept, v) == Approx(v.radius).margin(1e-5));
    if (f > 0) largestJump = std::max(largestJump, glm::length(kept - previous));
    previous = kept;
  }
  INFO("largest step of the kept point " << largestJump << " m (the target moves 1.5 mm a step, the knees up to 6 mm)");
  CHECK(largestJump < 0.02);
}

TEST_CASE("Keep-out: several volumes and a sphere (the arm's reach) are all respected", "[keepout]") {
  const std::array<KeepOutVolume, 2> body = {KeepOutVolume::capsule(Vec3(0, 0.9, 0), Vec3(0, 1.45, 0), 0.1), thighs(0.2)};
  const Vec3 shoulder(0.18, 1.4, 0.0);
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 100; ++i) {
    Vec3 p = shoulder + 0.5 * glm::normalize(Vec3(u(rng), -1.0 - std::abs(u(rng)), u(rng)));
    const double radius = glm::length(p - shoulder);
    keepOutOfVolumesOnSphere(p, body, shoulder, Vec3(1, 0, 0));
    for (const KeepOutVolume& v : body) CHECK(distanceToCore(p, v) >= v.radius - 1e-6);
    CHECK(glm::length(p - shoulder) == Approx(radius).margin(1e-3));  // half a millimetre per metre of reach
  }
  Vec3 q(0.5, 0.5, 0.5);  // far away: untouched
  CHECK(keepOutOfVolumes(q, body, Vec3(1, 0, 0)) == 0.0);
}
