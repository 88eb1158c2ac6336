// libFuzzer target: loadModelBundleFromMemory with the fuzzer's bytes as the manifest and the files of
// the fixture bundle (tests/data/models/bundle, plus the shipped expression layer as "expression.json")
// as the files it may name, so mutations reach every manifest field, the path checks, the role and
// range checks and each sub-model's loader. Whatever loads must classify and generate finite values.
// Built and run by scripts/fuzz.sh, which sets EEMC_FUZZ_BUNDLE_DIR and EEMC_FUZZ_EXPRESSION.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <string_view>

#include <eemc/io/model_bundle_json.hpp>
#include <eemc/models/emotion_labels.hpp>

namespace {
std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Every file of the bundle but its manifest, by its path relative to the bundle ('/' separated).
const std::map<std::string, std::string>& bundleFiles() {
  static const std::map<std::string, std::string> files = [] {
    namespace fs = std::filesystem;
    std::map<std::string, std::string> f;
    const fs::path dir = EEMC_FUZZ_BUNDLE_DIR;
    for (const auto& e : fs::recursive_directory_iterator(dir))
      if (e.is_regular_file() && e.path().extension() == ".json" && e.path().filename() != "eemc-models.json")
        f[fs::relative(e.path(), dir).generic_string()] = slurp(e.path());
    f["expression.json"] = slurp(EEMC_FUZZ_EXPRESSION);
    if (f.size() < 34) __builtin_trap();  // 33 forests and a decoder, or the paths are wrong
    return f;
  }();
  return files;
}

bool finite(const eemc::Pad& p) { return std::isfinite(p.p) && std::isfinite(p.a) && std::isfinite(p.d); }
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::map<std::string, std::string_view, std::less<>> files(bundleFiles().begin(), bundleFiles().end());
  files["eemc-models.json"] = std::string_view(reinterpret_cast<const char*>(data), size);
  auto bundle = eemc::loadModelBundleFromMemory(files);
  if (!bundle.ok()) {
    if (bundle.error().message.empty()) __builtin_trap();  // every failure must say why
    return 0;
  }
  eemc::LmaFeatureVector features{};
  for (std::size_t i = 0; i < features.size(); ++i) features[i] = 0.1f * static_cast<float>(i);
  if (!finite(bundle->classify(features))) __builtin_trap();  // the forests are bounded at load
  for (const eemc::EmotionLabel& label : eemc::kEmotionLabels) {
    // Generated features are finite, or the call says why not.
    auto check = [&](const eemc::Status& st) {
      if (!st.ok() && st.error().message.empty()) __builtin_trap();
      if (st.ok())
        for (float v : features)
          if (!std::isfinite(v)) __builtin_trap();
    };
    if (bundle->hasDirectForests()) check(bundle->generateDirect(label.pad, features));
    if (bundle->hasGenerator()) {
      auto ws = bundle->makeGeneratorWorkspace();
      check(bundle->generate(label.pad, features, ws));
    }
    if (bundle->hasExpressionLayer()) {
      eemc::ExpressionMix mix;
      bundle->expressionLayer().addTo(mix, label.pad, 1.0, 0.0);
    }
  }
  return 0;
}
