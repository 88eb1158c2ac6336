#pragma once
// Internal: a decimal number that is the whole text ("1.5e-3", "-2"; no '+', no spaces, no hex), to a
// float or double, correctly rounded and independent of the C locale. std::from_chars where the
// standard library has its floating-point form; libc++ before 17 (Android, Apple toolchains) lacks it,
// so there the C library's strtod_l/strtof_l run under a "C" locale of their own.
#include <cerrno>
#include <charconv>
#include <cstdlib>
#include <string>
#include <string_view>
#include <system_error>
#include <type_traits>

#if !(defined(__cpp_lib_to_chars) && __cpp_lib_to_chars >= 201611L)
#define EEMC_FLOAT_FROM_CHARS 0
#include <clocale>
#if defined(__APPLE__)
#include <xlocale.h>
#else
#include <locale.h>
#endif
#else
#define EEMC_FLOAT_FROM_CHARS 1
#endif

namespace eemc::detail {

template <class T>
bool parseWholeNumber(std::string_view text, T& out) {
  static_assert(std::is_same_v<T, float> || std::is_same_v<T, double>);
#if EEMC_FLOAT_FROM_CHARS
  auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), out);
  return ec == std::errc() && ptr == text.data() + text.size();
#else
  // strtod takes what from_chars refuses: leading spaces or '+', and hexadecimal.
  if (text.empty() || text.front() == '+' || text.front() == ' ' || text.front() == '\t' || text.front() == '\n' ||
      text.find_first_of("xX") != std::string_view::npos)
    return false;
  static const locale_t c = newlocale(LC_ALL_MASK, "C", locale_t(nullptr));
  const std::string copy(text);  // strto* need a terminated string
  char* end = nullptr;
  errno = 0;
  T v;
  if constexpr (std::is_same_v<T, float>)
    v = strtof_l(copy.c_str(), &end, c);
  else
    v = strtod_l(copy.c_str(), &end, c);
  if (errno == ERANGE || end != copy.c_str() + copy.size()) return false;
  out = v;
  return true;
#endif
}

// The shortest text that reads back as `v` ("6", "0.5", "1e+308"), for messages.
inline std::string shortestNumber(double v) {
  char buf[32];
  const auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, v);
  return ec == std::errc() ? std::string(buf, ptr) : std::to_string(v);
}

}  // namespace eemc::detail
