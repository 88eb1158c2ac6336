// Built and run by the portable_build_* tests with toolchains an engine may use: Clang with libc++
// (Android and Apple ship it; it has no floating-point from_chars before version 17) and GCC with glm's
// SIMD types (GLM_FORCE_INTRINSICS). Loads the JSON bundle (every threshold through the number parser of
// that build) and the pack (written by the default build), which must agree bit for bit; reads back a
// BVH it wrote; runs a controller. A program of one file: it compiles the pack reader here.
// Given a third argument, a reference readings file (another toolchain's readings.txt), it also
// compares its own readings with it (readings_across_toolchains).
#define EEMC_MODEL_PACK_IMPLEMENTATION
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <eemc/eemc.hpp>

namespace {
int failures = 0;
void check(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "portable_use: %s\n", what);
    ++failures;
  }
}

// A pose as an engine stores it: float translations and (x, y, z, w) float quaternions.
struct FloatPose {
  std::vector<float> t, q;
  int jointCount() const { return static_cast<int>(t.size() / 3); }
  eemc::Vec3 translation(int j) const {
    return {t[3 * static_cast<std::size_t>(j)], t[3 * static_cast<std::size_t>(j) + 1], t[3 * static_cast<std::size_t>(j) + 2]};
  }
  eemc::Quat rotation(int j) const {
    const std::size_t k = 4 * static_cast<std::size_t>(j);
    return eemc::Quat(q[k + 3], q[k], q[k + 1], q[k + 2]);
  }
};
FloatPose toFloats(const eemc::Pose& p) {
  FloatPose f;
  for (std::size_t j = 0; j < p.rotations.size(); ++j) {
    for (int i = 0; i < 3; ++i) f.t.push_back(static_cast<float>(p.translations[j][i]));
    const eemc::Quat& r = p.rotations[j];
    for (double c : {r.x, r.y, r.z, r.w}) f.q.push_back(static_cast<float>(c));
  }
  return f;
}

// What a game branches on, as numbers: every keyframe's reading of the shown motion (P, A, D, label
// margin) over three loops of the walk edited toward Sad, then the fitted coefficients and the effort;
// once from the pose as given, once from the pose stored as an engine's floats.
std::vector<double> readings(const eemc::BvhClip& walk, std::shared_ptr<const eemc::ModelBundle> models, bool engineFloats) {
  std::vector<double> r;
  auto ctl = eemc::EmotionController<eemc::Skeleton>::create(walk.skeleton, std::move(models));
  if (!ctl || !ctl->setTargetPAD(eemc::findEmotionPreset("Sad")->pad).ok()) return r;
  eemc::Pose in(walk.skeleton.jointCount()), out(walk.skeleton.jointCount());
  std::int64_t seen = 0;
  for (int f = 0; f < 3 * walk.frameCount; ++f) {
    walk.poseInto(f % walk.frameCount, in);
    const eemc::Status st = engineFloats ? ctl->update(toFloats(in), walk.frameTime, eemc::MutablePoseSpans{out.translations, out.rotations})
                                         : ctl->update(in, walk.frameTime, out);
    if (!st) return {};
    const eemc::Classification c = ctl->classify();
    if (c.keyframes == seen) continue;
    seen = c.keyframes;
    r.insert(r.end(), {c.live.p, c.live.a, c.live.d, c.labelMargin});
  }
  for (double k : ctl->coefficients()) r.push_back(k);
  r.push_back(ctl->effort());
  return r;
}
}  // namespace

int main(int argc, char** argv) {
  if (argc != 3 && argc != 4) {
    std::fprintf(stderr, "usage: portable_use MODELS_DIR TMP_DIR [REFERENCE_READINGS]\n");
    return 2;
  }
  const std::string modelsDir = argv[1], tmp = argv[2];
  auto json = eemc::loadModelBundle(modelsDir + "/eemc-models.json");
  auto pack = eemc::loadModelPack(modelsDir + "/eemc-models.pack");
  if (!json || !pack) {
    std::fprintf(stderr, "portable_use: %s\n", (!json ? json.error() : pack.error()).message.c_str());
    return 1;
  }
  // Same thresholds and weights: the same readings from both.
  auto wj = json->makeGeneratorWorkspace(), wp = pack->makeGeneratorWorkspace();
  for (const eemc::EmotionLabel& label : eemc::kEmotionLabels) {
    eemc::LmaFeatureVector a{}, b{}, da{}, db{};
    check(json->generate(label.pad, a, wj).ok() && pack->generate(label.pad, b, wp).ok(), "generate failed");
    check(json->generateDirect(label.pad, da).ok() && pack->generateDirect(label.pad, db).ok(), "generateDirect failed");
    check(a == b && da == db, "the JSON bundle and the pack generate different features");
    const eemc::Pad pa = json->classify(da, a), pb = pack->classify(db, b);
    check(pa.p == pb.p && pa.a == pb.a && pa.d == pb.d, "the JSON bundle and the pack classify differently");
  }
  // BVH text out and back in: every channel value through the number parser.
  const eemc::BvhClip walk = eemc::makeSampleWalk();
  const std::string path = tmp + "/portable_walk.bvh";
  check(eemc::writeBvhFile(path, walk).ok(), "cannot write the sample walk");
  auto back = eemc::readBvhFile(path);
  check(back.ok() && back->frameCount == walk.frameCount, "the written walk does not read back");
  // A controller on the sample walk, edited toward Sad.
  auto shared = std::make_shared<const eemc::ModelBundle>(std::move(pack).value());
  auto ctl = eemc::EmotionController<eemc::Skeleton>::create(walk.skeleton, shared);
  check(ctl.ok(), "controller create failed");
  if (ctl) {
    check(ctl->setTargetPAD(eemc::findEmotionPreset("Sad")->pad).ok(), "setTargetPAD failed");
    eemc::Pose in(walk.skeleton.jointCount()), out(walk.skeleton.jointCount());
    for (int f = 0; f < walk.frameCount; ++f) {
      walk.poseInto(f, in);
      if (!ctl->update(in, walk.frameTime, out).ok()) {
        check(false, "update failed");
        break;
      }
    }
    check(ctl->synthesisStatus() == eemc::SynthesisStatus::kReady, "no edit was synthesised");
    check(ctl->classify().keyframes > 0, "nothing was classified");
  }
  // The readings, written for another toolchain to compare with, and compared with one's when given.
  std::vector<double> mine = readings(walk, shared, false);
  const std::vector<double> floats = readings(walk, shared, true);
  check(mine.size() > 100 && floats.size() == mine.size(), "the readings run failed");
  mine.insert(mine.end(), floats.begin(), floats.end());
  {
    std::FILE* file = std::fopen((tmp + "/readings.txt").c_str(), "w");
    check(file != nullptr, "cannot write readings.txt");
    if (file) {
      for (double v : mine) std::fprintf(file, "%.17g\n", v);
      std::fclose(file);
    }
  }
  if (argc == 4) {
    std::vector<double> reference;
    std::ifstream ref(argv[3]);
    for (std::string line; std::getline(ref, line);) reference.push_back(std::strtod(line.c_str(), nullptr));
    double largest = reference.size() == mine.size() ? 0.0 : INFINITY;
    for (std::size_t i = 0; i < std::min(reference.size(), mine.size()); ++i) largest = std::max(largest, std::abs(reference[i] - mine[i]));
    std::printf("portable_use: %zu readings, %zu in %s, largest difference %.3g\n", mine.size(), reference.size(), argv[3], largest);
    check(largest <= 1e-4, "readings differ from the reference toolchain's by more than 1e-4");
  }
  std::printf("portable_use: %s\n", failures ? "FAILED" : "JSON bundle and pack agree, BVH round trip, controller ran");
  return failures ? 1 : 0;
}
