// eemc labels: the emotion label table (include/eemc/models/emotion_labels.hpp), for people and for the
// trainer, which reads it here instead of keeping a copy.
#include <cmath>
#include <cstdio>
#include <string>

#include <nlohmann/json.hpp>

#include <eemc/models/emotion_labels.hpp>

#include "cli_util.hpp"
#include "commands.hpp"

namespace eemc::cli {

namespace {
constexpr Option kOptions[] = {kJsonOption};

// A float label coordinate as the table writes it (0.05f prints 0.05, not 0.05000000074505806).
double tableValue(float x) { return std::round(static_cast<double>(x) * 1e6) / 1e6; }
}  // namespace

static int runLabels(int argc, char** argv) {
  Args args = parseArgs(argc, argv, kLabelsCommand);
  if (!args.error.empty()) return usageError(args.error);
  if (!args.positional.empty()) return usageError("labels takes no positional arguments");
  if (args.has("--json")) {
    nlohmann::json labels = nlohmann::json::array();
    for (const EmotionLabel& l : kEmotionLabels) {
      nlohmann::json styles = nlohmann::json::array();
      forEachSourceStyle(l, [&](std::string_view s) { styles.push_back(std::string(s)); });
      labels.push_back({{"key", std::string(l.key)},
                        {"display", std::string(l.display)},
                        {"source_styles", styles},
                        {"pad", {tableValue(l.pad.p), tableValue(l.pad.a), tableValue(l.pad.d)}}});
    }
    std::printf("%s\n", labels.dump(1).c_str());
    return 0;
  }
  std::printf("%-12s %-10s %6s %6s %6s  %s\n", "key", "display", "P", "A", "D", "dataset styles");
  for (const EmotionLabel& l : kEmotionLabels)
    std::printf("%-12.*s %-10.*s %+6.2f %+6.2f %+6.2f  %.*s\n", static_cast<int>(l.key.size()), l.key.data(), static_cast<int>(l.display.size()),
                l.display.data(), l.pad.p, l.pad.a, l.pad.d, static_cast<int>(l.sourceStyles.size()), l.sourceStyles.data());
  return 0;
}

extern const Command kLabelsCommand{"labels", "",    "the emotion labels: key, display name, PAD, the dataset styles labelled with each",
                                    kOptions, false, runLabels};

}  // namespace eemc::cli
