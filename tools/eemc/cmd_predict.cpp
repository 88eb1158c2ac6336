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

// The model to evaluate: an XGBoost forest or an eemc MLP, as the file's JSON says.
struct Predictor {
  bool isForest = false;
  GradientBoostedForest forest;
  Mlp mlp;
  std::size_t inputs = 0, outputs = 1;
};

Result<Predictor> loadPredictor(const std::string& modelPath) {
  auto modelText = detail::readTextFile(modelPath);
  if (!modelText) return modelText.error();
  auto peek = detail::parseJson(*modelText, modelPath, detail::JsonNumbers::kFloat64);
  if (!peek) return peek.error();
  Predictor p;
  p.isForest = peek->is_object() && peek->contains("learner");
  const bool isMlp = peek->is_object() && peek->contains("format") && (*peek)["format"] == "eemc-mlp";
  if (!p.isForest && !isMlp) {
    return makeError(ErrorCode::kUnsupported,
                     modelPath + ": neither an XGBoost JSON model (no \"learner\") nor an eemc MLP (\"format\": \"eemc-mlp\")");
  }
  if (p.isForest) {
    auto f = eemc::parseGradientBoostedForest(*modelText, modelPath);
    if (!f) return f.error();
    p.forest = std::move(f).value();
    p.inputs = p.forest.featureCount();
  } else {
    auto m = eemc::parseMlp(*modelText, modelPath);
    if (!m) return m.error();
    p.mlp = std::move(m).value();
    p.inputs = p.mlp.inputSize();
    p.outputs = p.mlp.outputSize();
  }
  return p;
}

// One CSV line read into the first fields of `row`: how many fields it has and the first that is not
// a number (1-based; 0: none).
struct CsvLine {
  std::size_t count = 0;
  std::size_t badField = 0;
  std::string_view badText;
};

CsvLine readCsvLine(std::string_view line, std::vector<double>& row) {
  CsvLine r;
  std::string_view rest = line;
  for (;;) {
    const std::size_t comma = rest.find(',');
    std::string_view field = rest.substr(0, comma);
    double v = 0;
    if (!parseField(field, v) && r.badField == 0) {
      r.badField = r.count + 1;
      r.badText = trim(field);
    }
    if (r.count < row.size()) row[r.count] = v;
    ++r.count;
    if (comma == std::string_view::npos) break;
    rest = rest.substr(comma + 1);
  }
  return r;
}

// The predictor with its buffers: each row's outputs appended to one text, a line per row.
class RowPredictor {
 public:
  RowPredictor(const Predictor& p, const std::string& inputPath)
      : p_(p), inputPath_(inputPath), row_(p.inputs), y_(p.outputs), rowF_(p.inputs), ws_(p.mlp.makeWorkspace()) {}

  // One line of the CSV (lineNo counts from 1; a first line that is not numeric is a header).
  Status add(std::string_view line, std::size_t lineNo) {
    const CsvLine fields = readCsvLine(line, row_);
    if (fields.badField != 0) {
      if (lineNo == 1) return {};  // a header
      return makeError(ErrorCode::kParseError, inputPath_ + ":" + std::to_string(lineNo) + ": field " + std::to_string(fields.badField) + ": '" +
                                                   std::string(fields.badText.substr(0, 40)) + "' is not a number");
    }
    if (fields.count != p_.inputs) {
      return makeError(ErrorCode::kParseError, inputPath_ + ":" + std::to_string(lineNo) + ": expected " + std::to_string(p_.inputs) +
                                                   " values, got " + std::to_string(fields.count));
    }
    if (p_.isForest) {
      for (std::size_t i = 0; i < p_.inputs; ++i) rowF_[i] = static_cast<float>(row_[i]);
      out_ += formatValue(p_.forest.predict(rowF_));
    } else {
      for (std::size_t i = 0; i < p_.inputs; ++i) {
        if (std::isnan(row_[i])) {
          return makeError(ErrorCode::kInvalidArgument,
                           inputPath_ + ":" + std::to_string(lineNo) + ": field " + std::to_string(i + 1) + " is missing; an MLP needs every input");
        }
      }
      if (Status s = p_.mlp.predict(row_, y_, ws_); !s) return s;
      for (std::size_t k = 0; k < p_.outputs; ++k) {
        if (k) out_ += ',';
        out_ += formatValue(y_[k]);
      }
    }
    out_ += '\n';
    return {};
  }

  const std::string& text() const { return out_; }

 private:
  const Predictor& p_;
  const std::string& inputPath_;
  std::vector<double> row_, y_;
  std::vector<float> rowF_;
  Mlp::Workspace ws_;
  std::string out_;
};

}  // namespace

static int runPredict(int argc, char** argv) {
  Args args = parseArgs(argc, argv, kPredictCommand);
  if (!args.error.empty()) return usageError(args.error);
  if (!args.positional.empty()) return usageError("predict takes no positional arguments (use --model and --input)");
  auto modelPath = args.get("--model");
  auto inputPath = args.get("--input");
  auto predictor = loadPredictor(*modelPath);
  if (!predictor) return fail(predictor.error());

  auto csv = detail::readTextFile(*inputPath);
  if (!csv) return fail(csv.error());
  RowPredictor rows(*predictor, *inputPath);
  std::string_view text = *csv;
  std::size_t lineNo = 0;
  while (!text.empty()) {
    const std::size_t nl = text.find('\n');
    std::string_view line = text.substr(0, nl);
    text = nl == std::string_view::npos ? std::string_view() : text.substr(nl + 1);
    ++lineNo;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (Status st = rows.add(line, lineNo); !st) return fail(st.error());
  }
  std::fwrite(rows.text().data(), 1, rows.text().size(), stdout);
  return std::fflush(stdout) == 0 ? 0 : fail(makeError(ErrorCode::kIoError, "stdout: write failed"));
}

extern const Command kPredictCommand{"predict", "",    "evaluate an XGBoost JSON forest or an eemc MLP, one line per CSV row",
                                     kOptions,  false, runPredict};

}  // namespace eemc::cli
