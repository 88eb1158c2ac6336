// examples/restyle: one BVH in, the six test emotions out.
//   eemc-example-restyle [IN.bvh] [--out DIR] [--models DIR]
// Without IN.bvh: the dataset's first neutral walk, else the bundled one (examples/common/example_input.hpp).
#include <cstdio>
#include <memory>
#include <string>

#include <eemc/eemc.hpp>

#include "example_input.hpp"

int main(int argc, char** argv) {
  eemc::examples::ExampleArgs args;
  if (!eemc::examples::parseExampleArgs(argc, argv, args)) {
    std::fprintf(stderr, "usage: eemc-example-restyle [IN.bvh] [--out DIR] [--models DIR]\n");
    return 2;
  }
  auto input = eemc::examples::loadExampleInput(args);
  if (!input) {
    std::fprintf(stderr, "restyle: %s\n", input.error().message.c_str());
    return 1;
  }
  const std::string& in = input->name;
  const std::string& outDir = args.outDir;
  const eemc::BvhClip& clip = input->clip;
  const std::shared_ptr<const eemc::ModelBundle>& shared = input->models;

  std::printf("input: %s (%d frames)\n%-10s %-22s %-22s %s\n", in.c_str(), clip.frameCount, "emotion", "PAD before", "PAD after", "closer?");
  int closer = 0;
  for (const char* name : eemc::kTestEmotions) {
    const eemc::Pad target = eemc::findEmotionPreset(name)->pad;
    auto r = eemc::restyleClip(clip, shared, target);
    if (!r) {
      std::fprintf(stderr, "restyle %s: %s\n", name, r.error().message.c_str());
      return 1;
    }
    const std::string path = outDir + "/restyled_" + name + ".bvh";
    if (auto st = eemc::writeBvhFile(path, r->clip); !st) {
      std::fprintf(stderr, "restyle: %s\n", st.error().message.c_str());
      return 1;
    }
    const bool better = eemc::padDistance(r->after, target) < eemc::padDistance(r->before, target);
    closer += better;
    std::printf("%-10s %+.2f %+.2f %+.2f       %+.2f %+.2f %+.2f       %s  -> %s\n", name, r->before.p, r->before.a, r->before.d, r->after.p,
                r->after.a, r->after.d, better ? "yes" : "no", path.c_str());
  }
  std::printf("%d of 6 edits read closer to their target than the input\n", closer);
  return 0;
}
