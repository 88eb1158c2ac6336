#pragma once
// What the BVH examples (restyle, physics) share: their command line, [IN.bvh] [--out DIR]
// [--models DIR] plus options of their own, and their input. Without IN.bvh an example uses the
// dataset's first neutral walk when ../shared (or $EEMC_DATA) is there, else the bundled procedural
// walk, so it always runs.
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <utility>

#include <eemc/bvh/bvh.hpp>
#include <eemc/core/result.hpp>
#include <eemc/io/model_bundle_json.hpp>
#include <eemc/models/model_bundle.hpp>
#include <eemc/offline/sample_motion.hpp>

#include "eemc_data_dir.hpp"

#ifndef EEMC_SOURCE_DIR
#error "EEMC_SOURCE_DIR is set by CMake (target eemc_example_common)"
#endif

namespace eemc::examples {

struct ExampleArgs {
  std::string in;  // IN.bvh; empty: the default walk
  std::string outDir = ".";
  std::string models = std::string(EEMC_SOURCE_DIR) + "/models";
};

// An option of the example's own that takes a value: returns whether it knows `name` (and took `value`).
using OwnOption = std::function<bool(const std::string& name, const char* value)>;

// Parses the command line; false on anything it does not know (the example prints its usage).
inline bool parseExampleArgs(int argc, char** argv, ExampleArgs& args, const OwnOption& own = {}) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--out" && i + 1 < argc)
      args.outDir = argv[++i];
    else if (a == "--models" && i + 1 < argc)
      args.models = argv[++i];
    else if (own && i + 1 < argc && own(a, argv[i + 1]))
      ++i;
    else if (!a.empty() && a[0] != '-')
      args.in = a;
    else
      return false;
  }
  return true;
}

struct ExampleInput {
  std::string name;  // the file read, or "(bundled procedural walk)"
  BvhClip clip;
  std::shared_ptr<const ModelBundle> models;
};

// The clip (IN.bvh, else the default walk) and the shipped model bundle.
inline Result<ExampleInput> loadExampleInput(const ExampleArgs& args) {
  ExampleInput input;
  input.name = args.in;
  if (input.name.empty()) {
    const std::string candidate = tools::defaultNeutralWalk();
    if (std::filesystem::exists(candidate)) input.name = candidate;
  }
  if (!input.name.empty()) {
    auto loaded = readBvhFile(input.name);
    if (!loaded) return loaded.error();
    input.clip = std::move(loaded).value();
  } else {
    input.name = "(bundled procedural walk)";
    input.clip = makeSampleWalk();
  }
  auto bundle = loadModelBundle(args.models + "/eemc-models.json");
  if (!bundle) return bundle.error();
  input.models = std::make_shared<const ModelBundle>(std::move(bundle).value());
  return input;
}

}  // namespace eemc::examples
