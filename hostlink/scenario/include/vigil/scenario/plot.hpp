// Per-run SVG plot: the pairs that come closest to their thresholds, monitor speed, beep level
// and mode over time, stop bands labelled by their reason.
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "vigil/scenario/reports.hpp"
#include "vigil/text/csv.hpp"

namespace vigil::scenario {

/// The series one plot shows; every vector beside `t_s` has the same length as it (NaN = gap).
/// Ground-truth clearance of one body pair over the controller trace's rows, with its thresholds.
struct PairSeries {
  std::string name;
  double d_low_mm = 0.0, d_high_mm = 0.0;
  std::vector<double> clearance_mm;  ///< per controller trace row (t_s)
  double worst = 0.0;  ///< min over time of (d - d_low) / (d_high - d_low): 0 at d_low
};

struct PlotData {
  std::string title;
  std::string subtitle;
  std::vector<double> t_s;                ///< controller time, s
  std::vector<double> true_clearance_mm;  ///< ground truth (emulator), minimum over all pairs
  /// The pairs closest to their thresholds, closest first (empty: only the all-pair minimum).
  std::vector<PairSeries> pairs;
  std::vector<double> pred_t_s;                ///< watchdog samples, controller time base, s
  std::vector<double> predicted_clearance_mm;  ///< watchdog's predicted minimum over its horizon
  std::vector<double> monitor_cmd_pct;
  std::vector<double> monitor_eff_pct;
  std::vector<double> beep_level;        ///< 0..10
  std::vector<double> mode;              ///< 0 = MANUAL, 1 = AUTO (NaN unknown)
  std::vector<double> estop;             ///< 1 while the e-stop is latched
  std::vector<std::string> stop_reason;  ///< controller stop reason per row ("none" / empty: none)
  std::vector<std::pair<double, std::string>> events;  ///< vertical markers (faults, ...), s
};

/// Extracts the series from the controller's --trace CSV (and, if given, the watchdog's).
/// Column names are matched by the candidates listed in docs/scenarios.md; a trace without
/// a time column is an error.
Result<PlotData, ScenarioErr> plot_data_from_traces(const text::CsvTable& controller,
                                                    const text::CsvTable* watchdog);

/// Per-pair ground truth for the plot: recomputes every pair's clearance from the controller
/// trace's joint columns (q1_deg..) with the cell's geometry and the watchdog's thresholds
/// (params `watchdog:`), and keeps the `top` pairs that come closest relative to their
/// thresholds. Errors name the file.
Status<ScenarioErr> add_pair_series(const text::CsvTable& controller,
                                    const std::filesystem::path& cell_dir,
                                    const std::filesystem::path& params_file, std::size_t top,
                                    PlotData& data);

/// The series that comes closest relative to its thresholds (least `worst`, not least
/// clearance in mm), with its smallest finite clearance; empty when there is none.
[[nodiscard]] std::optional<ClosestPair> closest_relative(const std::vector<PairSeries>& pairs);

/// A self-contained SVG: stacked panels sharing the time axis, each with axes, ticks, labels and
/// a legend. Clearance of the closest pairs with their d_low / d_high; monitor speed, beep level
/// and mode only when they change. Stop intervals are shaded in every panel, coloured and
/// labelled by the controller's stop reason (the watchdog's e-stop is estop_host).
std::string render_svg(const PlotData& data);

Status<ScenarioErr> write_text_file(const std::filesystem::path& file, const std::string& text);

}  // namespace vigil::scenario
