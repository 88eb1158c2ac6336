// eemc: command-line front end of the Emotionally Expressive Motion Controller.
#include <cstdio>
#include <cstring>

#include "commands.hpp"

namespace {
void printHelp() {
  std::printf("usage: eemc <command> [arguments]\n\ncommands:\n");
  for (const auto& c : eemc::cli::kCommands) std::printf("  %s\n", c.usage);
}
}  // namespace

int main(int argc, char** argv) {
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
