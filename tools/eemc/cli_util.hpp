#pragma once
// Small helpers shared by the subcommands: argument scanning and one-line errors.
#include <cerrno>
#include <cctype>
#include <cmath>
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

#include <eemc/bvh.hpp>
#include <eemc/emotion_labels.hpp>
#include <eemc/model_bundle.hpp>
#include <eemc/pad.hpp>
#include <eemc/result.hpp>

#include "eemc_data_dir.hpp"

namespace eemc::cli {

// Exit codes: 0 success, 1 bad input data, 2 bad usage.
inline constexpr int kExitData = 1;
inline constexpr int kExitUsage = 2;

// Messages may quote file contents and arguments: control characters are escaped before printing.
inline int fail(const Error& error) {
  std::fprintf(stderr, "eemc: error: %s\n", escapeControlCharacters(error.message).c_str());
  return kExitData;
}

inline int usageError(const std::string& message) {
  std::fprintf(stderr, "eemc: usage error: %s (see 'eemc --help')\n", escapeControlCharacters(message).c_str());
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

// Accepted by every command that reads BVH files (see parseBvhReadOptions).
inline constexpr std::string_view kBvhReadOptionNames[] = {"--units", "--max-bvh-mb"};
enum class ReadsBvh { kNo, kYes };

// valueOptions lists the options that consume the next argument (e.g. "-o", "--models");
// knownSwitches the ones that do not; a command that reads BVH also takes kBvhReadOptionNames.
// Anything else starting with '-' is an error.
inline Args parseArgs(int argc, char** argv, std::initializer_list<std::string_view> valueOptions,
                      std::initializer_list<std::string_view> knownSwitches, ReadsBvh readsBvh = ReadsBvh::kNo) {
  Args args;
  for (int i = 1; i < argc; ++i) {
    std::string_view a = argv[i];
    bool isOption = a.size() > 1 && a[0] == '-' && !(a.size() > 1 && (std::isdigit(static_cast<unsigned char>(a[1])) || a[1] == '.'));
    if (!isOption) { args.positional.emplace_back(a); continue; }
    bool matched = false;
    const bool bvhOption = readsBvh == ReadsBvh::kYes && std::find(std::begin(kBvhReadOptionNames), std::end(kBvhReadOptionNames), a) != std::end(kBvhReadOptionNames);
    const bool takesValue = bvhOption || std::find(valueOptions.begin(), valueOptions.end(), a) != valueOptions.end();
    if (takesValue) {
      if (i + 1 >= argc) { args.error = "option " + std::string(a) + " needs a value"; return args; }
      args.options.emplace_back(std::string(a), argv[++i]);
      matched = true;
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
  errno = 0;
  const long x = std::strtol(s.c_str(), &end, 10);
  if (end == s.c_str() || *end != '\0' || errno == ERANGE || x < -1000000 || x > 1000000) return false;
  v = static_cast<int>(x);
  return true;
}

// A finite decimal number and nothing else (no trailing characters, no inf or nan); false otherwise.
inline bool parseNumber(const std::string& s, double& v) {
  char* end = nullptr;
  const double x = std::strtod(s.c_str(), &end);
  if (s.empty() || end == s.c_str() || *end != '\0' || !std::isfinite(x) || std::isspace(static_cast<unsigned char>(s[0]))) return false;
  v = x;
  return true;
}

// Option `name` as a number in [lo, hi] into `value` (unchanged when absent); a usage message, or empty.
inline std::string parseNumberOption(const Args& args, std::string_view name, double lo, double hi, double& value) {
  const auto text = args.get(name);
  if (!text) return {};
  double v = 0.0;
  if (!parseNumber(*text, v) || !(v >= lo && v <= hi)) {
    std::ostringstream m;
    m << name << " must be a number in [" << lo << ", " << hi << "], got '" << *text << "'";
    return m.str();
  }
  value = v;
  return {};
}
inline std::string parseIntOption(const Args& args, std::string_view name, int lo, int hi, int& value) {
  const auto text = args.get(name);
  if (!text) return {};
  int v = 0;
  if (!parseInt(*text, v) || v < lo || v > hi)
    return std::string(name) + " must be a whole number in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got '" + *text + "'";
  value = v;
  return {};
}

// --units m|cm|mm|in|ft|METRES_PER_UNIT and --max-bvh-mb N into `options`; the problem, or empty.
inline std::string parseBvhReadOptions(const Args& args, BvhReadOptions& options) {
  if (auto u = args.get("--units")) {
    options.metresPerFileUnit = parseLengthUnit(*u);
    if (!options.metresPerFileUnit) return "--units must be m, cm, mm, in, ft or a positive number of metres per file unit";
  }
  int mb = static_cast<int>(options.maxBytes >> 20);
  if (auto e = parseIntOption(args, "--max-bvh-mb", 1, 65536, mb); !e.empty()) return e;
  options.maxBytes = static_cast<std::size_t>(mb) << 20;
  return {};
}

// "P,A,D": exactly three comma-separated numbers (range checks are the caller's).
inline bool parsePadList(const std::string& text, Pad& pad) {
  double v[3];
  std::size_t start = 0;
  for (int n = 0; n < 3; ++n) {
    const std::size_t comma = text.find(',', start);
    if ((n < 2) != (comma != std::string::npos)) return false;  // two commas, none trailing
    if (!parseNumber(text.substr(start, comma == std::string::npos ? std::string::npos : comma - start), v[n])) return false;
    start = comma + 1;
  }
  pad = {static_cast<float>(v[0]), static_cast<float>(v[1]), static_cast<float>(v[2])};
  return true;
}

// The shared data directory: --data, else as every program of ours finds it (eemc_data_dir.hpp).
inline std::string dataDirectory(const Args& args) {
  if (auto d = args.get("--data")) return *d;
  return tools::sharedDataDirectory();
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

// --emotion NAME (a preset of docs/method.md, Emotion labels, any case) or --pad P,A,D, as edit and physics take them. On a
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
