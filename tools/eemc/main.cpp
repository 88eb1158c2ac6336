// eemc: command-line front end of the Emotionally Expressive Motion Controller.
#include <csignal>
#include <cstdio>
#include <cstring>

#include <eemc/bvh.hpp>

#include "commands.hpp"

namespace {
constexpr const char* kBvhOptionsHelp =
    "  --units m|cm|mm|in|ft|X   file units (X metres per unit); default: detected from the leg length\n"
    "  --max-bvh-mb N            refuse BVH files larger than N MiB (default 256)\n";

void printHelp() {
  std::printf("usage: eemc <command> [arguments]   (eemc <command> --help for one command)\n\ncommands:\n");
  for (const auto& c : eemc::cli::kCommands) std::printf("  %s %s\n      %s\n", c.name, c.arguments, c.summary);
  std::printf("\nevery command that reads BVH files also takes:\n%s", kBvhOptionsHelp);
}

void printCommandHelp(const eemc::cli::Command& c) {
  std::printf("usage: eemc %s %s\n\n%s\n", c.name, c.arguments, c.summary);
  if (c.readsBvh) std::printf("\nBVH input:\n%s", kBvhOptionsHelp);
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
    if (std::strcmp(argv[1], c.name) != 0) continue;
    for (int i = 2; i < argc; ++i)
      if (!std::strcmp(argv[i], "--help") || (i == 2 && !std::strcmp(argv[i], "-h"))) {
        printCommandHelp(c);
        return 0;
      }
    return c.run(argc - 1, argv + 1);
  }
  std::fprintf(stderr, "eemc: unknown command '%s' (see 'eemc --help')\n", argv[1]);
  return 2;
}
