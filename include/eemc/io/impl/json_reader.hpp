#pragma once
// Internal JSON helpers shared by the JSON model readers: an exception-free parser with a nesting
// limit, float-exact number parsing for XGBoost dumps, and typed field access whose errors name the file
// and the JSON path ("p.json: learner.objective.name: expected a string, got number").
#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <system_error>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include <eemc/core/impl/number_text.hpp>
#include <eemc/core/result.hpp>
#include <eemc/io/impl/file_reader.hpp>
#include <eemc/models/impl/load_issues.hpp>

namespace eemc::detail {

using Json = nlohmann::json;

// XGBoost stores every number as float32 and writes the shortest decimal that round-trips the float.
// Parsing that text to double and then rounding to float can round twice; kFloat32 parses the text
// straight to float (and keeps it as the exact double of that float) so thresholds match bit for bit.
enum class JsonNumbers { kFloat64, kFloat32 };

inline constexpr std::size_t kMaxJsonDepth = 64;  // model files nest 6 deep; anything deeper is junk

// SAX handler that builds a DOM without ever throwing; it records the first error instead.
class JsonDomBuilder {
 public:
  JsonDomBuilder(Json& root, JsonNumbers numbers) : root_(root), numbers_(numbers) {}

  bool null() { return put(Json(nullptr)); }
  bool boolean(bool v) { return put(Json(v)); }
  bool number_integer(Json::number_integer_t v) { return put(Json(v)); }
  bool number_unsigned(Json::number_unsigned_t v) { return put(Json(v)); }
  bool number_float(Json::number_float_t v, const std::string& text) {
    if (numbers_ == JsonNumbers::kFloat32) {
      float f = 0.0f;
      if (parseWholeNumber(text, f)) return put(Json(static_cast<double>(f)));
      // Out of float range: keep the double; the loader reports it as not representable.
    }
    return put(Json(v));
  }
  bool string(std::string& v) { return put(Json(std::move(v))); }
  bool binary(Json::binary_t&) { return fail("binary values are not JSON"); }
  bool start_object(std::size_t) { return open(Json::object()); }
  bool key(std::string& k) {
    key_ = std::move(k);
    return true;
  }
  bool end_object() { return close(); }
  bool start_array(std::size_t) { return open(Json::array()); }
  bool end_array() { return close(); }
  bool parse_error(std::size_t, const std::string& lastToken, const Json::exception& ex) {
    // nlohmann's text reads "[json.exception.parse_error.101] parse error at line 1, column 9: ...".
    std::string what = ex.what();
    if (auto pos = what.find("] "); pos != std::string::npos) what = what.substr(pos + 2);
    // nlohmann quotes the token it last read, which may be any bytes of the file and as long as the
    // file: a short, escaped excerpt of it instead.
    if (auto pos = what.find("; last read: '"); pos != std::string::npos)
      what = what.substr(0, pos) + "; last read: '" + excerpt(lastToken, 12) + "'";
    std::string_view t = lastToken;  // e.g. '"weights":[[N': look at the last token only
    if (auto cut = t.find_last_of("[{,: \t\r\n\"'"); cut != std::string_view::npos) t.remove_prefix(cut + 1);
    if (!t.empty() && t.front() == '-') t.remove_prefix(1);
    if (!t.empty() && (t.front() == 'N' || t.front() == 'I')) what += " (NaN and Infinity are not JSON numbers)";
    return fail(what);
  }

  const std::string& error() const { return error_; }

 private:
  bool put(Json value) {
    if (stack_.empty()) {
      root_ = std::move(value);
      return true;
    }
    Json* top = stack_.back();
    if (top->is_object()) {
      (*top)[key_] = std::move(value);
    } else {
      top->push_back(std::move(value));
    }
    return true;
  }
  bool open(Json container) {
    if (stack_.size() >= kMaxJsonDepth) return fail("JSON nested deeper than " + std::to_string(kMaxJsonDepth) + " levels");
    Json* slot = nullptr;
    if (stack_.empty()) {
      root_ = std::move(container);
      slot = &root_;
    } else if (stack_.back()->is_object()) {
      slot = &((*stack_.back())[key_] = std::move(container));
    } else {
      stack_.back()->push_back(std::move(container));
      slot = &stack_.back()->back();
    }
    stack_.push_back(slot);
    return true;
  }
  bool close() {
    if (!stack_.empty()) stack_.pop_back();
    return true;
  }
  bool fail(std::string message) {
    if (error_.empty()) error_ = std::move(message);
    return false;
  }

  Json& root_;
  JsonNumbers numbers_;
  std::vector<Json*> stack_;
  std::string key_;
  std::string error_;
};

inline Result<Json> parseJson(std::string_view text, std::string_view source, JsonNumbers numbers) {
  Json root;
  JsonDomBuilder builder(root, numbers);
  bool ok = Json::sax_parse(text.begin(), text.end(), &builder, nlohmann::json::input_format_t::json, true);
  if (!ok || !builder.error().empty()) {
    std::string why = builder.error().empty() ? std::string("invalid JSON") : builder.error();
    return makeError(ErrorCode::kParseError, std::string(source) + ": " + why);
  }
  return root;
}

inline const char* jsonTypeName(const Json& j) {
  switch (j.type()) {
    case Json::value_t::null:
      return "null";
    case Json::value_t::object:
      return "object";
    case Json::value_t::array:
      return "array";
    case Json::value_t::string:
      return "string";
    case Json::value_t::boolean:
      return "boolean";
    case Json::value_t::binary:
      return "binary";
    case Json::value_t::discarded:
      return "discarded";
    default:
      return "number";
  }
}

// Typed accessors: each returns false (and records the problem) when the value is absent or mistyped.
inline const Json* member(const Json& obj, std::string_view path, std::string_view key, LoadIssues& issues, bool required = true) {
  if (!obj.is_object()) {
    issues.add(path, std::string("expected an object, got ") + jsonTypeName(obj));
    return nullptr;
  }
  auto it = obj.find(key);
  if (it == obj.end()) {
    if (required) issues.add(joinPath(path, key), "missing");
    return nullptr;
  }
  return &*it;
}

inline bool asString(const Json& j, std::string_view path, std::string& out, LoadIssues& issues) {
  if (!j.is_string()) {
    issues.add(path, std::string("expected a string, got ") + jsonTypeName(j));
    return false;
  }
  out = j.get_ref<const std::string&>();
  return true;
}

inline bool parseIntText(std::string_view text, std::int64_t& out) {
  while (!text.empty() && text.front() == ' ') text.remove_prefix(1);
  while (!text.empty() && text.back() == ' ') text.remove_suffix(1);
  if (text.empty()) return false;
  auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), out);
  return ec == std::errc() && ptr == text.data() + text.size();
}

// Integers: JSON integers, or strings holding one (XGBoost writes its parameters as strings).
inline bool asInt(const Json& j, std::string_view path, std::int64_t& out, LoadIssues& issues) {
  if (j.is_number_unsigned()) {
    auto u = j.get<std::uint64_t>();
    if (u > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())) {
      issues.add(path, "integer too large");
      return false;
    }
    out = static_cast<std::int64_t>(u);
    return true;
  }
  if (j.is_number_integer()) {
    out = j.get<std::int64_t>();
    return true;
  }
  if (j.is_string()) {
    if (parseIntText(j.get_ref<const std::string&>(), out)) return true;
    issues.add(path, "expected an integer, got \"" + j.get_ref<const std::string&>().substr(0, 40) + "\"");
    return false;
  }
  issues.add(path, std::string("expected an integer, got ") + jsonTypeName(j));
  return false;
}

inline bool asFiniteDouble(const Json& j, std::string_view path, double& out, LoadIssues& issues) {
  if (!j.is_number()) {
    issues.add(path, std::string("expected a number, got ") + jsonTypeName(j));
    return false;
  }
  out = j.get<double>();
  if (!std::isfinite(out)) {
    issues.add(path, "not a finite number");
    return false;
  }
  return true;
}

inline const Json* asArray(const Json& j, std::string_view path, LoadIssues& issues) {
  if (!j.is_array()) {
    issues.add(path, std::string("expected an array, got ") + jsonTypeName(j));
    return nullptr;
  }
  return &j;
}

// An array of finite numbers; reports the first bad element by index.
inline bool asDoubleArray(const Json& j, std::string_view path, std::vector<double>& out, LoadIssues& issues) {
  if (!asArray(j, path, issues)) return false;
  out.clear();
  out.reserve(j.size());
  for (std::size_t i = 0; i < j.size(); ++i) {
    double v = 0;
    if (!asFiniteDouble(j[i], indexPath(path, i), v, issues)) return false;
    out.push_back(v);
  }
  return true;
}

}  // namespace eemc::detail
