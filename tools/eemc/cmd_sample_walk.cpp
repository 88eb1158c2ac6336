// eemc sample-walk: writes the bundled procedural neutral walk.
#include <cstdio>
#include <cstdlib>

#include <eemc/offline/sample_motion.hpp>

#include "cli_output.hpp"
#include "cli_util.hpp"
#include "commands.hpp"

namespace eemc::cli {

namespace {
constexpr Option kOptions[] = {kOutBvhOption, kSecondsOption};
}  // namespace

static int runSampleWalk(int argc, char** argv) {
  Args args = parseArgs(argc, argv, kSampleWalkCommand);
  if (!args.error.empty()) return usageError(args.error);
  auto out = args.get("-o");
  if (!args.positional.empty()) return usageError("sample-walk takes no positional arguments");
  SampleWalkOptions options;
  args.number("--seconds", options.seconds);
  if (auto st = writeOutputBvh(*out, makeSampleWalk(options)); !st) return fail(st.error());
  std::printf("wrote %s\n", out->c_str());
  return 0;
}

extern const Command kSampleWalkCommand{"sample-walk", "", "write the bundled procedural neutral walk", kOptions, false, runSampleWalk};

}  // namespace eemc::cli
