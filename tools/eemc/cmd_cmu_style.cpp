// eemc cmu-style: a clip of the shared data on a CMU-style rig (CMU names and unit, the neck on the
// chest), to run the evaluations on a rig unlike the actors' (scripts/cmu-style-data.sh converts the
// data's walks).
#include <cstdio>

#include <eemc/bvh/bvh.hpp>

#include "cli_output.hpp"
#include "cli_util.hpp"
#include "cmu_style_rig.hpp"
#include "commands.hpp"

namespace eemc::cli {

namespace {
constexpr Option kOptions[] = {kOutBvhOption};
}  // namespace

static int runCmuStyle(int argc, char** argv) {
  Args args = parseArgs(argc, argv, kCmuStyleCommand);
  if (!args.error.empty()) return usageError(args.error);
  if (args.positional.size() != 1) return usageError("cmu-style takes exactly one BVH file");
  BvhReadOptions readOptions;
  if (auto e = parseBvhReadOptions(args, readOptions); !e.empty()) return usageError(e);
  const std::string& path = args.positional[0];
  auto clip = readBvhFile(path, readOptions);
  if (!clip) return fail(clip.error());
  auto converted = tools::cmuStyleClip(*clip);
  if (!converted) return fail(Error{converted.error().code, path + ": " + converted.error().message});
  const auto out = args.get("-o");
  if (auto st = writeOutputBvh(*out, *converted); !st) return fail(st.error());
  std::printf("wrote %s\n", out->c_str());
  return 0;
}

extern const Command kCmuStyleCommand{"cmu-style", "IN.bvh", "the clip on a CMU-style rig: CMU names and unit, the neck on the chest",
                                      kOptions,    true,     runCmuStyle};

}  // namespace eemc::cli
