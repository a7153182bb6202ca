// A small CSV table (header + rows) for the controller's and watchdog's traces (read by
// vigil-view --replay and the scenario runner).
#pragma once

#include <cstdint>
#include <filesystem>
#include <initializer_list>
#include <optional>
#include <string>
#include <vector>

#include "vigil/core/result.hpp"

namespace vigil::text {

/// What is wrong with a CSV file.
enum class CsvError : std::uint8_t {
  FileNotFound,  ///< missing, unreadable or above kMaxCsvFileBytes
  Parse,         ///< no header, or a row with a different number of cells (origin:line)
};
[[nodiscard]] const char* to_string(CsvError e) noexcept;
using CsvErr = Error<CsvError>;

struct CsvTable {
  std::vector<std::string> columns;
  std::vector<std::vector<std::string>> rows;

  /// Index of the first of the candidate names present, or -1.
  [[nodiscard]] int column(std::initializer_list<const char*> candidates) const;
  /// Values of a numeric column; non-numeric cells become NaN. Empty if column < 0.
  [[nodiscard]] std::vector<double> numbers(int column) const;
  /// Raw text of a column.
  [[nodiscard]] std::vector<std::string> texts(int column) const;
};

/// Parses CSV text: the first non-comment line ('#' comments skipped) is the header;
/// a row with a different number of cells is an error naming origin:line.
Result<CsvTable, CsvErr> parse_csv(const std::string& text, const std::string& origin);
Result<CsvTable, CsvErr> read_csv(const std::filesystem::path& file);

}  // namespace vigil::text
