// eemc pack: the model bundle as one binary pack (include/eemc/io/model_pack.hpp), which an engine
// loads without a JSON parser in a small fraction of the JSON bundle's time. The pack is read back and
// checked against the bundle it came from before the command reports success.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>

#include <eemc/io/model_bundle_json.hpp>
#include <eemc/io/model_pack.hpp>
#include <eemc/models/emotion_labels.hpp>

#include "cli_output.hpp"
#include "cli_util.hpp"
#include "commands.hpp"

namespace eemc::cli {

namespace {
constexpr Option kOptions[] = {kModelsOption, required(Option{"-o", "OUT.pack", "the pack to write", OptionKind::kText})};

// The pack's bundle gives the JSON bundle's readings, bit for bit: every label's PAD through the
// generator, and the generated features through the classifier.
Status samePredictions(const ModelBundle& a, const ModelBundle& b) {
  auto wa = a.makeGeneratorWorkspace(), wb = b.makeGeneratorWorkspace();
  for (const EmotionLabel& label : kEmotionLabels) {
    LmaFeatureVector fa{}, fb{}, da{}, db{};
    if (auto st = a.generate(label.pad, fa, wa); !st) return st;
    if (auto st = b.generate(label.pad, fb, wb); !st) return st;
    if (a.hasDirectForests()) {
      if (auto st = a.generateDirect(label.pad, da); !st) return st;
      if (auto st = b.generateDirect(label.pad, db); !st) return st;
    }
    const Pad pa = a.classify(fa), pb = b.classify(fb);
    if (fa != fb || da != db || pa.p != pb.p || pa.a != pb.a || pa.d != pb.d)
      return makeError(ErrorCode::kValidationError, "pack: the pack's models disagree with the bundle's at label " + std::string(label.key));
  }
  return {};
}
}  // namespace

static int runPack(int argc, char** argv) {
  Args args = parseArgs(argc, argv, kPackCommand);
  if (!args.error.empty()) return usageError(args.error);
  if (!args.positional.empty()) return usageError("pack takes no positional arguments");
  const std::string source = modelBundlePath(args.get("--models"));
  auto bundle = loadModelBundle(source);
  if (!bundle) return fail(bundle.error());
  auto bytes = writeModelPack(*bundle);
  if (!bytes) return fail(bytes.error());
  const auto t0 = std::chrono::steady_clock::now();
  auto back = readModelPack(std::as_bytes(std::span<const char>(*bytes)), "pack");
  const double readMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (!back) return fail(back.error());
  if (auto st = samePredictions(*bundle, *back); !st) return fail(st.error());
  const std::string out = *args.get("-o");
  if (auto st = writeOutputFile(out, *bytes); !st) return fail(st.error());
  std::size_t forests = 3 + bundle->latentForests().size() + bundle->directForests().size();
  std::printf("wrote %s: %.2f MB, %zu forests, decoder %s, expression layer %s (read back in %.1f ms, same predictions)\n", out.c_str(),
              static_cast<double>(bytes->size()) / 1e6, forests, bundle->hasGenerator() ? "yes" : "no", bundle->hasExpressionLayer() ? "yes" : "no",
              readMs);
  return 0;
}

extern const Command kPackCommand{"pack", "", "write the model bundle as one binary pack (what an engine loads fastest)", kOptions, false, runPack};

}  // namespace eemc::cli
