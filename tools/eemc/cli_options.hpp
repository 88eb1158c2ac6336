#pragma once
// The CLI's options, each declared once. A command lists its declarations; the parser, the range
// checks, the synopsis in `eemc --help` and the option list in `eemc <command> --help` all read them.
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <span>
#include <sstream>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace eemc::cli {

enum class OptionKind {
  kSwitch,   // no value
  kText,     // any value; the command checks it
  kNumber,   // a finite decimal number in [lo, hi]
  kInteger,  // a whole number in [lo, hi]
  kChoice,   // one of `choices` ("a|b|c")
};

struct Option {
  std::string_view name;   // "--intensity"
  std::string_view value;  // the synopsis' name for its value ("X"); a choice shows its choices
  std::string_view help;   // one line for `eemc <command> --help`
  OptionKind kind = OptionKind::kText;
  double lo = 0.0, hi = 0.0;      // kNumber, kInteger
  std::string_view choices = {};  // kChoice
  std::string_view alias = {};    // another spelling ("-o" for "--output")
  int group = 0;                  // options sharing a nonzero group are alternatives: at most one
  bool required = false;          // for a group: one of them
};

using CommandFn = int (*)(int argc, char** argv);  // argv[0] is the subcommand name

struct Command {
  std::string_view name;
  std::string_view positional;  // the synopsis' positional arguments ("IN.bvh")
  std::string_view summary;
  std::span<const Option> options;
  bool readsBvh;  // also takes kBvhReadOptions
  CommandFn run;
};

// The same declaration, required (for a group: one of its members).
constexpr Option required(Option o) {
  o.required = true;
  return o;
}

// Declarations several commands share.
inline constexpr Option kOutBvhOption{"-o", "OUT.bvh", "the BVH file to write", OptionKind::kText, 0, 0, {}, {}, 0, true};
inline constexpr Option kModelsOption{"--models", "DIR", "model bundle: a directory or its manifest (default: $EEMC_MODELS, else models/)"};
inline constexpr Option kDataOption{"--data", "DIR", "the shared data directory (default: $EEMC_DATA, else the configured EEMC_DATA_DIR)"};
inline constexpr Option kJsonOption{"--json", "", "print JSON instead of text", OptionKind::kSwitch};
inline constexpr Option kEmotionOption{
    "--emotion", "NAME", "target: an emotion preset (Sad, Happy, Afraid, Angry, Tired, Confident, ...)", OptionKind::kText, 0, 0, {}, {}, 1};
inline constexpr Option kPadOption{"--pad", "P,A,D", "target: pleasure, arousal, dominance, each in [-1, 1]", OptionKind::kText, 0, 0, {}, {}, 1};
inline constexpr Option kGeneratorOption{
    "--generator", "", "target features from the direct forests or the autoencoder's decoder", OptionKind::kChoice, 0, 0, "ae|direct"};
inline constexpr Option kEffortOption{
    "--effort", "", "also scale the arms', neck's and pelvis' oscillation (the effort extension)", OptionKind::kChoice, 0, 0, "on|off"};
inline constexpr Option kExpressionOption{
    "--expression", "", "the expression layer learned from the actors (off: the paper's rules only)", OptionKind::kChoice, 0, 0, "on|off"};
inline constexpr Option kTempoOption{
    "--tempo", "", "apply the edit's suggested tempo (step length with planted feet, then retiming)", OptionKind::kChoice, 0, 0, "on|off"};
inline constexpr Option kSecondsOption{"--seconds", "S", "length to generate or simulate, seconds", OptionKind::kNumber, 0.05, 3600.0};

// Accepted by every command that reads BVH files.
inline constexpr Option kBvhReadOptions[] = {
    {"--units", "m|cm|mm|in|ft|cmu|X", "file units (cmu: CMU's 1/0.45 inch; X metres per unit); default: detected from the leg length"},
    {"--max-bvh-mb", "N", "refuse BVH files larger than N MiB (default 256)", OptionKind::kInteger, 1, 65536},
};

// Parsed command line: the options given (by their declared name), switches, positional arguments.
struct Args {
  std::vector<std::string> positional;
  std::vector<std::pair<std::string, std::string>> options;  // --name value
  std::vector<std::string> switches;                         // --name
  std::string error;                                         // non-empty when parsing failed

  bool has(std::string_view name) const {
    for (const auto& s : switches)
      if (s == name) return true;
    return false;
  }
  std::optional<std::string> get(std::string_view name) const {
    for (const auto& [k, v] : options)
      if (k == name) return v;
    return std::nullopt;
  }
  // Values already checked against their declarations: these only convert (`v` unchanged when absent).
  void number(std::string_view name, double& v) const {
    if (auto t = get(name)) v = std::strtod(t->c_str(), nullptr);
  }
  void integer(std::string_view name, int& v) const {
    if (auto t = get(name)) v = static_cast<int>(std::strtol(t->c_str(), nullptr, 10));
  }
  void onOff(std::string_view name, bool& v) const {
    if (auto t = get(name)) v = *t == "on";
  }
};

// A whole decimal number in [-1e6, 1e6] and nothing else; false otherwise.
inline bool parseInt(const std::string& s, int& v) {
  char* end = nullptr;
  errno = 0;
  const long x = std::strtol(s.c_str(), &end, 10);
  if (s.empty() || std::isspace(static_cast<unsigned char>(s[0])) || end == s.c_str() || *end != '\0' || errno == ERANGE || x < -1000000 ||
      x > 1000000)
    return false;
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

namespace options_detail {

inline std::string formatNumber(double x) {
  std::ostringstream m;
  m << x;
  return m.str();
}

// "--name VALUE", as the synopsis and messages show it.
inline std::string spelled(const Option& o) {
  std::string s;
  if (!o.alias.empty()) s.append(o.alias).append("|");
  s.append(o.name);
  if (o.kind != OptionKind::kSwitch) s.append(" ").append(o.kind == OptionKind::kChoice ? o.choices : o.value);
  return s;
}

inline bool isChoice(std::string_view choices, std::string_view v) {
  while (!choices.empty()) {
    const std::size_t bar = choices.find('|');
    if (choices.substr(0, bar) == v) return true;
    if (bar == std::string_view::npos) break;
    choices.remove_prefix(bar + 1);
  }
  return false;
}

// The problem with a value for `o`, or empty.
inline std::string checkValue(const Option& o, const std::string& v) {
  switch (o.kind) {
    case OptionKind::kNumber: {
      double x = 0.0;
      if (parseNumber(v, x) && x >= o.lo && x <= o.hi) return {};
      return std::string(o.name) + " must be a number in [" + formatNumber(o.lo) + ", " + formatNumber(o.hi) + "], got '" + v + "'";
    }
    case OptionKind::kInteger: {
      int x = 0;
      if (parseInt(v, x) && x >= o.lo && x <= o.hi) return {};
      return std::string(o.name) + " must be a whole number in [" + formatNumber(o.lo) + ", " + formatNumber(o.hi) + "], got '" + v + "'";
    }
    case OptionKind::kChoice: {
      if (isChoice(o.choices, v)) return {};
      std::string alternatives(o.choices);
      for (auto& c : alternatives)
        if (c == '|') c = ',';
      return std::string(o.name) + " must be one of " + alternatives + ", got '" + v + "'";
    }
    default:
      return {};
  }
}

template <class Fn>
void forEachOption(const Command& c, Fn&& fn) {
  for (const Option& o : c.options) fn(o);
  if (c.readsBvh)
    for (const Option& o : kBvhReadOptions) fn(o);
}

inline const Option* find(const Command& c, std::string_view spelling) {
  const Option* found = nullptr;
  forEachOption(c, [&](const Option& o) {
    if (!found && (o.name == spelling || (!o.alias.empty() && o.alias == spelling))) found = &o;
  });
  return found;
}

// A group's members, "a or b" / "(a | b)".
inline std::string groupText(const Command& c, int group, std::string_view separator) {
  std::string s;
  for (const Option& o : c.options) {
    if (o.group != group) continue;
    if (!s.empty()) s.append(separator);
    s.append(spelled(o));
  }
  return s;
}

}  // namespace options_detail

// Reads argv against the command's declarations: an undeclared or repeated option or a missing value
// fails first (left to right), then each value's range or choice, then the required options.
inline Args parseArgs(int argc, char** argv, const Command& c) {
  using namespace options_detail;
  Args args;
  std::vector<std::pair<const Option*, std::string>> given;
  for (int i = 1; i < argc; ++i) {
    const std::string_view a = argv[i];
    const bool isOption = a.size() > 1 && a[0] == '-' && !(std::isdigit(static_cast<unsigned char>(a[1])) || a[1] == '.');
    if (!isOption) {
      args.positional.emplace_back(a);
      continue;
    }
    const Option* o = find(c, a);
    if (!o) {
      args.error = "unknown option " + std::string(a);
      return args;
    }
    // Twice is a mistake whichever one was meant (`-o a -o b` would write only one of them).
    for (const auto& g : given)
      if (g.first == o) {
        args.error = "option " + spelled(*o) + " given twice";
        return args;
      }
    if (o->kind == OptionKind::kSwitch) {
      args.switches.emplace_back(o->name);
      given.emplace_back(o, "");
      continue;
    }
    if (i + 1 >= argc) {
      args.error = "option " + std::string(a) + " needs a value";
      return args;
    }
    args.options.emplace_back(std::string(o->name), argv[++i]);
    given.emplace_back(o, argv[i]);
  }
  for (const auto& [o, v] : given)
    if (auto e = checkValue(*o, v); !e.empty()) {
      args.error = e;
      return args;
    }
  auto isGiven = [&](const Option& o) {
    for (const auto& g : given)
      if (g.first == &o) return true;
    return false;
  };
  for (const Option& o : c.options) {
    if (o.group != 0) {
      int count = 0;
      for (const Option& other : c.options) count += other.group == o.group && isGiven(other);
      if (count > 1) {
        args.error = std::string(c.name) + " takes one of " + groupText(c, o.group, " or ") + ", not both";
        return args;
      }
      if (count == 0 && o.required) {
        args.error = std::string(c.name) + " needs one of " + groupText(c, o.group, " or ");
        return args;
      }
    } else if (o.required && !isGiven(o)) {
      args.error = std::string(c.name) + " needs " + spelled(o);
      return args;
    }
  }
  return args;
}

// "IN.bvh (--emotion NAME | --pad P,A,D) -o OUT.bvh [--intensity X] ...": the command's synopsis.
inline std::string synopsis(const Command& c) {
  using namespace options_detail;
  std::string s(c.positional);
  std::vector<int> groupsShown;
  auto add = [&](const std::string& part, bool required) {  // an optional part in [ ], a required group in ( )
    if (!s.empty()) s.append(" ");
    const bool group = part.find(" | ") != std::string::npos;
    if (!required)
      s.append("[").append(part).append("]");
    else if (group)
      s.append("(").append(part).append(")");
    else
      s.append(part);
  };
  for (const Option& o : c.options) {
    if (o.group != 0) {
      bool shown = false;
      for (int g : groupsShown) shown |= g == o.group;
      if (shown) continue;
      groupsShown.push_back(o.group);
      add(groupText(c, o.group, " | "), o.required);
    } else {
      add(spelled(o), o.required);
    }
  }
  return s;
}

// One line per option: its spelling, its help, and its range where it has one.
inline std::string optionList(std::span<const Option> options) {
  using namespace options_detail;
  std::string s;
  for (const Option& o : options) {
    std::string line = "  " + spelled(o);
    line.resize(std::max<std::size_t>(line.size() + 2, 30), ' ');
    line += o.help;
    if (o.kind == OptionKind::kNumber || o.kind == OptionKind::kInteger) line += " (in [" + formatNumber(o.lo) + ", " + formatNumber(o.hi) + "])";
    s += line + "\n";
  }
  return s;
}

}  // namespace eemc::cli
