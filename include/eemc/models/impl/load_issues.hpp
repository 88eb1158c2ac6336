#pragma once
// Internal: the problem list of model readers and validators, whose messages name the file and the
// field ("p.json: learner.objective.name: expected a string, got number").
#include <cstdio>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <eemc/core/result.hpp>

namespace eemc::detail {

inline std::string formatNumber(double v, int digits = 9) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

// At most `max` bytes of text read from a file, for a message: control characters and bytes outside
// ASCII escaped (\x1b), and "..." where it was cut. A message quotes no more of a file than this.
inline std::string excerpt(std::string_view text, std::size_t max = 40) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  for (std::size_t i = 0; i < text.size() && i < max; ++i) {
    const auto u = static_cast<unsigned char>(text[i]);
    if (u < 0x20 || u >= 0x7f || u == '\\') {
      out += "\\x";
      out += kHex[u >> 4];
      out += kHex[u & 15];
    } else {
      out += static_cast<char>(u);
    }
  }
  if (text.size() > max) out += "...";
  return out;
}

inline std::string joinPath(std::string_view parent, std::string_view key) {
  if (parent.empty()) return std::string(key);
  std::string out(parent);
  out += '.';
  out += key;
  return out;
}

inline std::string indexPath(std::string_view parent, std::size_t i) { return std::string(parent) + "[" + std::to_string(i) + "]"; }

// Collects problems as "source: path: message". Loaders that fail fast use the first one; the bundle
// loader reports them all.
class LoadIssues {
 public:
  explicit LoadIssues(std::string source) : source_(std::move(source)) {}

  void add(std::string_view path, std::string_view message, ErrorCode code = ErrorCode::kValidationError) {
    std::string line = source_ + ": ";
    if (!path.empty()) {
      line += path;
      line += ": ";
    }
    line += message;
    if (problems_.empty()) code_ = code;
    problems_.push_back(std::move(line));
  }
  void addRaw(std::string line, ErrorCode code) {
    if (problems_.empty()) code_ = code;
    problems_.push_back(std::move(line));
  }
  bool ok() const { return problems_.empty(); }
  std::size_t count() const { return problems_.size(); }
  const std::string& source() const { return source_; }
  const std::vector<std::string>& problems() const { return problems_; }

  Error toError() const {
    if (problems_.size() == 1) return makeError(code_, problems_.front());
    std::string msg = std::to_string(problems_.size()) + " problems: ";
    for (std::size_t i = 0; i < problems_.size(); ++i) {
      if (i) msg += "; ";
      msg += problems_[i];
    }
    return makeError(code_, msg);
  }

 private:
  std::string source_;
  std::vector<std::string> problems_;
  ErrorCode code_ = ErrorCode::kValidationError;
};

}  // namespace eemc::detail
