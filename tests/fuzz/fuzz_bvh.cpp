// libFuzzer target: readBvhString on arbitrary bytes. Whatever loads must be consistent (a value per
// channel per frame, finite poses) and must write back to text that reads again to the same shape.
// Built and run by scripts/fuzz.sh.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include <eemc/bvh/bvh.hpp>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  auto clip = eemc::readBvhString(text, "fuzz.bvh");
  if (!clip.ok()) {
    if (clip.error().message.empty()) __builtin_trap();  // every failure must say why
    for (char c : clip.error().message)
      if (static_cast<unsigned char>(c) < 0x20) __builtin_trap();  // and be safe to print
    return 0;
  }
  const int channels = clip->skeleton.channelCount();
  if (clip->frameCount < 1 || clip->values.size() != static_cast<std::size_t>(clip->frameCount) * static_cast<std::size_t>(channels))
    __builtin_trap();
  eemc::Pose pose(clip->skeleton.jointCount());
  for (int f = 0; f < clip->frameCount && f < 3; ++f) {
    clip->poseInto(f, pose);
    for (int j = 0; j < pose.jointCount(); ++j)
      if (!eemc::isFinite(pose.translations[j]) || !eemc::isFinite(pose.rotations[j])) __builtin_trap();
  }
  eemc::BvhReadOptions same;
  same.metresPerFileUnit = clip->metresPerFileUnit;
  auto again = eemc::readBvhString(eemc::writeBvhString(*clip), "fuzz-written.bvh", same);
  if (!again.ok() || again->frameCount != clip->frameCount || again->skeleton.jointCount() != clip->skeleton.jointCount() ||
      again->skeleton.channelCount() != channels)
    __builtin_trap();
  return 0;
}
