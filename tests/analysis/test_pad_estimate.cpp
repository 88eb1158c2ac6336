#include <algorithm>
#include <numeric>
#include <random>
#include <vector>

#include <catch2/catch.hpp>

#include <eemc/analysis/pad_estimate.hpp>

using namespace eemc;

namespace {
// The clip-final rule (docs/method.md, Classifier) written the obvious way (sort everything), as the oracle for the streaming version.
double clipFinalBySorting(std::vector<double> x) {
  if (x.empty()) return 0.0;
  if (x.size() == 1) return x[0];
  std::vector<std::size_t> order(x.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return std::abs(x[a]) > std::abs(x[b]); });
  long pos = std::count_if(x.begin(), x.end(), [](double v) { return v >= 0.0; });
  long neg = static_cast<long>(x.size()) - pos;
  int majority = pos > neg ? 1 : (neg > pos ? -1 : 0);
  if (majority != 0) {
    for (std::size_t k = 0; k < 3 && k < order.size(); ++k) {
      const double v = x[order[k]];
      if ((v >= 0.0 ? 1 : -1) == majority) {
        double rest = 0.0;
        for (std::size_t i = 0; i < x.size(); ++i)
          if (i != order[k]) rest += x[i];
        return 0.5 * v + 0.5 * rest / static_cast<double>(x.size() - 1);
      }
    }
  }
  return std::accumulate(x.begin(), x.end(), 0.0) / static_cast<double>(x.size());
}

double streamed(const std::vector<double>& x) {
  ClipFinalAxis axis;
  for (double v : x) axis.add(v);
  return axis.value();
}
}  // namespace

TEST_CASE("Clip-final rule: small and hand-worked cases", "[pad]") {
  CHECK(streamed({}) == 0.0);
  CHECK(streamed({0.4}) == 0.4);
  CHECK(streamed({0.2, -0.6}) == Approx(-0.2));  // one each: no strict majority, plain mean
  CHECK(streamed({0.2, 0.6}) == Approx(0.4));    // 0.5 * 0.6 + 0.5 * 0.2
  // Majority positive (zero counts as positive); the largest |x| is negative, so the second is taken.
  CHECK(streamed({0.0, 0.3, -0.9, 0.5, 0.1}) == Approx(0.5 * 0.5 + 0.5 * (0.0 + 0.3 - 0.9 + 0.1) / 4));
  // No majority-sign value among the top three: plain mean.
  CHECK(streamed({-0.9, -0.8, -0.7, 0.1, 0.2, 0.3, 0.05}) == Approx((-0.9 - 0.8 - 0.7 + 0.1 + 0.2 + 0.3 + 0.05) / 7));
}

TEST_CASE("Clip-final rule: streaming equals sorting on random and tied data", "[pad]") {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_int_distribution<int> coarse(-4, 4);
  for (int trial = 0; trial < 2000; ++trial) {
    const int n = trial % 40;
    std::vector<double> x(n);
    for (auto& v : x) v = trial % 2 ? u(rng) : coarse(rng) * 0.25;  // the second kind has many |x| ties
    INFO("trial " << trial);
    CHECK(streamed(x) == Approx(clipFinalBySorting(x)).margin(1e-12));
  }
}

TEST_CASE("Clip-final reading: past two seconds the first second is left out", "[pad]") {
  constexpr auto warmup = static_cast<int>(ClipFinalPad::kWarmupKeyframes);
  // A start from standing (strongly negative) followed by steady walking (slightly positive).
  auto reading = [](int n) {
    std::vector<double> x;
    for (int i = 0; i < n; ++i) x.push_back(i < warmup ? -0.6 + 0.01 * i : 0.05 + 0.002 * i);
    return x;
  };
  auto clipFinal = [](const std::vector<double>& x) {
    ClipFinalPad pad;
    for (double v : x) pad.add(Pad{static_cast<float>(v), static_cast<float>(-v), 0.0f});
    return pad;
  };
  for (int n : {1, warmup, 2 * warmup}) {  // short clips: every keyframe counts
    const std::vector<double> x = reading(n);
    INFO(n << " keyframes");
    CHECK(clipFinal(x).value().p == Approx(clipFinalBySorting(std::vector<double>(x.begin(), x.end()))).margin(1e-6));
  }
  for (int n : {2 * warmup + 1, 40}) {
    const std::vector<double> x = reading(n);
    INFO(n << " keyframes");
    const ClipFinalPad pad = clipFinal(x);
    CHECK(pad.count() == n);
    CHECK(pad.value().p == Approx(clipFinalBySorting(std::vector<double>(x.begin() + warmup, x.end()))).margin(1e-6));
    CHECK(pad.value().a == Approx(-pad.value().p).margin(1e-6));
    CHECK(pad.value().p > 0.0);  // the standing start no longer decides the reading
  }
}

TEST_CASE("Live estimate: mean of the last ten", "[pad]") {
  LivePadEstimate live;
  CHECK(live.value() == Pad{});
  for (int i = 1; i <= 25; ++i) {
    live.add(Pad{static_cast<float>(i), 0.0f, -static_cast<float>(i)});
    const int first = std::max(1, i - 9);
    const double mean = (first + i) / 2.0;
    CHECK(live.value().p == Approx(mean));
    CHECK(live.value().d == Approx(-mean));
  }
  CHECK(live.count() == LivePadEstimate::kWindow);
  ClipFinalPad all;
  all.add({0.1f, 0.2f, 0.3f});
  all.add({0.3f, 0.4f, 0.5f});
  CHECK(all.value().p == Approx(0.2));
  CHECK(all.count() == 2);
}

TEST_CASE("Live estimate: the spread of the last ten about their mean", "[pad]") {
  LivePadEstimate e;
  CHECK(e.spread() == 0.0);
  for (int i = 0; i < 10; ++i) e.add({0.2f, -0.1f, 0.3f});
  CHECK(e.spread() == Approx(0.0).margin(1e-7));
  // Five at +0.1 and five at -0.1 on one axis: every reading 0.1 from the mean.
  for (int i = 0; i < 10; ++i) e.add({i % 2 ? 0.1f : -0.1f, 0.0f, 0.0f});
  CHECK(e.spread() == Approx(0.1).epsilon(1e-6));
}
