#include <cmath>
#include <random>
#include <vector>

#include <catch2/catch.hpp>

#include <eemc/core/powell_minimizer.hpp>

using namespace eemc;

namespace {
double rosenbrock(std::span<const double> x) {
  double s = 0.0;
  for (std::size_t i = 0; i + 1 < x.size(); ++i) s += 100.0 * std::pow(x[i + 1] - x[i] * x[i], 2) + std::pow(1.0 - x[i], 2);
  return s;
}

}  // namespace

TEST_CASE("Powell: quadratic bowls reach the closed-form minimum", "[powell]") {
  std::mt19937 rng(7);
  std::normal_distribution<double> g;
  for (int n : {1, 2, 3, 6}) {
    // f(x) = 0.5 x'Ax - b'x with A = M'M + I (SPD): minimum at A^-1 b.
    std::vector<double> M(n * n), A(n * n, 0.0), b(n);
    for (auto& v : M) v = g(rng);
    for (int i = 0; i < n; ++i) {
      b[i] = g(rng) * 3.0;
      for (int j = 0; j < n; ++j) {
        for (int k = 0; k < n; ++k) A[i * n + j] += M[k * n + i] * M[k * n + j];
        if (i == j) A[i * n + j] += 1.0;
      }
    }
    auto f = [&](std::span<const double> x) {
      double v = 0.0;
      for (int i = 0; i < n; ++i) {
        for (int j = 0; j < n; ++j) v += 0.5 * x[i] * A[i * n + j] * x[j];
        v -= b[i] * x[i];
      }
      return v;
    };
    // Solve A x = b by Gaussian elimination for the oracle.
    std::vector<double> LU = A, sol = b;
    for (int c = 0; c < n; ++c)
      for (int r = c + 1; r < n; ++r) {
        const double m = LU[r * n + c] / LU[c * n + c];
        for (int k = c; k < n; ++k) LU[r * n + k] -= m * LU[c * n + k];
        sol[r] -= m * sol[c];
      }
    for (int r = n - 1; r >= 0; --r) {
      for (int k = r + 1; k < n; ++k) sol[r] -= LU[r * n + k] * sol[k];
      sol[r] /= LU[r * n + r];
    }
    PowellMinimizer powell(n);
    std::vector<double> x(n, 0.0);
    const PowellResult r = powell.minimize(f, x);
    INFO("n = " << n << ", evaluations " << r.evaluations);
    CHECK(r.status == PowellStatus::kConverged);
    for (int i = 0; i < n; ++i) CHECK(x[i] == Approx(sol[i]).margin(1e-5));
    CHECK(r.value == Approx(f(sol)).margin(1e-9));
  }
}

TEST_CASE("Powell: 2-D and 5-D Rosenbrock", "[powell]") {
  PowellSettings s;
  s.maxEvaluations = 20000;
  s.maxIterations = 2000;
  {
    PowellMinimizer powell(2, s);
    std::vector<double> x = {-1.2, 1.0};
    const PowellResult r = powell.minimize(rosenbrock, x);
    INFO("evaluations " << r.evaluations << ", status " << toString(r.status));
    CHECK(r.status == PowellStatus::kConverged);
    CHECK(x[0] == Approx(1.0).margin(1e-4));
    CHECK(x[1] == Approx(1.0).margin(1e-4));
  }
  {
    PowellMinimizer powell(5, s);
    // From the origin (from x1 = -1 the 5-D function has a genuine local minimum near (-1, 1, 1, 1, 1)).
    std::vector<double> x = {0.0, 0.0, 0.0, 0.0, 0.0};
    const PowellResult r = powell.minimize(rosenbrock, x);
    INFO("evaluations " << r.evaluations << ", status " << toString(r.status));
    CHECK(r.status == PowellStatus::kConverged);
    for (double v : x) CHECK(v == Approx(1.0).margin(1e-3));
    CHECK(r.value < 1e-8);
  }
}

TEST_CASE("Powell: a flat direction neither hangs nor wanders", "[powell]") {
  PowellMinimizer powell(3);
  std::vector<double> x = {0.0, 5.0, -1.0};
  auto f = [](std::span<const double> v) { return std::pow(v[0] - 3.0, 2) + std::pow(v[2] + 2.0, 2); };  // y is free
  const PowellResult r = powell.minimize(f, x);
  CHECK(r.status == PowellStatus::kConverged);
  CHECK(x[0] == Approx(3.0).margin(1e-6));
  CHECK(x[2] == Approx(-2.0).margin(1e-6));
  CHECK(std::isfinite(x[1]));
  CHECK(x[1] == Approx(5.0).margin(1e-6));  // no decrease along y, so it never moves
}

TEST_CASE("Powell: evaluation limit and non-finite objectives stop cleanly", "[powell]") {
  PowellSettings s;
  s.maxEvaluations = 40;
  PowellMinimizer powell(2, s);
  std::vector<double> x = {-1.2, 1.0};
  const PowellResult r = powell.minimize(rosenbrock, x);
  CHECK(r.status == PowellStatus::kMaxEvaluations);
  CHECK(r.evaluations <= 40 + 3);  // the check runs between line-search steps
  CHECK(r.value == Approx(rosenbrock(x)));
  CHECK(r.value < rosenbrock(std::vector<double>{-1.2, 1.0}));

  // Unbounded below: must stop at the limit, not loop forever.
  PowellMinimizer linear(1, s);
  double t = 0.0;
  const PowellResult u = linear.minimize([](std::span<const double> v) { return -v[0]; }, std::span<double>(&t, 1));
  CHECK(u.status == PowellStatus::kMaxEvaluations);

  PowellMinimizer nanny(1);
  double y = 0.0;
  const PowellResult n =
      nanny.minimize([](std::span<const double> v) { return v[0] > 0.1 ? std::nan("") : (v[0] - 1) * (v[0] - 1); }, std::span<double>(&y, 1));
  CHECK(n.status == PowellStatus::kNonFinite);
  CHECK(std::isfinite(y));
}
