// examples/restyle: one BVH in, the six test emotions out.
//   eemc-example-restyle [IN.bvh] [--out DIR] [--models DIR]
// Without IN.bvh it uses the dataset's first neutral walk when ../shared (or $EEMC_DATA) is there,
// else the bundled procedural walk, so it always runs.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>

#include <eemc/eemc.hpp>

#include "eemc_data_dir.hpp"

int main(int argc, char** argv) {
  std::string in, outDir = ".", models = std::string(EEMC_SOURCE_DIR) + "/models";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--out" && i + 1 < argc)
      outDir = argv[++i];
    else if (a == "--models" && i + 1 < argc)
      models = argv[++i];
    else if (!a.empty() && a[0] != '-')
      in = a;
    else {
      std::fprintf(stderr, "usage: eemc-example-restyle [IN.bvh] [--out DIR] [--models DIR]\n");
      return 2;
    }
  }
  eemc::BvhClip clip;
  if (in.empty()) {
    const std::string candidate = eemc::tools::defaultNeutralWalk();
    if (std::filesystem::exists(candidate)) in = candidate;
  }
  if (!in.empty()) {
    auto loaded = eemc::readBvhFile(in);
    if (!loaded) {
      std::fprintf(stderr, "restyle: %s\n", loaded.error().message.c_str());
      return 1;
    }
    clip = std::move(loaded).value();
  } else {
    in = "(bundled procedural walk)";
    clip = eemc::makeSampleWalk();
  }
  auto bundle = eemc::loadModelBundle(models + "/eemc-models.json");
  if (!bundle) {
    std::fprintf(stderr, "restyle: %s\n", bundle.error().message.c_str());
    return 1;
  }
  auto shared = std::make_shared<const eemc::ModelBundle>(std::move(bundle).value());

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
