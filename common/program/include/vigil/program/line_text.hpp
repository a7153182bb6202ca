// Small helpers shared by the line-oriented parsers (program; the emulator's pendant and
// heartbeat scripts).
#pragma once

#include <cctype>
#include <cmath>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "vigil/core/parse_number.hpp"
#include "vigil/core/text_file.hpp"

namespace vigil::program::text {

inline std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

inline std::string upper(std::string_view s) {
  std::string out(s);
  for (auto& c : out) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return out;
}

/// Whitespace-separated words.
inline std::vector<std::string> words(std::string_view s) {
  std::vector<std::string> out;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && std::isspace(static_cast<unsigned char>(s[i]))) ++i;
    std::size_t j = i;
    while (j < s.size() && !std::isspace(static_cast<unsigned char>(s[j]))) ++j;
    if (j > i) out.emplace_back(s.substr(i, j - i));
    i = j;
  }
  return out;
}

/// A finite decimal number spanning the whole of s (blanks around it allowed): the strict
/// parser of vigil/core/parse_number.hpp.
inline std::optional<double> number(std::string_view s) {
  s = trim(s);
  if (s.size() > 64) return std::nullopt;
  const auto r = parse_double(s);
  if (!r) return std::nullopt;
  return *r;
}

/// Reads a whole regular file of at most `limit` bytes; the error message names the path
/// and, for a directory, device, FIFO or an oversized file, why.
inline Result<std::string, FileErrorInfo> read_file(const std::string& path,
                                                    const ByteLimit& limit) {
  return read_text_file(path, limit);
}

/// Splits text into lines (without the newline; a trailing '\r' removed).
inline std::vector<std::string_view> lines(std::string_view text) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i <= text.size()) {
    std::size_t j = text.find('\n', i);
    if (j == std::string_view::npos) j = text.size();
    std::string_view l = text.substr(i, j - i);
    if (!l.empty() && l.back() == '\r') l.remove_suffix(1);
    out.push_back(l);
    if (j == text.size()) break;
    i = j + 1;
  }
  return out;
}

/// Drops everything from the first comment character.
inline std::string_view strip_comment(std::string_view l, char c) {
  const auto p = l.find(c);
  return p == std::string_view::npos ? l : l.substr(0, p);
}

}  // namespace vigil::program::text
