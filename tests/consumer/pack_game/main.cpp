// A pack-only game: the shipped pack from where the package put it, a controller on the bundled
// skeleton for a few seconds of the sample walk toward Sad, and checks of what came out.
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include <eemc/emotion_controller.hpp>
#include <eemc/io/model_pack.hpp>
#include <eemc/offline/sample_motion.hpp>

namespace {
int fail(const std::string& why) {
  std::fprintf(stderr, "pack_game: %s\n", why.c_str());
  return 1;
}
}  // namespace

int main() {
  // A missing pack is an error that names it, not a crash.
  auto missing = eemc::loadModelPack(std::string(EEMC_GAME_PACK) + ".missing");
  if (missing || missing.error().message.find(".missing") == std::string::npos) return fail("a missing pack was not reported by name");

  auto loaded = eemc::loadModelPack(EEMC_GAME_PACK);
  if (!loaded) return fail(loaded.error().message);
  auto models = std::make_shared<const eemc::ModelBundle>(std::move(loaded).value());
  const eemc::BvhClip clip = eemc::makeSampleWalk();
  auto controller = eemc::EmotionController<eemc::Skeleton>::create(clip.skeleton, models);
  if (!controller) return fail(controller.error().message);
  if (auto st = controller->setTargetPAD(-0.6f, -0.4f, -0.3f); !st) return fail(st.error().message);

  const std::size_t joints = static_cast<std::size_t>(clip.skeleton.jointCount());
  eemc::Pose in(clip.skeleton.jointCount()), out(clip.skeleton.jointCount());
  double largestEdit = 0.0;
  for (int f = 0; f < clip.frameCount; ++f) {
    clip.poseInto(f, in);
    if (auto st = controller->update(in, clip.frameTime, out); !st) return fail(st.error().message);
    for (std::size_t j = 0; j < joints; ++j) {
      const eemc::Quat& q = out.rotations[j];
      if (!std::isfinite(q.w) || std::abs(glm::length(q) - 1.0) > 1e-6) return fail("a non-unit rotation came out");
      largestEdit = std::max(largestEdit, 1.0 - std::abs(glm::dot(q, in.rotations[j])));
    }
  }
  const eemc::Classification reading = controller->classify();
  if (reading.keyframes <= 0) return fail("the shown motion was never classified");
  // Sad bends the body: some joint must turn away from the input.
  if (largestEdit < 1e-4) return fail("the controller did not edit the walk");
  std::printf("pack_game ok: %d frames, largest edit 1 - |q.q'| = %.4f, shown reads %s after %lld keyframes\n", clip.frameCount, largestEdit,
              std::string(reading.nearest.label->display).c_str(), static_cast<long long>(reading.keyframes));
  return 0;
}
