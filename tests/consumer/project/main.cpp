#include <cstdio>

#include <eemc/eemc.hpp>

int main() {
  const eemc::BvhClip clip = eemc::makeSampleWalk();
  auto track = eemc::roleTrackOf(clip);
  if (!track) return 1;
  std::printf("consumer ok: %d frames, L = %.3f m\n", clip.frameCount, track->bodyScale);
  return track->bodyScale > 0.5 ? 0 : 1;
}
