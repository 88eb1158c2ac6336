#include <cstdio>
#include <memory>

#include <eemc/eemc.hpp>

// A consumer's first steps: the shipped models from where the package says they are, one controller,
// a few seconds of the bundled walk with an edit, and a reading.
int main() {
  const eemc::BvhClip clip = eemc::makeSampleWalk();
  auto loaded = eemc::ModelBundle::load(EEMC_CONSUMER_MODELS);
  if (!loaded) {
    std::fprintf(stderr, "consumer: %s\n", loaded.error().message.c_str());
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
  std::printf("consumer ok: %d frames, shown reads %s after %lld keyframes\n", clip.frameCount,
              std::string(c.nearest.label->display).c_str(), static_cast<long long>(c.keyframes));
  return c.keyframes > 0 ? 0 : 1;
}
