// A small CSV table (header + rows) for the controller's and watchdog's traces.
#pragma once

#include <filesystem>
#include <initializer_list>
#include <optional>
#include <string>
#include <vector>

#include "vigil/scenario/scenario.hpp"

namespace vigil::scenario {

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
Result<CsvTable, ScenarioErr> parse_csv(const std::string& text, const std::string& origin);
Result<CsvTable, ScenarioErr> read_csv(const std::filesystem::path& file);

}  // namespace vigil::scenario
