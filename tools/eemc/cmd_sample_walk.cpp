// eemc sample-walk: writes the bundled procedural neutral walk (arguments: kCommands in commands.hpp).
#include <cstdio>
#include <cstdlib>

#include <eemc/sample_motion.hpp>

#include "cli_util.hpp"
#include "commands.hpp"

namespace eemc::cli {

int runSampleWalk(int argc, char** argv) {
  Args args = parseArgs(argc, argv, {"-o", "--seconds"}, {});
  if (!args.error.empty()) return usageError(args.error);
  auto out = args.get("-o");
  if (!out || !args.positional.empty()) return usageError("sample-walk needs -o OUT.bvh and no other arguments");
  SampleWalkOptions options;
  if (auto e = parseNumberOption(args, "--seconds", 0.05, 3600.0, options.seconds); !e.empty()) return usageError(e);
  if (auto st = writeBvhFile(*out, makeSampleWalk(options)); !st) return fail(st.error());
  std::printf("wrote %s\n", out->c_str());
  return 0;
}

}  // namespace eemc::cli
