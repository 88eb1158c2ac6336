// bench/ab: is a change to the headers faster, and does it compute the same poses? Both versions run in
// one process, alternated in bursts of 60 frames, so the machine's drifts (this project's development VM
// changes speed by up to 40 % for minutes at a time) hit both alike. An A/A run reads 0.99-1.01.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

std::string abASetup(const std::string&, const std::string&);
std::string abBSetup(const std::string&, const std::string&);
int abAWorkloadCount();
std::uint64_t abARun(int, int);
std::uint64_t abBRun(int, int);
std::vector<double> abAPositions(int, double&);
std::vector<double> abBPositions(int, double&);

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: ab MODELS.json CAPTURED.bvh [rounds]\n");
    return 2;
  }
  const int rounds = argc > 3 ? std::max(2, std::atoi(argv[3])) : 150;
  for (auto setup : {abASetup, abBSetup})
    if (const std::string e = setup(argv[1], argv[2]); !e.empty()) {
      std::fprintf(stderr, "ab: %s\n", e.c_str());
      return 1;
    }
  const char* names[] = {
      "synthetic (-0.6,-0.4,-0.3)", "captured Sad", "captured Confident", "captured Tired", "captured Afraid", "captured Angry", "captured Happy"};
  constexpr int kBurst = 60;
  std::printf("%-27s %9s %9s %7s %7s   %-11s %s\n", "workload", "A k/frame", "B k/frame", "B/A", "B/A p10", "iterations",
              "joints: max / mean |B - A|");
  double sumA = 0.0, sumB = 0.0;
  int different = 0;
  for (int w = 0; w < abAWorkloadCount(); ++w) {
    (void)abARun(w, kBurst), (void)abBRun(w, kBurst);  // warm both
    std::vector<double> a, b;
    for (int r = 0; r < rounds; ++r) {  // alternate which goes first
      if (r % 2)
        a.push_back(static_cast<double>(abARun(w, kBurst))), b.push_back(static_cast<double>(abBRun(w, kBurst)));
      else
        b.push_back(static_cast<double>(abBRun(w, kBurst))), a.push_back(static_cast<double>(abARun(w, kBurst)));
    }
    std::sort(a.begin(), a.end());
    std::sort(b.begin(), b.end());
    const double ma = a[a.size() / 2] / kBurst / 1e3, mb = b[b.size() / 2] / kBurst / 1e3;
    const double la = a[a.size() / 10] / kBurst / 1e3, lb = b[b.size() / 10] / kBurst / 1e3;
    double ia = 0.0, ib = 0.0, worst = 0.0, sum = 0.0;
    const std::vector<double> pa = abAPositions(w, ia), pb = abBPositions(w, ib);
    if (pa.size() != pb.size())
      worst = INFINITY;
    else
      for (std::size_t i = 0; i < pa.size(); i += 3) {
        const double d = std::hypot(pa[i] - pb[i], pa[i + 1] - pb[i + 1], pa[i + 2] - pb[i + 2]);
        worst = std::max(worst, d);
        sum += d;
      }
    const double mean = pa.empty() ? 0.0 : sum / static_cast<double>(pa.size() / 3);
    different += worst > 0.0;
    if (w > 0) sumA += ma, sumB += mb;
    std::printf("%-27s %9.2f %9.2f %7.3f %7.3f   %5.2f %5.2f %.3g / %.3g m\n", names[w], ma, mb, mb / ma, lb / la, ia, ib, worst, mean);
  }
  std::printf(
      "captured mean B/A %.3f (k = thousand time-stamp-counter cycles, medians of %d bursts of %d frames); "
      "%d of %d workloads with different poses\n",
      sumB / sumA, rounds, kBurst, different, abAWorkloadCount());
}
