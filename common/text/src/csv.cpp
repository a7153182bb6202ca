// CSV reading for traces.
#include "vigil/text/csv.hpp"

#include "vigil/core/parse_number.hpp"
#include "vigil/core/text_file.hpp"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <sstream>

namespace vigil::text {
namespace {

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  bool quoted = false;
  for (char c : line) {
    if (c == '"') {
      quoted = !quoted;
    } else if (c == ',' && !quoted) {
      cells.push_back(cell);
      cell.clear();
    } else if (c != '\r') {
      cell += c;
    }
  }
  cells.push_back(cell);
  for (auto& s : cells) {
    std::size_t a = 0, b = s.size();
    while (a < b && s[a] == ' ') ++a;
    while (b > a && s[b - 1] == ' ') --b;
    s = s.substr(a, b - a);
  }
  return cells;
}

}  // namespace

const char* to_string(CsvError e) noexcept {
  switch (e) {
    case CsvError::FileNotFound:
      return "file not found";
    case CsvError::Parse:
      return "CSV syntax";
  }
  return "unknown CSV error";
}

int CsvTable::column(std::initializer_list<const char*> candidates) const {
  for (const char* c : candidates)
    for (std::size_t i = 0; i < columns.size(); ++i)
      if (columns[i] == c) return static_cast<int>(i);
  return -1;
}

std::vector<double> CsvTable::numbers(int col) const {
  std::vector<double> v;
  if (col < 0) return v;
  v.reserve(rows.size());
  for (const auto& r : rows) {
    const std::string& s = r[static_cast<std::size_t>(col)];
    const auto x = parse_double(s);
    v.push_back(x ? *x : std::numeric_limits<double>::quiet_NaN());
  }
  return v;
}

std::vector<std::string> CsvTable::texts(int col) const {
  std::vector<std::string> v;
  if (col < 0) return v;
  for (const auto& r : rows) v.push_back(r[static_cast<std::size_t>(col)]);
  return v;
}

Result<CsvTable, CsvErr> parse_csv(const std::string& text, const std::string& origin) {
  CsvTable t;
  std::istringstream in(text);
  std::size_t line_no = 0;
  for (std::string line; std::getline(in, line);) {
    ++line_no;
    if (line.empty() || line == "\r" || line[0] == '#') continue;
    auto cells = split(line);
    if (t.columns.empty()) {
      t.columns = std::move(cells);
      continue;
    }
    if (cells.size() != t.columns.size())
      return CsvErr{CsvError::Parse, origin + ":" + std::to_string(line_no) + ": " +
                                         std::to_string(cells.size()) + " cells, the header has " +
                                         std::to_string(t.columns.size())};
    t.rows.push_back(std::move(cells));
  }
  if (t.columns.empty()) return CsvErr{CsvError::Parse, origin + ": empty CSV (no header)"};
  return t;
}

Result<CsvTable, CsvErr> read_csv(const std::filesystem::path& file) {
  auto text = read_text_file(file, kMaxCsvFileBytes);
  if (!text) return CsvErr{CsvError::FileNotFound, text.error().message};
  return parse_csv(*text, file.string());
}

}  // namespace vigil::text
