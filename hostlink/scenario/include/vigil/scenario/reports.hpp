// What the runner reads back from the two processes' JSON reports, and the verdict.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "vigil/scenario/scenario.hpp"

namespace vigil::scenario {

/// The fields of vigil-controller's --report the verdict needs (missing ones stay empty).
struct ControllerReport {
  bool present = false;
  std::uint64_t cycles = 0;
  double period_ms = 16.0;
  bool virtual_time = false;
  std::string final_mode;
  std::string stop_reason;
  std::optional<bool> program_completed;
  std::optional<double> monitor_speed_min;
  std::optional<std::uint64_t> contacts;
  std::optional<double> min_true_clearance_mm;
  std::string min_true_clearance_pair;
  std::optional<std::uint64_t> degradations;
  std::optional<std::uint64_t> heartbeats_received;
  std::optional<std::uint64_t> overruns;
  std::optional<std::uint64_t> heap_allocations_after_init;
  std::optional<double> estop_time_s;  ///< first e-stop, when the report gives it
  nlohmann::json raw;
};

/// The fields of vigil-watchdog's --report the verdict needs.
struct WatchdogReport {
  bool present = false;
  std::optional<std::uint64_t> states_received;
  std::optional<std::uint64_t> states_lost;
  std::optional<std::uint64_t> warnings;
  std::optional<std::uint64_t> speed_requests;
  std::optional<std::uint64_t> estops;
  std::optional<double> min_predicted_clearance_mm;
  std::optional<double> query_us_p99;
  std::optional<double> query_us_max;
  std::optional<double> rtt_us_p99;
  /// Counts by cause ("predicted_violation", "unproven_within_budget", "query_failed",
  /// "link_fault", "frozen_controller"; docs/reports/watchdog-report.md). Empty: not reported.
  std::map<std::string, std::uint64_t> stops_by_cause, slowdowns_by_cause;
  std::optional<std::uint64_t> frozen_alarms;  ///< frozen-controller alarms
  std::optional<std::uint64_t>
      samples_over_period;  ///< samples processed longer than the state period
  std::optional<std::uint64_t> budget_exhausted_samples;
  std::optional<double> sample_ms_max;
  /// The first e-stop (else the first slow-down), e.g. "e-stop predicted_violation link7/probe <->
  /// table/top now 31.2 mm predicted >= 19.8 mm (d_low 20.0) at t=3.52 s"; empty: none.
  std::string first_decision;
  nlohmann::json raw;
};

/// Reads a report file; a missing file gives present = false, a malformed one an error.
Result<ControllerReport, ScenarioErr> read_controller_report(const std::filesystem::path& file);
Result<WatchdogReport, ScenarioErr> read_watchdog_report(const std::filesystem::path& file);
ControllerReport parse_controller_report(const nlohmann::json& j);
WatchdogReport parse_watchdog_report(const nlohmann::json& j);

/// One process run of a scenario (with or without the watchdog).
/// The pair that came closest relative to its thresholds in a run: ground truth recomputed
/// from the controller trace with the watchdog's thresholds (the plot's first pair).
struct ClosestPair {
  std::string name;
  double min_clearance_mm = 0.0;  ///< its smallest true clearance over the run
  double d_low_mm = 0.0, d_high_mm = 0.0;
  /// Its clearance above d_low at its worst (negative: inside d_low), mm.
  [[nodiscard]] double margin_to_d_low_mm() const noexcept { return min_clearance_mm - d_low_mm; }
};

struct RunOutcome {
  bool ran = false;  ///< processes started and the controller report was read
  bool with_watchdog = true;
  std::string failure;  ///< why the run itself failed (crash, timeout, missing report)
  int controller_exit = 0;
  int watchdog_exit = 0;
  double wall_s = 0.0;
  int load_processes = 0;     ///< busy processes that ran beside both executables
  std::filesystem::path dir;  ///< where its files are
  ControllerReport controller;
  WatchdogReport watchdog;
  std::filesystem::path plot;  ///< SVG, empty if none was written
  /// Minimum effective monitor speed over the cycles in which the robot moved (from the
  /// trace): a slow-down that actually slowed the robot. Empty without a trace.
  std::optional<double> monitor_speed_min_moving;
  /// Empty without a trace (or when its pairs could not be recomputed).
  std::optional<ClosestPair> closest_relative;
  /// Frozen-controller alarms that ended with a new state (watchdog-events.txt "resumed"
  /// lines): a freeze during the run, unlike the alarm at its end. Empty without the file.
  std::optional<std::uint64_t> frozen_resumed;
};

enum class Verdict : std::uint8_t { Pass, Fail, Error };
const char* to_string(Verdict v) noexcept;

struct Judgement {
  Verdict verdict = Verdict::Pass;
  std::vector<std::string> reasons;  ///< every failed expectation, with its numbers
  std::uint64_t false_stops = 0;     ///< stops + slow-downs in a run that was in no danger
};

/// Expectations (docs/scenarios.md): with the watchdog zero contacts; a dangerous scenario
/// shows contacts without it; a safe one shows none, and with the watchdog no e-stop, no
/// speed request, no slow-down and (for programs) completion.
Judgement judge(const Scenario& s, const RunOutcome* with, const RunOutcome* without);

}  // namespace vigil::scenario
