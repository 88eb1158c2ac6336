#include <cstdio>
#include <memory>

#include <eemc/eemc.hpp>

// A consumer's first steps: the shipped models from where the package says they are, one controller,
// a few seconds of the bundled walk with an edit, and a reading.
int main() {
  const eemc::BvhClip clip = eemc::makeSampleWalk();
  auto loaded = eemc::loadModelBundle(EEMC_CONSUMER_MODELS);
  if (!loaded) {
    std::fprintf(stderr, "consumer: %s\n", loaded.error().message.c_str());
    return 1;
  }
  // The pack, as an engine ships the models: the same readings as the JSON bundle.
  auto pack = eemc::loadModelPack(EEMC_CONSUMER_PACK);
  if (!pack) {
    std::fprintf(stderr, "consumer: %s\n", pack.error().message.c_str());
    return 1;
  }
  eemc::LmaFeatureVector features{};
  if (!pack->generateDirect(eemc::Pad{-0.6f, -0.4f, -0.3f}, features)) return 1;
  const eemc::Pad a = loaded->classify(features), b = pack->classify(features);
  if (a.p != b.p || a.a != b.a || a.d != b.d) {
    std::fprintf(stderr, "consumer: the pack and the JSON bundle read differently\n");
    return 1;
  }
  auto models = std::make_shared<const eemc::ModelBundle>(std::move(loaded).value());
  auto controller = eemc::EmotionController<eemc::Skeleton>::create(clip.skeleton, models);
  if (!controller) {
    std::fprintf(stderr, "consumer: %s\n", controller.error().message.c_str());
    return 1;
  }
  if (!controller->setTargetPAD(-0.6f, -0.4f, -0.3f)) return 1;
  eemc::Pose in(clip.skeleton.jointCount()), out(clip.skeleton.jointCount());
  for (int f = 0; f < clip.frameCount; ++f) {
    clip.poseInto(f, in);
    if (!controller->update(in, clip.frameTime, out)) return 1;
  }
  const eemc::Classification c = controller->classify();
  std::printf("consumer ok: %d frames, shown reads %s after %lld keyframes\n", clip.frameCount, std::string(c.nearest.label->display).c_str(),
              static_cast<long long>(c.keyframes));
  return c.keyframes > 0 ? 0 : 1;
}
