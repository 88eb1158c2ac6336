#pragma once
// Recoverable failures travel as values: a loader or a job returns Result<T>, never throws
// across the API, and the message names the file, line or field that was wrong.
#include <cassert>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <variant>

namespace eemc {

enum class ErrorCode {
  kInvalidArgument,  // caller passed something out of range (dt <= 0, PAD outside [-1, 1], NaN pose)
  kParseError,       // a file did not follow its format
  kValidationError,  // a file parsed but its contents are inconsistent (bad index, shape mismatch)
  kIoError,          // the file system refused (open, write, rename)
  kNotFound,         // a named thing (role, joint, preset, model) does not exist
  kUnsupported,      // well-formed input that this library deliberately does not handle
};

inline const char* toString(ErrorCode code) {
  switch (code) {
    case ErrorCode::kInvalidArgument:
      return "invalid argument";
    case ErrorCode::kParseError:
      return "parse error";
    case ErrorCode::kValidationError:
      return "validation error";
    case ErrorCode::kIoError:
      return "I/O error";
    case ErrorCode::kNotFound:
      return "not found";
    case ErrorCode::kUnsupported:
      return "unsupported";
  }
  return "error";
}

struct Error {
  ErrorCode code = ErrorCode::kInvalidArgument;
  std::string message;  // one line, e.g. "walk.bvh:12: expected a number, got 'abc'"
};

// A value or an Error. Deliberately tiny: no exceptions, no monadic zoo.
template <class T>
class [[nodiscard]] Result {
 public:
  Result(T value) : state_(std::move(value)) {}
  Result(Error error) : state_(std::move(error)) {}

  bool ok() const { return state_.index() == 0; }
  explicit operator bool() const { return ok(); }

  T& value() & {
    assert(ok());
    return std::get<0>(state_);
  }
  const T& value() const& {
    assert(ok());
    return std::get<0>(state_);
  }
  T&& value() && {
    assert(ok());
    return std::get<0>(std::move(state_));
  }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }

  const Error& error() const {
    assert(!ok());
    return std::get<1>(state_);
  }

 private:
  std::variant<T, Error> state_;
};

// For operations that produce nothing but can fail.
class [[nodiscard]] Status {
 public:
  Status() = default;
  Status(Error error) : error_(std::move(error)) {}
  static Status success() { return {}; }
  bool ok() const { return !error_.has_value(); }
  explicit operator bool() const { return ok(); }
  const Error& error() const {
    assert(!ok());
    return *error_;
  }

 private:
  std::optional<Error> error_;
};

inline Error makeError(ErrorCode code, std::string message) { return Error{code, std::move(message)}; }

// Text from a file (joint names, tokens) made safe to print: control bytes become \xNN, so a hostile
// file cannot send escape sequences to a terminal through an error message.
inline std::string escapeControlCharacters(std::string_view text) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u == 0x7f) {
      out += "\\x";
      out += kHex[u >> 4];
      out += kHex[u & 15];
    } else {
      out += c;
    }
  }
  return out;
}

}  // namespace eemc
