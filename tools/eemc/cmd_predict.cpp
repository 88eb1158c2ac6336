// eemc predict: evaluate an XGBoost JSON forest or an eemc MLP on CSV rows.
// X.csv: one sample per row, comma-separated; a first line that is not numeric is a header and skipped;
// empty fields and "nan" are missing values (a forest follows default_left; an MLP refuses them).
// Output: one line per row, outputs comma-separated, 9 significant digits.
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include <eemc/io/gradient_boosted_forest_json.hpp>
#include <eemc/io/impl/json_reader.hpp>
#include <eemc/io/mlp_json.hpp>
#include <eemc/models/gradient_boosted_forest.hpp>
#include <eemc/models/mlp.hpp>

#include "cli_util.hpp"
#include "commands.hpp"

namespace eemc::cli {

namespace {
constexpr Option kOptions[] = {{"--model", "M.json", "an XGBoost JSON forest or an eemc MLP", OptionKind::kText, 0, 0, {}, {}, 0, true},
                               {"--input", "X.csv", "rows of features, comma-separated", OptionKind::kText, 0, 0, {}, {}, 0, true}};
}  // namespace
namespace {

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

bool isNanWord(std::string_view s) { return s.size() == 3 && (s[0] | 0x20) == 'n' && (s[1] | 0x20) == 'a' && (s[2] | 0x20) == 'n'; }

// One field: empty or nan -> NaN; otherwise a complete number (inf is taken too).
bool parseField(std::string_view f, double& out) {
  f = trim(f);
  if (f.empty() || isNanWord(f)) {
    out = std::numeric_limits<double>::quiet_NaN();
    return true;
  }
  if (f.front() == '+') f.remove_prefix(1);
  return detail::parseWholeNumber(f, out);
}

std::string formatValue(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

}  // namespace

static int runPredict(int argc, char** argv) {
  Args args = parseArgs(argc, argv, kPredictCommand);
  if (!args.error.empty()) return usageError(args.error);
  if (!args.positional.empty()) return usageError("predict takes no positional arguments (use --model and --input)");
  auto modelPath = args.get("--model");
  auto inputPath = args.get("--input");

  auto modelText = detail::readTextFile(*modelPath);
  if (!modelText) return fail(modelText.error());
  auto peek = detail::parseJson(*modelText, *modelPath, detail::JsonNumbers::kFloat64);
  if (!peek) return fail(peek.error());
  const bool isForest = peek->is_object() && peek->contains("learner");
  const bool isMlp = peek->is_object() && peek->contains("format") && (*peek)["format"] == "eemc-mlp";
  if (!isForest && !isMlp) {
    return fail(makeError(ErrorCode::kUnsupported,
                          *modelPath + ": neither an XGBoost JSON model (no \"learner\") nor an eemc MLP (\"format\": \"eemc-mlp\")"));
  }
  GradientBoostedForest forest;
  Mlp mlp;
  std::size_t inputs = 0, outputs = 1;
  if (isForest) {
    auto f = eemc::parseGradientBoostedForest(*modelText, *modelPath);
    if (!f) return fail(f.error());
    forest = std::move(f).value();
    inputs = forest.featureCount();
  } else {
    auto m = eemc::parseMlp(*modelText, *modelPath);
    if (!m) return fail(m.error());
    mlp = std::move(m).value();
    inputs = mlp.inputSize();
    outputs = mlp.outputSize();
  }

  auto csv = detail::readTextFile(*inputPath);
  if (!csv) return fail(csv.error());
  std::vector<double> row(inputs), y(outputs);
  std::vector<float> rowF(inputs);
  auto ws = mlp.makeWorkspace();
  std::string out;
  std::string_view text = *csv;
  std::size_t lineNo = 0;
  while (!text.empty()) {
    const std::size_t nl = text.find('\n');
    std::string_view line = text.substr(0, nl);
    text = nl == std::string_view::npos ? std::string_view() : text.substr(nl + 1);
    ++lineNo;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    std::size_t count = 0;
    std::size_t badField = 0;
    std::string_view badText;
    std::string_view rest = line;
    for (;;) {
      const std::size_t comma = rest.find(',');
      std::string_view field = rest.substr(0, comma);
      double v = 0;
      if (!parseField(field, v) && badField == 0) {
        badField = count + 1;
        badText = trim(field);
      }
      if (count < inputs) row[count] = v;
      ++count;
      if (comma == std::string_view::npos) break;
      rest = rest.substr(comma + 1);
    }
    if (badField != 0) {
      if (lineNo == 1) continue;  // a header
      return fail(makeError(ErrorCode::kParseError, *inputPath + ":" + std::to_string(lineNo) + ": field " + std::to_string(badField) + ": '" +
                                                        std::string(badText.substr(0, 40)) + "' is not a number"));
    }
    if (count != inputs) {
      return fail(makeError(ErrorCode::kParseError, *inputPath + ":" + std::to_string(lineNo) + ": expected " + std::to_string(inputs) +
                                                        " values, got " + std::to_string(count)));
    }
    if (isForest) {
      for (std::size_t i = 0; i < inputs; ++i) rowF[i] = static_cast<float>(row[i]);
      out += formatValue(forest.predict(rowF));
    } else {
      for (std::size_t i = 0; i < inputs; ++i) {
        if (std::isnan(row[i])) {
          return fail(makeError(ErrorCode::kInvalidArgument, *inputPath + ":" + std::to_string(lineNo) + ": field " + std::to_string(i + 1) +
                                                                 " is missing; an MLP needs every input"));
        }
      }
      if (Status s = mlp.predict(row, y, ws); !s) return fail(s.error());
      for (std::size_t k = 0; k < outputs; ++k) {
        if (k) out += ',';
        out += formatValue(y[k]);
      }
    }
    out += '\n';
  }
  std::fwrite(out.data(), 1, out.size(), stdout);
  return std::fflush(stdout) == 0 ? 0 : fail(makeError(ErrorCode::kIoError, "stdout: write failed"));
}

extern const Command kPredictCommand{"predict", "",    "evaluate an XGBoost JSON forest or an eemc MLP, one line per CSV row",
                                     kOptions,  false, runPredict};

}  // namespace eemc::cli
