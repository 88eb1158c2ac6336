#pragma once
// Small helpers shared by the subcommands: argument scanning and one-line errors.
#include <cstdio>
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <eemc/emotion_labels.hpp>
#include <eemc/model_bundle.hpp>
#include <eemc/pad.hpp>
#include <eemc/result.hpp>

namespace eemc::cli {

// Exit codes: 0 success, 1 bad input data, 2 bad usage.
inline constexpr int kExitData = 1;
inline constexpr int kExitUsage = 2;

inline int fail(const Error& error) {
  std::fprintf(stderr, "eemc: error: %s\n", error.message.c_str());
  return kExitData;
}

inline int usageError(const std::string& message) {
  std::fprintf(stderr, "eemc: usage error: %s (see 'eemc --help')\n", message.c_str());
  return kExitUsage;
}

// Parsed command line: flags that take a value, boolean switches, and positional arguments.
struct Args {
  std::vector<std::string> positional;
  std::vector<std::pair<std::string, std::string>> options;  // --name value
  std::vector<std::string> switches;                         // --name
  std::string error;                                         // non-empty when parsing failed

  bool has(std::string_view name) const {
    for (const auto& s : switches) if (s == name) return true;
    return false;
  }
  std::optional<std::string> get(std::string_view name) const {
    for (const auto& [k, v] : options) if (k == name) return v;
    return std::nullopt;
  }
};

// valueOptions lists the options that consume the next argument (e.g. "-o", "--models");
// knownSwitches the ones that do not. Anything else starting with '-' is an error.
inline Args parseArgs(int argc, char** argv, std::initializer_list<std::string_view> valueOptions,
                      std::initializer_list<std::string_view> knownSwitches) {
  Args args;
  for (int i = 1; i < argc; ++i) {
    std::string_view a = argv[i];
    bool isOption = a.size() > 1 && a[0] == '-' && !(a.size() > 1 && (std::isdigit(static_cast<unsigned char>(a[1])) || a[1] == '.'));
    if (!isOption) { args.positional.emplace_back(a); continue; }
    bool matched = false;
    for (auto v : valueOptions) {
      if (a == v) {
        if (i + 1 >= argc) { args.error = "option " + std::string(a) + " needs a value"; return args; }
        args.options.emplace_back(std::string(a), argv[++i]);
        matched = true;
        break;
      }
    }
    if (matched) continue;
    for (auto s : knownSwitches) {
      if (a == s) { args.switches.emplace_back(a); matched = true; break; }
    }
    if (!matched) { args.error = "unknown option " + std::string(a); return args; }
  }
  return args;
}

// --generator ae|direct into `mode` (unchanged when absent); false on any other value.
template <class Mode>
bool parseGeneratorOption(const Args& args, Mode& mode) {
  const auto g = args.get("--generator");
  if (!g) return true;
  if (*g == "direct") mode = Mode::kDirect;
  else if (*g == "ae") mode = Mode::kAutoencoder;
  else return false;
  return true;
}

// An on|off option such as --effort (absent: leave `value` as it is). Returns false on any other value.
inline bool parseOnOffOption(const Args& args, std::string_view name, bool& value) {
  const auto e = args.get(name);
  if (!e) return true;
  if (*e == "on") value = true;
  else if (*e == "off") value = false;
  else return false;
  return true;
}

// A whole decimal number in [-1e6, 1e6] and nothing else; false otherwise.
inline bool parseInt(const std::string& s, int& v) {
  char* end = nullptr;
  const long x = std::strtol(s.c_str(), &end, 10);
  if (end == s.c_str() || *end != '\0' || x < -1000000 || x > 1000000) return false;
  v = static_cast<int>(x);
  return true;
}

// "P,A,D": exactly three comma-separated numbers (range checks are the caller's).
inline bool parsePadList(const std::string& text, Pad& pad) {
  std::stringstream ss(text);
  std::string part;
  float v[3];
  int n = 0;
  while (std::getline(ss, part, ',')) {
    if (n == 3) return false;
    char* end = nullptr;
    v[n] = std::strtof(part.c_str(), &end);
    if (end == part.c_str() || *end != '\0') return false;
    ++n;
  }
  if (n != 3) return false;
  pad = {v[0], v[1], v[2]};
  return true;
}

// The shared data directory: --data, else $EEMC_DATA, else ../shared/data/bandai beside the source tree.
inline std::string dataDirectory(const Args& args) {
  if (auto d = args.get("--data")) return *d;
  if (const char* env = std::getenv("EEMC_DATA"); env && *env) return env;
  return std::string(EEMC_SOURCE_DIR) + "/../shared/data/bandai";
}

// Every BVH under the data directory whose file name contains `part`, sorted; fails when there are none.
inline Result<std::vector<std::string>> findDataClips(const Args& args, std::string_view part) {
  const std::string data = dataDirectory(args);
  std::vector<std::string> clips;
  std::error_code ec;
  for (const auto& e : std::filesystem::recursive_directory_iterator(data, ec)) {
    const std::string name = e.path().filename().string();
    if (e.path().extension() == ".bvh" && name.find(part) != std::string::npos) clips.push_back(e.path().string());
  }
  if (ec || clips.empty()) return makeError(ErrorCode::kNotFound, data + ": no *" + std::string(part) + "*.bvh clips found");
  std::sort(clips.begin(), clips.end());
  return clips;
}

// Every neutral walk (*_walk_normal_*.bvh) in the data directory.
inline Result<std::vector<std::string>> findNeutralWalks(const Args& args) { return findDataClips(args, "_walk_normal_"); }

// --emotion NAME (a SPEC §3 preset, any case) or --pad P,A,D, as edit and physics take them. On a
// malformed request `exitCode` holds the status to return (the message is already printed).
struct TargetRequest {
  std::optional<Pad> pad;  // none when neither option is given
  std::string name;        // the preset's name, for --emotion
  std::optional<int> exitCode;
};
inline TargetRequest parseTargetRequest(const Args& args, const std::string& command) {
  TargetRequest r;
  const auto emotion = args.get("--emotion"), padText = args.get("--pad");
  if (emotion && padText) {
    r.exitCode = usageError(command + " takes one of --emotion NAME or --pad P,A,D, not both");
  } else if (emotion) {
    if (auto preset = findEmotionPreset(*emotion)) r.pad = preset->pad, r.name = std::string(preset->name);
    else r.exitCode = fail(preset.error());
  } else if (padText) {
    Pad p;
    if (!parsePadList(*padText, p)) r.exitCode = usageError("--pad needs three comma-separated numbers, e.g. --pad -0.6,-0.4,-0.3");
    else if (!isValidPad(p)) r.exitCode = fail(makeError(ErrorCode::kInvalidArgument, "--pad: every axis must be a finite number in [-1, 1]"));
    else r.pad = p;
  }
  return r;
}

// The model bundle manifest: --models (a directory or a manifest file), else $EEMC_MODELS, else the
// bundle shipped in this source tree.
inline std::string modelBundlePath(const std::optional<std::string>& given) {
  std::string p;
  if (given) p = *given;
  else if (const char* env = std::getenv("EEMC_MODELS"); env && *env) p = env;
  else p = std::string(EEMC_SOURCE_DIR) + "/models";
  if (std::filesystem::is_directory(p)) p += "/eemc-models.json";
  return p;
}

// A path as generated documents print it: relative to this source tree when it lies inside it (so a
// regenerated page does not carry the machine's directory layout), otherwise as given.
inline std::string pathForDocs(const std::filesystem::path& p) {
  std::error_code ec;
  const std::filesystem::path source = std::filesystem::weakly_canonical(EEMC_SOURCE_DIR, ec);
  const std::filesystem::path full = ec ? p : std::filesystem::weakly_canonical(p, ec);
  if (!ec) {
    const std::filesystem::path relative = full.lexically_relative(source);
    if (!relative.empty() && *relative.begin() != "..") return relative.generic_string();
  }
  return p.string();
}

// The bundle named by --models (see modelBundlePath), loaded once and shareable between controllers.
inline Result<std::shared_ptr<const ModelBundle>> loadSharedModels(const Args& args) {
  auto bundle = ModelBundle::load(modelBundlePath(args.get("--models")));
  if (!bundle) return bundle.error();
  return std::make_shared<const ModelBundle>(std::move(bundle).value());
}

}  // namespace eemc::cli
