// Per-run SVG plot: clearance, monitor speed, beep level and mode over time.
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "vigil/scenario/csv.hpp"

namespace vigil::scenario {

/// The series one plot shows; every vector beside `t_s` has the same length as it (NaN = gap).
struct PlotData {
  std::string title;
  std::string subtitle;
  std::vector<double> t_s;                    ///< controller time, s
  std::vector<double> true_clearance_mm;      ///< ground truth (emulator)
  std::vector<double> pred_t_s;               ///< watchdog samples, controller time base, s
  std::vector<double> predicted_clearance_mm; ///< watchdog's predicted minimum over its horizon
  std::vector<double> monitor_cmd_pct;
  std::vector<double> monitor_eff_pct;
  std::vector<double> beep_level;             ///< 0..10
  std::vector<double> mode;                   ///< 0 = MANUAL, 1 = AUTO (NaN unknown)
  std::vector<double> estop;                  ///< 1 while the e-stop is latched
  std::vector<std::pair<double, std::string>> events;  ///< vertical markers (faults, ...), s
};

/// Extracts the series from the controller's --trace CSV (and, if given, the watchdog's).
/// Column names are matched by the candidates listed in docs/scenarios.md; a trace without
/// a time column is an error.
Result<PlotData, ScenarioErr> plot_data_from_traces(const CsvTable& controller, const CsvTable* watchdog);

/// A self-contained SVG (four stacked panels sharing the time axis, each with axes, ticks,
/// labels and a legend; e-stop intervals shaded red in every panel).
std::string render_svg(const PlotData& data);

Status<ScenarioErr> write_text_file(const std::filesystem::path& file, const std::string& text);

}  // namespace vigil::scenario
