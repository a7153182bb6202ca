// The one strict number parser of Vigil: command-line options and text files alike.
// The whole text must be the number: no leading or trailing blanks, no trailing junk,
// no overflow or wrap-around ("-5" is not an unsigned), no "inf"/"nan"/hex floats.
#pragma once

#include <charconv>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <string_view>
#include <system_error>
#include <type_traits>

#include "vigil/core/result.hpp"

namespace vigil {

enum class ParseNumberError : std::uint8_t {
  Empty,       ///< nothing to parse
  NotANumber,  ///< not a decimal number, or characters after it
  OutOfRange,  ///< does not fit the type, or outside [min, max]
  NotFinite,   ///< inf, nan, or a finite literal that overflows a double
};

[[nodiscard]] constexpr const char* to_string(ParseNumberError e) noexcept {
  switch (e) {
    case ParseNumberError::Empty:
      return "empty";
    case ParseNumberError::NotANumber:
      return "not a number";
    case ParseNumberError::OutOfRange:
      return "out of range";
    case ParseNumberError::NotFinite:
      return "not finite";
  }
  return "unknown";
}

namespace detail {

/// True for the characters a plain decimal literal may hold (no words, no hex).
[[nodiscard]] constexpr bool decimal_char(char c) noexcept {
  return (c >= '0' && c <= '9') || c == '.' || c == '-' || c == '+' || c == 'e' || c == 'E';
}

}  // namespace detail

/// An integer of type T spanning the whole of s, in [min_value, max_value].
/// A leading '+' is accepted; a '-' on an unsigned type is OutOfRange (never wraps).
template <typename T>
[[nodiscard]] Result<T, ParseNumberError> parse_int(
    std::string_view s, T min_value = std::numeric_limits<T>::min(),
    T max_value = std::numeric_limits<T>::max()) noexcept {
  static_assert(std::is_integral_v<T> && !std::is_same_v<T, bool>,
                "parse_int takes an integer type");
  if (s.empty()) return ParseNumberError::Empty;
  if (s.front() == '+') s.remove_prefix(1);
  if (s.empty() || s.front() == '+') return ParseNumberError::NotANumber;
  if constexpr (std::is_unsigned_v<T>) {
    if (s.front() == '-') {
      // "-0" is zero; any other negative value would wrap.
      std::string_view digits = s.substr(1);
      if (digits.empty()) return ParseNumberError::NotANumber;
      bool zero = true;
      for (char c : digits) {
        if (c < '0' || c > '9') return ParseNumberError::NotANumber;
        zero = zero && c == '0';
      }
      if (!zero) return ParseNumberError::OutOfRange;
      if (min_value > 0) return ParseNumberError::OutOfRange;
      return T{0};
    }
  }
  T v{};
  const char* first = s.data();
  const char* last = s.data() + s.size();
  const auto [ptr, ec] = std::from_chars(first, last, v, 10);
  if (ec == std::errc::result_out_of_range) return ParseNumberError::OutOfRange;
  if (ec != std::errc{} || ptr != last) return ParseNumberError::NotANumber;
  if (v < min_value || v > max_value) return ParseNumberError::OutOfRange;
  return v;
}

/// A finite decimal double spanning the whole of s, in [min_value, max_value].
[[nodiscard]] inline Result<double, ParseNumberError> parse_double(
    std::string_view s, double min_value = -std::numeric_limits<double>::max(),
    double max_value = std::numeric_limits<double>::max()) noexcept {
  if (s.empty()) return ParseNumberError::Empty;
  if (s.front() == '+') s.remove_prefix(1);
  if (s.empty()) return ParseNumberError::NotANumber;
  for (char c : s) {
    if (!detail::decimal_char(c)) {
      const bool word = c == 'i' || c == 'I' || c == 'n' || c == 'N';
      return word ? ParseNumberError::NotFinite : ParseNumberError::NotANumber;
    }
  }
  double v = 0.0;
  const char* last = s.data() + s.size();
  const auto [ptr, ec] = std::from_chars(s.data(), last, v, std::chars_format::general);
  // Overflow (1e400) and underflow (1e-400) alike: no plausible Vigil value is either.
  if (ec == std::errc::result_out_of_range) return ParseNumberError::OutOfRange;
  if (ec != std::errc{} || ptr != last) return ParseNumberError::NotANumber;
  if (!std::isfinite(v)) return ParseNumberError::NotFinite;
  if (v < min_value || v > max_value) return ParseNumberError::OutOfRange;
  return v;
}

/// "expected <what>" text for an error message: "--cycles 9999999999999999999999: out of range
/// (expected an integer in [1, 100000000])". Callers add the file/line or option name.
[[nodiscard]] inline std::string describe_number_error(std::string_view option,
                                                       std::string_view text, ParseNumberError e,
                                                       std::string_view expected) {
  std::string m;
  m.append(option).append(" ").append(text.empty() ? std::string_view("''") : text).append(": ");
  m.append(to_string(e)).append(" (expected ").append(expected).append(")");
  return m;
}

}  // namespace vigil
