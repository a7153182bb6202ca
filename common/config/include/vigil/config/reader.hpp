// Strict YAML configuration reader: every key must be consumed, every value typed and ranged.
#pragma once

#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "vigil/core/result.hpp"

namespace vigil::config {

enum class ConfigError : std::uint8_t {
  FileNotFound,  ///< the file cannot be opened
  Syntax,        ///< not valid YAML
  UnknownKey,    ///< a key (or top-level section) nobody reads: a typo or a stale option
  DuplicateKey,  ///< the same key twice in one mapping
  MissingKey,    ///< a required key is absent
  WrongType,     ///< e.g. text where a number is expected, a scalar where a list is expected
  OutOfRange,    ///< a number outside its documented range, or a list of the wrong length
  InvalidValue,  ///< a value outside an enumeration, or inconsistent with another key
};
const char* to_string(ConfigError e) noexcept;

using ConfigErrorInfo = Error<ConfigError>;
template <typename T>
using ConfigResult = Result<T, ConfigErrorInfo>;

/// Inclusive numeric range; a unit (text only) for messages, e.g. "ms".
struct Range {
  double min = -1e300;
  double max = 1e300;
  std::string_view unit = "";
};

/// Top-level sections a Vigil parameter file may hold. Each executable reads the sections it
/// uses and skips the others (skip_known_sections); any other top-level key is an error.
inline constexpr std::string_view kKnownSections[] = {
    "controller", "heartbeat", "noise", "native_obstacles", "link", "watchdog", "planner"};

namespace detail {
struct State;
}

/// A view of one YAML mapping (or of an absent one) inside a document. Getters record which
/// keys were consumed; the first error is kept (later getters return defaults) and reported
/// by finish(), which also fails on any key that was never consumed. Not thread-safe; not
/// for real-time code (parsing happens at init).
class Reader {
 public:
  /// Parses a file. Errors: FileNotFound, Syntax (with line:column), WrongType (root not a map).
  static ConfigResult<Reader> from_file(const std::filesystem::path& file);
  /// Parses text; `origin` names it in messages (e.g. a file name or "<string>").
  static ConfigResult<Reader> from_string(const std::string& text, const std::string& origin);

  /// True when the key is present (does not consume it).
  [[nodiscard]] bool has(std::string_view key) const;
  /// True when this reader views a mapping that is present in the document.
  [[nodiscard]] bool present() const noexcept;
  /// Keys of this mapping in document order.
  [[nodiscard]] std::vector<std::string> keys() const;

  /// Nested mapping. Absent: an empty reader (getters give defaults) unless required.
  Reader section(std::string_view key, bool required = false);
  /// Sequence of mappings (e.g. native_obstacles). Absent: empty unless required.
  std::vector<Reader> list(std::string_view key, std::size_t min_count, std::size_t max_count,
                           bool required = false);

  /// Typed getters. Absent keys give `fallback` (or an error when required).
  double number(std::string_view key, double fallback, const Range& range, bool required = false);
  std::int64_t integer(std::string_view key, std::int64_t fallback, const Range& range,
                       bool required = false);
  bool boolean(std::string_view key, bool fallback, bool required = false);
  std::string text(std::string_view key, const std::string& fallback, bool required = false);
  /// One of `choices` (exact match); returns its index, or `fallback` when absent.
  std::size_t choice(std::string_view key, std::span<const std::string_view> choices,
                     std::size_t fallback, bool required = false);
  /// A list of numbers with count in [min_count, max_count], each in range. Absent: fallback.
  std::vector<double> numbers(std::string_view key, std::size_t min_count, std::size_t max_count,
                              const Range& range, const std::vector<double>& fallback,
                              bool required = false);

  /// Marks a key as read without looking at it (a section another executable owns).
  void skip(std::string_view key);
  /// Top level only: skips every known section this executable did not read; unknown
  /// sections stay unconsumed, so finish() names them.
  void skip_known_sections();

  /// Records an error found by the caller (e.g. two keys inconsistent), located at `key`.
  void fail(std::string_view key, ConfigError code, const std::string& reason);
  /// First error so far, if any.
  [[nodiscard]] bool failed() const noexcept;

  /// Fails with the first recorded error, else on the first key (in document order, over
  /// every mapping visited) that was never consumed, naming it and its line.
  [[nodiscard]] Status<ConfigErrorInfo> finish() const;

  /// "file:line:column" of a key (or of this mapping when key is empty).
  [[nodiscard]] std::string where(std::string_view key = {}) const;
  /// Dotted key path, e.g. "controller.cycle_ms".
  [[nodiscard]] std::string path(std::string_view key = {}) const;
  [[nodiscard]] const std::string& origin() const noexcept;

  Reader(const Reader&) = default;
  Reader& operator=(const Reader&) = default;
  Reader(Reader&&) noexcept = default;
  Reader& operator=(Reader&&) noexcept = default;
  ~Reader();

 private:
  Reader(std::shared_ptr<detail::State> state, int entry);
  std::shared_ptr<detail::State> state_;
  int entry_ = -1;  ///< index of the mapping in state_, -1: absent
  std::string path_;
};

}  // namespace vigil::config
