#pragma once
// Powell's derivative-free minimiser: a set of search directions, each searched with a bracketing
// step and Brent's line minimisation; the direction of largest decrease is replaced by the net
// displacement of an iteration when that helps (the classic heuristic, which keeps the set from
// collapsing). General N-D; construct once per dimension, then minimize() allocates nothing.
#include <algorithm>
#include <cmath>
#include <limits>
#include <span>
#include <utility>
#include <vector>

namespace eemc {

struct PowellSettings {
  double relativeTolerance = 1e-10;  // stop when an iteration lowers f by less than this, relatively
  double absoluteTolerance = 1e-14;  // ... or by less than this, absolutely (for minima near f = 0)
  double lineTolerance = 1e-8;       // relative tolerance of each Brent line search
  double initialStep = 0.5;          // first trial step along each direction
  int maxEvaluations = 5000;
  int maxIterations = 500;
  // Every field, for the identity of a controller's saved state (core/state_archive.hpp).
  template <class A, class Self>
  static void visitState(A& a, Self& s) {
    a(s.relativeTolerance, s.absoluteTolerance, s.lineTolerance, s.initialStep, s.maxEvaluations, s.maxIterations);
  }
};

enum class PowellStatus { kConverged, kMaxEvaluations, kMaxIterations, kNonFinite };

inline const char* toString(PowellStatus s) {
  switch (s) {
    case PowellStatus::kConverged:
      return "converged";
    case PowellStatus::kMaxEvaluations:
      return "stopped at the evaluation limit";
    case PowellStatus::kMaxIterations:
      return "stopped at the iteration limit";
    case PowellStatus::kNonFinite:
      return "objective returned a non-finite value";
  }
  return "?";
}

struct PowellResult {
  PowellStatus status = PowellStatus::kConverged;
  double value = 0.0;  // f at the returned point
  int evaluations = 0;
  int iterations = 0;
};

class PowellMinimizer {
 public:
  explicit PowellMinimizer(int dimension, PowellSettings settings = {})
      : n_(dimension),
        settings_(settings),
        directions_(static_cast<std::size_t>(dimension) * static_cast<std::size_t>(dimension)),
        start_(static_cast<std::size_t>(dimension)),
        trial_(static_cast<std::size_t>(dimension)),
        extrapolated_(static_cast<std::size_t>(dimension)),
        base_(static_cast<std::size_t>(dimension)) {}

  int dimension() const { return n_; }
  const PowellSettings& settings() const { return settings_; }

  // Minimises f(std::span<const double>) -> double starting from x; x holds the best point found.
  template <class F>
  PowellResult minimize(F&& f, std::span<double> x) {
    PowellResult r;
    evaluations_ = 0;
    nonFinite_ = false;
    std::fill(directions_.begin(), directions_.end(), 0.0);
    for (int i = 0; i < n_; ++i) dir(i)[i] = 1.0;
    double fx = eval(f, x);
    if (nonFinite_) return finish(r, PowellStatus::kNonFinite, fx);

    for (r.iterations = 1; r.iterations <= settings_.maxIterations; ++r.iterations) {
      std::copy(x.begin(), x.end(), start_.begin());
      const double fStart = fx;
      int biggest = 0;
      double biggestDrop = 0.0;
      for (int i = 0; i < n_; ++i) {
        const double before = fx;
        fx = lineMinimize(f, x, dir(i), fx);
        if (nonFinite_) return finish(r, PowellStatus::kNonFinite, fx);
        if (before - fx > biggestDrop) {
          biggestDrop = before - fx;
          biggest = i;
        }
        if (outOfEvaluations()) return finish(r, PowellStatus::kMaxEvaluations, fx);
      }
      if (2.0 * (fStart - fx) <= settings_.relativeTolerance * (std::abs(fStart) + std::abs(fx)) + settings_.absoluteTolerance)
        return finish(r, PowellStatus::kConverged, fx);

      // Net displacement of this iteration; try to adopt it as a new direction.
      for (std::size_t k = 0; k < static_cast<std::size_t>(n_); ++k) {
        trial_[k] = x[k] - start_[k];
        extrapolated_[k] = x[k] + trial_[k];
      }
      const double fExt = eval(f, std::span<const double>(extrapolated_));
      if (nonFinite_) return finish(r, PowellStatus::kNonFinite, fx);
      if (fExt < fStart) {
        const double a = fStart - fx - biggestDrop;
        const double b = fStart - fExt;
        const double t = 2.0 * (fStart - 2.0 * fx + fExt) * a * a - biggestDrop * b * b;
        if (t < 0.0) {
          fx = lineMinimize(f, x, trial_.data(), fx);
          if (nonFinite_) return finish(r, PowellStatus::kNonFinite, fx);
          std::copy(dir(n_ - 1), dir(n_ - 1) + n_, dir(biggest));
          std::copy(trial_.begin(), trial_.end(), dir(n_ - 1));
        }
      }
      if (outOfEvaluations()) return finish(r, PowellStatus::kMaxEvaluations, fx);
    }
    r.iterations = settings_.maxIterations;
    return finish(r, PowellStatus::kMaxIterations, fx);
  }

 private:
  double* dir(int i) { return directions_.data() + static_cast<std::size_t>(i) * static_cast<std::size_t>(n_); }

  PowellResult finish(PowellResult r, PowellStatus status, double value) const {
    r.status = status;
    r.value = value;
    r.evaluations = evaluations_;
    if (r.iterations > settings_.maxIterations) r.iterations = settings_.maxIterations;
    return r;
  }
  bool outOfEvaluations() const { return evaluations_ >= settings_.maxEvaluations; }

  template <class F>
  double eval(F& f, std::span<const double> x) {
    ++evaluations_;
    const double v = f(x);
    if (!std::isfinite(v)) {
      nonFinite_ = true;
      return std::numeric_limits<double>::infinity();
    }
    return v;
  }

  // f along base_ + t * d.
  template <class F>
  double along(F& f, std::span<double> x, const double* d, double t) {
    for (std::size_t k = 0; k < static_cast<std::size_t>(n_); ++k) x[k] = base_[k] + t * d[k];
    return eval(f, std::span<const double>(x.data(), x.size()));
  }

  // Three points along a direction, the middle one lowest: a < b < c (or reversed), f(b) <= f(a),
  // f(b) <= f(c).
  struct Bracket {
    double a = 0.0, fa = 0.0, b = 0.0, fb = 0.0, c = 0.0, fc = 0.0;
  };

  // Brent's search inside a bracket [lo, hi]: the three lowest points seen (best, second, third) and
  // the last two steps.
  struct BrentSearch {
    double lo, hi;
    double best, fbest, second, fsecond, third, fthird;
    double step = 0.0, prevStep = 0.0;

    // The next point to try: a parabolic step through the three lowest points where it behaves, else
    // a golden section of the larger part of the bracket.
    double nextPoint(double mid, double tol1, double tol2) {
      constexpr double cgold = 0.3819660112501051;
      bool golden_step = true;
      if (std::abs(prevStep) > tol1) {
        const double r = (best - second) * (fbest - fthird);
        double q = (best - third) * (fbest - fsecond);
        double p = (best - third) * q - (best - second) * r;
        q = 2.0 * (q - r);
        if (q > 0.0) p = -p;
        q = std::abs(q);
        const double older = prevStep;
        prevStep = step;
        if (std::abs(p) < std::abs(0.5 * q * older) && p > q * (lo - best) && p < q * (hi - best)) {
          step = p / q;
          const double u = best + step;
          if (u - lo < tol2 || hi - u < tol2) step = mid >= best ? tol1 : -tol1;
          golden_step = false;
        }
      }
      if (golden_step) {
        prevStep = (best >= mid) ? lo - best : hi - best;
        step = cgold * prevStep;
      }
      return std::abs(step) >= tol1 ? best + step : best + (step >= 0 ? tol1 : -tol1);
    }

    // The bracket narrowed by f(u) = fu, and the three lowest points kept.
    void update(double u, double fu) {
      if (fu <= fbest) {
        if (u >= best)
          lo = best;
        else
          hi = best;
        third = second;
        fthird = fsecond;
        second = best;
        fsecond = fbest;
        best = u;
        fbest = fu;
      } else {
        if (u < best)
          lo = u;
        else
          hi = u;
        if (fu <= fsecond || second == best) {
          third = second;
          fthird = fsecond;
          second = u;
          fsecond = fu;
        } else if (fu <= fthird || third == best || third == second) {
          third = u;
          fthird = fu;
        }
      }
    }
  };

  // Moves x to the minimum of f along d and returns f there (never worse than f0).
  template <class F>
  double lineMinimize(F& f, std::span<double> x, const double* d, double f0) {
    std::copy(x.begin(), x.end(), base_.begin());
    const Bracket br = bracketMinimum(f, x, d, f0);
    if (nonFinite_) return restore(x, f0);
    // Brent: golden sections with parabolic steps when they behave.
    BrentSearch s{std::min(br.a, br.c), std::max(br.a, br.c), br.b, br.fb, br.b, br.fb, br.b, br.fb};
    for (int it = 0; it < 100 && !outOfEvaluations(); ++it) {
      const double mid = 0.5 * (s.lo + s.hi);
      const double tol1 = settings_.lineTolerance * std::abs(s.best) + 1e-12, tol2 = 2.0 * tol1;
      if (std::abs(s.best - mid) <= tol2 - 0.5 * (s.hi - s.lo)) break;
      const double u = s.nextPoint(mid, tol1, tol2);
      const double fu = along(f, x, d, u);
      if (nonFinite_) return restore(x, f0);
      s.update(u, fu);
    }
    if (!(s.fbest < f0)) return restore(x, f0);
    for (std::size_t k = 0; k < static_cast<std::size_t>(n_); ++k) x[k] = base_[k] + s.best * d[k];
    return s.fbest;
  }

  // A bracket of a minimum along d from base_ (f(base_) = f0): a first step, then growing steps
  // downhill, each a parabolic guess through the last three points where it lands well. Stops early
  // on a non-finite value (nonFinite_).
  template <class F>
  Bracket bracketMinimum(F& f, std::span<double> x, const double* d, double f0) {
    constexpr double golden = 1.618033988749895;
    constexpr double maxGrowth = 100.0;
    double a = 0.0, fa = f0;
    double b = settings_.initialStep, fb = along(f, x, d, b);
    if (nonFinite_) return {};
    if (fb > fa) {
      std::swap(a, b);
      std::swap(fa, fb);
    }
    double c = b + golden * (b - a), fc = along(f, x, d, c);
    while (!nonFinite_ && fc < fb && !outOfEvaluations()) {
      // Parabolic step through (a, b, c), limited to maxGrowth times the bracket.
      const double r = (b - a) * (fb - fc), q = (b - c) * (fb - fa);
      double denom = 2.0 * (q - r);
      if (std::abs(denom) < 1e-20) denom = denom < 0 ? -1e-20 : 1e-20;
      double u = b - ((b - c) * q - (b - a) * r) / denom;
      const double ulim = b + maxGrowth * (c - b);
      double fu;
      if ((b - u) * (u - c) > 0.0) {  // between b and c
        fu = along(f, x, d, u);
        if (fu < fc) {
          a = b;
          fa = fb;
          b = u;
          fb = fu;
          break;
        }
        if (fu > fb) {
          c = u;
          fc = fu;
          break;
        }
        u = c + golden * (c - b);
        fu = along(f, x, d, u);
      } else if ((c - u) * (u - ulim) > 0.0) {  // between c and the limit
        fu = along(f, x, d, u);
        if (fu < fc) {
          b = c;
          fb = fc;
          c = u;
          fc = fu;
          u = c + golden * (c - b);
          fu = along(f, x, d, u);
        }
      } else {
        u = c + golden * (c - b);
        fu = along(f, x, d, u);
      }
      a = b;
      fa = fb;
      b = c;
      fb = fc;
      c = u;
      fc = fu;
    }
    return {a, fa, b, fb, c, fc};
  }

  double restore(std::span<double> x, double f0) {
    std::copy(base_.begin(), base_.end(), x.begin());
    return f0;
  }

  int n_;
  PowellSettings settings_;
  std::vector<double> directions_;  // row i = direction i
  std::vector<double> start_, trial_, extrapolated_, base_;
  int evaluations_ = 0;
  bool nonFinite_ = false;
};

}  // namespace eemc
