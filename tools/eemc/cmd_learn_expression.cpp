// eemc learn-expression (arguments: kCommands in commands.hpp): learns the expression layer from
// the labelled walks of the shared data and writes it (format eemc-expression), with a fit report.
#include <cstdio>
#include <sstream>

#include <eemc/io/expression_layer_json.hpp>
#include <eemc/offline/expression_learning.hpp>

#include "cli_output.hpp"
#include "cli_util.hpp"
#include "commands.hpp"
#include "expression_data.hpp"

namespace eemc::cli {

namespace {
constexpr Option kOptions[] = {kDataOption,
                               {"-o", "OUT.json", "the layer file to write", OptionKind::kText, 0, 0, {}, {}, 0, true},
                               {"--report", "OUT.md", "write the fit report there (default: standard output)"}};
}  // namespace

namespace {

std::string fitReport(const ExpressionFitReport& rep, const std::vector<std::string>& notes, std::size_t walks) {
  std::ostringstream md;
  char buf[512];
  md << "Learned from " << walks
     << " labelled walks (`eemc learn-expression`): per label, the change of each body segment's\n"
        "direction against the same dataset's neutral walks, as a mean plus two harmonics of the gait phase. *Swing*: the\n"
        "mean change in degrees; *fit*: the RMS difference over 20 phase bins between the bins' own change and the\n"
        "fitted function, in degrees. Pelvis and stance changes in % of the leg length L; tempo as ratios to neutral.\n\n"
        "| label | clips | lower trunk | upper trunk | head | upper arms (L/R) | forearms (L/R) | pelvis | stance | cadence | speed | step |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& r : rep.rows) {
    auto seg = [&](ExpressionSegment s) { return static_cast<std::size_t>(s); };
    auto cell = [&](ExpressionSegment s) {
      std::snprintf(buf, sizeof buf, "%.1f (fit %.1f)", r.meanSwingDegrees[seg(s)], r.residualDegrees[seg(s)]);
      return std::string(buf);
    };
    std::snprintf(buf, sizeof buf, "%.1f / %.1f (fit %.1f / %.1f)", r.meanSwingDegrees[seg(ExpressionSegment::kLeftUpperArm)],
                  r.meanSwingDegrees[seg(ExpressionSegment::kRightUpperArm)], r.residualDegrees[seg(ExpressionSegment::kLeftUpperArm)],
                  r.residualDegrees[seg(ExpressionSegment::kRightUpperArm)]);
    const std::string arms = buf;
    std::snprintf(buf, sizeof buf, "%.1f / %.1f (fit %.1f / %.1f)", r.meanSwingDegrees[seg(ExpressionSegment::kLeftForearm)],
                  r.meanSwingDegrees[seg(ExpressionSegment::kRightForearm)], r.residualDegrees[seg(ExpressionSegment::kLeftForearm)],
                  r.residualDegrees[seg(ExpressionSegment::kRightForearm)]);
    const std::string fore = buf;
    md << "| " << kEmotionLabels[r.label].key << " | " << r.clips << " | " << cell(ExpressionSegment::kLowerTrunk) << " | "
       << cell(ExpressionSegment::kUpperTrunk) << " | " << cell(ExpressionSegment::kHead) << " | " << arms << " | " << fore << " |";
    std::snprintf(buf, sizeof buf, " %+.1f %% | %+.1f %% | %.2f | %.2f | %.2f |\n", 100.0 * r.pelvisHeight, 100.0 * r.stanceWidth, r.cadenceRatio,
                  r.speedRatio, r.stepLengthRatio);
    md << buf;
  }
  for (const auto& n : rep.notes) md << "\n* " << n;
  for (const auto& n : notes) md << "\n* " << n;
  md << "\n";
  return md.str();
}

}  // namespace

static int runLearnExpression(int argc, char** argv) {
  Args args = parseArgs(argc, argv, kLearnExpressionCommand);
  if (!args.error.empty()) return usageError(args.error);
  if (!args.positional.empty()) return usageError("learn-expression takes no positional arguments");
  const auto out = args.get("-o");
  BvhReadOptions readOptions;
  if (auto e = parseBvhReadOptions(args, readOptions); !e.empty()) return usageError(e);
  std::vector<std::string> notes;
  auto walks = loadLabelledWalks(args, notes);
  if (!walks) return fail(walks.error());
  auto turning = loadNeutralTurningWalks(args, notes);
  if (!turning) return fail(turning.error());
  ExpressionFitReport rep;
  auto layer = learnExpressionLayer(statsOf(*walks), &rep, *turning);
  if (!layer) return fail(layer.error());
  const std::string provenance =
      "{\"data\": \"Bandai-Namco-Research-Motiondataset 1+2, labelled walks\", \"walks\": " + std::to_string(walks->size()) +
      ", \"tool\": \"eemc learn-expression\"}";
  if (auto st = writeOutputFile(*out, eemc::expressionLayerToJson(*layer, provenance)); !st) return fail(st.error());
  std::string md = fitReport(rep, notes, walks->size());
  if (const NeutralPace& p = layer->neutralPace(); p.present) {
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "\nNeutral pace (straight and %zu turning neutral walks): cadence %.1f to %.1f steps/min, speed %.3f to %.3f L/s.\n",
                  turning->size(), p.cadenceLow, p.cadenceHigh, p.speedLow, p.speedHigh);
    md += buf;
  }
  if (auto r = args.get("--report")) {
    if (auto st = writeOutputFile(*r, md); !st) return fail(st.error());
  } else {
    std::fwrite(md.data(), 1, md.size(), stdout);
  }
  return 0;
}

extern const Command kLearnExpressionCommand{"learn-expression", "",   "learn the expression layer from the labelled walks",
                                             kOptions,           true, runLearnExpression};

}  // namespace eemc::cli
