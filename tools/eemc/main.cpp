// eemc: command-line front end of the Emotionally Expressive Motion Controller.
#include <cstdio>
#include <cstring>
#include <new>
#include <string>

#include "cli_output.hpp"
#include "commands.hpp"

namespace {
void printHelp() {
  std::printf("usage: eemc <command> [arguments]   (eemc <command> --help for one command)\n\ncommands:\n");
  for (const eemc::cli::Command* c : eemc::cli::kCommands) {
    const std::string args = eemc::cli::synopsis(*c);
    std::printf("  %.*s%s%s\n      %.*s\n", static_cast<int>(c->name.size()), c->name.data(), args.empty() ? "" : " ", args.c_str(),
                static_cast<int>(c->summary.size()), c->summary.data());
  }
  std::printf("\nevery command that reads BVH files also takes:\n%s", eemc::cli::optionList(eemc::cli::kBvhReadOptions).c_str());
}

void printCommandHelp(const eemc::cli::Command& c) {
  const std::string args = eemc::cli::synopsis(c);
  std::printf("usage: eemc %.*s%s%s\n\n%.*s\n", static_cast<int>(c.name.size()), c.name.data(), args.empty() ? "" : " ", args.c_str(),
              static_cast<int>(c.summary.size()), c.summary.data());
  if (!c.options.empty()) std::printf("\noptions:\n%s", eemc::cli::optionList(c.options).c_str());
  if (c.readsBvh) std::printf("\nBVH input:\n%s", eemc::cli::optionList(eemc::cli::kBvhReadOptions).c_str());
}
}  // namespace

int main(int argc, char** argv) {
  eemc::cli::installInterruptCleanup();
  if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h")) {
    printHelp();
    return argc < 2 ? 2 : 0;
  }
  for (const eemc::cli::Command* c : eemc::cli::kCommands) {
    if (c->name != argv[1]) continue;
    for (int i = 2; i < argc; ++i)
      if (!std::strcmp(argv[i], "--help") || (i == 2 && !std::strcmp(argv[i], "-h"))) {
        printCommandHelp(*c);
        return 0;
      }
    try {
      return c->run(argc - 1, argv + 1);
    } catch (const std::bad_alloc&) {
      // The library reports what it can as errors; an allocation that fails elsewhere ends here, with
      // one line rather than an abort.
      std::fprintf(stderr, "eemc: error: out of memory\n");
      return 1;
    }
  }
  std::fprintf(stderr, "eemc: unknown command '%s' (see 'eemc --help')\n", argv[1]);
  return 2;
}
