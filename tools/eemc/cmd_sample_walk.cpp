// eemc sample-walk: writes the bundled procedural neutral walk, or a variation of its gait (the own-data
// training fixture makes clips of distinct tempo and swing with these options: tools/fixtures).
#include <cstdio>
#include <cstdlib>

#include <eemc/offline/sample_motion.hpp>

#include "cli_output.hpp"
#include "cli_util.hpp"
#include "commands.hpp"

namespace eemc::cli {

namespace {
constexpr Option kOptions[] = {kOutBvhOption,
                               kSecondsOption,
                               {"--speed", "M/S", "walking speed along +Z (default 1.25)", OptionKind::kNumber, 0.05, 5.0},
                               {"--step-period", "S", "seconds per gait cycle, two steps (default 1.1)", OptionKind::kNumber, 0.3, 4.0},
                               {"--arm-swing", "DEG", "arm swing amplitude (default 18)", OptionKind::kNumber, 0.0, 60.0},
                               {"--hip-swing", "DEG", "hip swing amplitude (default 24)", OptionKind::kNumber, 0.0, 50.0}};
}  // namespace

static int runSampleWalk(int argc, char** argv) {
  Args args = parseArgs(argc, argv, kSampleWalkCommand);
  if (!args.error.empty()) return usageError(args.error);
  auto out = args.get("-o");
  if (!args.positional.empty()) return usageError("sample-walk takes no positional arguments");
  SampleWalkOptions options;
  args.number("--seconds", options.seconds);
  args.number("--speed", options.speed);
  args.number("--step-period", options.stepPeriod);
  args.number("--arm-swing", options.armSwing);
  args.number("--hip-swing", options.hipSwing);
  if (auto st = writeOutputBvh(*out, makeSampleWalk(options)); !st) return fail(st.error());
  std::printf("wrote %s\n", out->c_str());
  return 0;
}

extern const Command kSampleWalkCommand{"sample-walk", "",    "write the bundled procedural neutral walk (or a variation of its gait)",
                                        kOptions,      false, runSampleWalk};

}  // namespace eemc::cli
