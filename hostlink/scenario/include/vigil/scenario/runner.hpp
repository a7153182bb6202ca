// Runs scenarios: both processes with the watchdog, the controller alone for the baseline.
#pragma once

#include <atomic>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "vigil/scenario/reports.hpp"
#include "vigil/scenario/scenario.hpp"

namespace vigil::scenario {

struct RunnerOptions {
  std::filesystem::path bin_dir;      ///< holds vigil-controller, vigil-watchdog(-impaired)
  std::filesystem::path out_dir;      ///< one sub-folder per scenario
  int domain_base = 0;                ///< DDS domain of the first run; later runs count up
  int domain_count = 40;              ///< domains cycle through [base, base + count)
  double slack_s = 15.0;              ///< a run is killed after duration + slack
  double watchdog_grace_s = 3.0;      ///< watchdog keeps running this long after the controller
  bool baseline_virtual_time = true;  ///< the no-watchdog baseline runs in --virtual-time
  bool quiet = false;
  std::string security_dir;  ///< --security DIR for both processes (empty: their default)
  bool insecure = false;     ///< --insecure for both processes
  int load = 0;              ///< at least this many busy processes in runs with the watchdog
  std::atomic<bool>* cancel = nullptr;  ///< set (e.g. by SIGINT) to stop and clean up
};

/// Default bin dir: $VIGIL_BIN_DIR, else the folder of the running executable.
std::filesystem::path default_bin_dir();
/// Default first domain: $VIGIL_SCENARIO_DOMAIN, else 100 + pid % 60 (distinct per runner).
int default_domain_base();

/// Writes the scenario's program or pendant script (rendered template) into dir and returns
/// its path (empty for InputKind::Default).
Result<std::filesystem::path, ScenarioErr> instantiate_input(const Scenario& s,
                                                             const std::filesystem::path& dir);

/// The controller's parameter file for this run: the scenario's params (default: the cell's
/// params.yaml) with controller.initial_joints_deg set when the scenario gives a start pose.
/// Returns the file to pass with --params (empty: none needed).
Result<std::filesystem::path, ScenarioErr> instantiate_params(const Scenario& s,
                                                              const std::filesystem::path& dir);

/// The watchdog executable a run needs: the harness build vigil-watchdog-impaired when the run
/// impairs the watchdog's link (the scenario's link on the watchdog's side, or --link-* among
/// its watchdog_args), else the product vigil-watchdog (docs/link.md, "Link impairment").
const char* watchdog_executable(const Scenario& s) noexcept;

/// Command lines (exposed for tests and for the run's command.txt).
std::vector<std::string> controller_command(const Scenario& s, const RunnerOptions& o,
                                            const std::filesystem::path& dir,
                                            const std::filesystem::path& input,
                                            const std::filesystem::path& params, bool with_watchdog,
                                            int domain);
std::vector<std::string> watchdog_command(const Scenario& s, const RunnerOptions& o,
                                          const std::filesystem::path& dir, int domain,
                                          double duration_s, const std::string& report_name);

/// One run. Never leaves a process behind (timeout, failure and cancel kill both).
RunOutcome run_with_watchdog(const Scenario& s, const RunnerOptions& o,
                             const std::filesystem::path& dir, int domain);
RunOutcome run_without_watchdog(const Scenario& s, const RunnerOptions& o,
                                const std::filesystem::path& dir);

/// A scenario's result: its run with the watchdog and its baseline.
struct ScenarioResult {
  Scenario scenario;
  bool has_with = false, has_without = false;
  RunOutcome with, without;
  Judgement judgement;
};

/// Fills the facts the verdict reads from the run's trace (monitor speed while moving).
void read_trace_facts(RunOutcome& run);

/// Writes the per-run SVG from the run's trace(s); returns the path or empty when no trace.
std::filesystem::path write_plot(const Scenario& s, RunOutcome& run, const std::string& verdict);

struct BatteryOptions {
  bool with_watchdog = true;
  bool without_watchdog = true;
  std::function<void(const ScenarioResult&, std::size_t index, std::size_t total)> on_result;
};

/// Runs the scenarios one after the other (baselines shared by baseline_key()).
std::vector<ScenarioResult> run_battery(const std::vector<Scenario>& scenarios,
                                        const RunnerOptions& o, const BatteryOptions& b);

/// Summary (docs/reports/scenario-summary.md describes every field).
nlohmann::json summary_json(const std::vector<ScenarioResult>& results, double wall_s,
                            const std::string& command);
std::string summary_markdown(const std::vector<ScenarioResult>& results, double wall_s,
                             const std::string& command);
/// The summary (summary_json) as one self-contained HTML page: sortable, filterable table, links
/// to each run's plots and folders relative to page_file's folder, the replay command per row.
std::string summary_html(const nlohmann::json& summary, const std::filesystem::path& page_file);
/// One line per scenario for the terminal.
std::string verdict_line(const ScenarioResult& r);

}  // namespace vigil::scenario
