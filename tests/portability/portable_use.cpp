// Built and run by the portable_build_* tests with toolchains an engine may use: Clang with libc++
// (Android and Apple ship it; it has no floating-point from_chars before version 17) and GCC with glm's
// SIMD types (GLM_FORCE_INTRINSICS). Loads the JSON bundle (every threshold through the number parser of
// that build) and the pack (written by the default build), which must agree bit for bit; reads back a
// BVH it wrote; runs a controller. A program of one file: it compiles the pack reader here.
#define EEMC_MODEL_PACK_IMPLEMENTATION
#include <cstdio>
#include <memory>
#include <string>

#include <eemc/eemc.hpp>

namespace {
int failures = 0;
void check(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "portable_use: %s\n", what);
    ++failures;
  }
}
}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: portable_use MODELS_DIR TMP_DIR\n");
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
  std::printf("portable_use: %s\n", failures ? "FAILED" : "JSON bundle and pack agree, BVH round trip, controller ran");
  return failures ? 1 : 0;
}
