// eemc recogniser-features: the gait recogniser's training data, as CSV: one row per window of every
// labelled straight or turning walk, its cues relative to the dataset's neutral reference.
#include <cstdio>
#include <sstream>

#include "cli_output.hpp"
#include "cli_util.hpp"
#include "commands.hpp"
#include "recogniser_data.hpp"

namespace eemc::cli {

namespace {
constexpr Option kOptions[] = {kDataOption, {"-o", "OUT.csv", "the CSV to write", OptionKind::kText, 0, 0, {}, {}, 0, true}};

std::string cueColumnName(std::string_view cue) {
  std::string s(cue);
  for (char& ch : s)
    if (ch == ' ' || ch == '-') ch = '_';
  return s;
}
}  // namespace

static int runRecogniserFeatures(int argc, char** argv) {
  Args args = parseArgs(argc, argv, kRecogniserFeaturesCommand);
  if (!args.error.empty()) return usageError(args.error);
  if (!args.positional.empty()) return usageError("recogniser-features takes no positional arguments");
  auto clips = loadRecogniserClips(args);
  if (!clips) return fail(clips.error());
  auto refs = neutralReferences(*clips);
  if (!refs) return fail(refs.error());
  std::ostringstream csv;
  csv.precision(9);
  csv << "clip,dataset,content,class,split,window,first_frame,frames";
  for (const auto& cue : kExpressionCues) csv << "," << cueColumnName(cue.name);
  csv << "\n";
  for (const auto& c : *clips) {
    int k = 0;
    for (const auto& w : recogniserWindows(c.track)) {
      const ExpressionCues rel = relativeCues(summariseExpressionCues(c.track, w[0], w[1]), refs->at(c.name.dataset));
      csv << c.stem << "," << c.name.dataset << "," << c.name.content << "," << kRecogniserClasses[c.recogniserClass] << ","
          << (c.training ? "train" : "held-out") << "," << k++ << "," << w[0] << "," << (w[1] - w[0]);
      for (double v : rel) csv << "," << v;
      csv << "\n";
    }
  }
  if (auto st = writeOutputFile(*args.get("-o"), csv.str()); !st) return fail(st.error());
  std::printf("wrote %s (%zu clips)\n", args.get("-o")->c_str(), clips->size());
  return 0;
}

extern const Command kRecogniserFeaturesCommand{"recogniser-features", "", "the gait recogniser's training windows, as CSV", kOptions, true,
                                                runRecogniserFeatures};

}  // namespace eemc::cli
