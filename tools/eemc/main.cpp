// eemc: command-line front end of the Emotionally Expressive Motion Controller.
#include <csignal>
#include <cstdio>
#include <cstring>

#include <eemc/bvh.hpp>

#include "commands.hpp"

namespace {
void printHelp() {
  std::printf("usage: eemc <command> [arguments]\n\ncommands:\n");
  for (const auto& c : eemc::cli::kCommands) std::printf("  %s\n", c.usage);
  std::printf("\nevery command that reads BVH files also takes:\n"
              "  --units m|cm|mm|in|ft|X   file units (X metres per unit); default: detected from the leg length\n"
              "  --max-bvh-mb N            refuse BVH files larger than N MiB (default 256)\n");
}

// Interrupted mid-write: remove the temporary file, then die of the signal as the caller expects.
extern "C" void onTerminatingSignal(int sig) {
  eemc::removePendingTemporaryFile();
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}
}  // namespace

int main(int argc, char** argv) {
  std::signal(SIGINT, onTerminatingSignal);
  std::signal(SIGTERM, onTerminatingSignal);
#ifdef SIGHUP
  std::signal(SIGHUP, onTerminatingSignal);
#endif
  if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h")) {
    printHelp();
    return argc < 2 ? 2 : 0;
  }
  for (const auto& c : eemc::cli::kCommands) {
    if (!std::strcmp(argv[1], c.name)) return c.run(argc - 1, argv + 1);
  }
  std::fprintf(stderr, "eemc: unknown command '%s' (see 'eemc --help')\n", argv[1]);
  return 2;
}
