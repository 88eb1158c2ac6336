#pragma once
// Helpers for the model-runtime tests: fixture paths and a tiny CSV reader (empty field = NaN).
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

namespace eemc_test {

inline std::string modelData(const std::string& rel) {
  // Appended step by step: GCC 12 warns (-Warray-bounds, a false positive) on the one-expression form.
  std::string path = EEMC_TEST_DATA_DIR;
  path += "/models/";
  path += rel;
  return path;
}

inline std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
};

// hasHeader: the first line holds names. Values parse with strtod; an empty field is NaN.
inline Csv readCsv(const std::string& path, bool hasHeader = false) {
  Csv csv;
  std::ifstream in(path);
  std::string line;
  bool first = true;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::vector<std::string> fields;
    std::string field;
    std::stringstream ss(line);
    while (std::getline(ss, field, ',')) fields.push_back(field);
    if (!line.empty() && line.back() == ',') fields.emplace_back();
    if (first && hasHeader) {
      csv.header = fields;
      first = false;
      continue;
    }
    first = false;
    std::vector<double> row;
    for (const auto& f : fields) {
      row.push_back(f.empty() ? std::numeric_limits<double>::quiet_NaN() : std::strtod(f.c_str(), nullptr));
    }
    csv.rows.push_back(std::move(row));
  }
  return csv;
}

inline std::vector<float> toFloats(const std::vector<double>& v) {
  std::vector<float> out(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) out[i] = static_cast<float>(v[i]);
  return out;
}

// The acceptance tolerance of the model runtime: |got - want| <= 1e-6 * max(1, |want|).
inline double parityError(double got, double want) { return std::fabs(got - want) / std::fmax(1.0, std::fabs(want)); }

}  // namespace eemc_test
