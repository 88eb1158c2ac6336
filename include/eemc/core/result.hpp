#pragma once
// Recoverable failures travel as values: a loader or a job returns Result<T>, never throws
// across the API, and the message names the file, line or field that was wrong.
// Reading the value of a failed Result (or the error of a good one) is a programming error, not a
// recoverable one: like an assert that is never compiled out, it prints what was asked and the error's
// message to stderr and aborts, in every build type. Test first, or take value_or(fallback).
#include <cstdio>
#include <cstdlib>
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

namespace detail {
// The end of a program that read a value that is not there: one line on stderr, then abort().
[[noreturn]] inline void failedAccess(const char* what, const Error* error) {
  if (error)
    std::fprintf(stderr, "eemc: %s on an error (%s): %s\n", what, toString(error->code), error->message.c_str());
  else
    std::fprintf(stderr, "eemc: %s on a success: there is no error to read\n", what);
  std::fflush(stderr);
  std::abort();
}
}  // namespace detail

// A value or an Error. Deliberately tiny: no exceptions, no monadic zoo.
template <class T>
class [[nodiscard]] Result {
 public:
  Result(T value) : state_(std::move(value)) {}
  Result(Error error) : state_(std::move(error)) {}

  bool ok() const { return state_.index() == 0; }
  explicit operator bool() const { return ok(); }

  // On an error: prints its message and aborts (see the top of this file).
  T& value() & {
    check("Result::value()");
    return *std::get_if<0>(&state_);
  }
  const T& value() const& {
    check("Result::value()");
    return *std::get_if<0>(&state_);
  }
  T&& value() && {
    check("Result::value()");
    return std::move(*std::get_if<0>(&state_));
  }
  // The value, or `fallback` on an error.
  template <class U>
  T value_or(U&& fallback) const& {
    return ok() ? *std::get_if<0>(&state_) : static_cast<T>(std::forward<U>(fallback));
  }
  template <class U>
  T value_or(U&& fallback) && {
    return ok() ? std::move(*std::get_if<0>(&state_)) : static_cast<T>(std::forward<U>(fallback));
  }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }

  // On a success: aborts with a message.
  const Error& error() const {
    if (ok()) detail::failedAccess("Result::error()", nullptr);
    return *std::get_if<1>(&state_);
  }

 private:
  void check(const char* what) const {
    if (!ok()) detail::failedAccess(what, std::get_if<1>(&state_));
  }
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
  // On a success: aborts with a message.
  const Error& error() const {
    if (!error_) detail::failedAccess("Status::error()", nullptr);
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
