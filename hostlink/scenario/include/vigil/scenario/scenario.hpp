// Safety scenarios: one YAML file describes a base scenario and the matrix of its variants.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "vigil/core/limits.hpp"
#include "vigil/core/result.hpp"

namespace vigil::scenario {

enum class ScenarioError : std::uint8_t {
  FileNotFound,
  Parse,     ///< YAML syntax
  Field,     ///< unknown key, wrong type, value out of range
  Template,  ///< program or pendant template: unknown variable, bad expression
  NotFound,  ///< no scenario of that name
  Io,
};
const char* to_string(ScenarioError e) noexcept;
using ScenarioErr = Error<ScenarioError>;

/// Which side of the DDS link the impairment is applied on.
enum class LinkSide : std::uint8_t { Watchdog, Controller, Both };
const char* to_string(LinkSide s) noexcept;

/// Which direction of the impaired executable the values apply to: tx (what it sends), rx
/// (what it receives) or both (docs/link.md, "Link impairment").
enum class LinkDirection : std::uint8_t { Both, Tx, Rx };
const char* to_string(LinkDirection d) noexcept;

/// Link impairment passed to the executables (docs/link.md for the semantics).
struct LinkSettings {
  double delay_ms = 0.0;
  double jitter_ms = 0.0;
  double loss = 0.0;                 ///< 0..1
  double burst = 1.0;                ///< mean loss-burst length in packets (1: independent loss)
  std::vector<std::string> outages;  ///< "START_S:DURATION_S"
  std::filesystem::path timeline;    ///< --link-timeline FILE (empty: none)
  std::uint64_t seed = 1;
  LinkSide side = LinkSide::Watchdog;
  LinkDirection direction = LinkDirection::Both;  ///< prefix of the --link-* values
  [[nodiscard]] bool impaired() const noexcept;
};

enum class FaultKind : std::uint8_t { Kill, Stop, Cont, Restart };
const char* to_string(FaultKind k) noexcept;

/// Which process a fault is applied to.
enum class FaultTarget : std::uint8_t { Watchdog, Controller };
const char* to_string(FaultTarget t) noexcept;

/// A blunt fault on the watchdog (kill, stop, cont, restart) or the controller (stop, cont)
/// at a time after the controller started.
struct Fault {
  FaultKind kind = FaultKind::Kill;
  double at_s = 0.0;
  FaultTarget target = FaultTarget::Watchdog;
};

enum class InputKind : std::uint8_t { Program, Pendant, Default };

/// One runnable scenario (a base scenario after matrix expansion).
struct Scenario {
  std::string name;  ///< unique: base name + ".<speed>.<link>" for matrix variants
  std::string base_name;
  std::string description;
  std::filesystem::path file;         ///< the YAML it came from
  std::filesystem::path cell_dir;     ///< empty: the controller's default (reference cell)
  std::filesystem::path params_file;  ///< empty: the default params.yaml
  InputKind input = InputKind::Default;
  std::filesystem::path input_template;  ///< program or pendant script (a template)
  std::map<std::string, double> vars;    ///< template variables (speed_pct always set)
  std::string speed_label = "custom";
  double speed_pct = 100.0;
  std::string link_label = "clean";
  LinkSettings link;
  std::vector<Fault> faults;
  /// Start pose (deg, J1..J6 then the table); empty: the params file's (SRDF home by default).
  std::vector<double> initial_joints_deg;
  double duration_s = 8.0;
  bool danger = false;                    ///< something is hit if nobody intervenes
  bool expect_program_completed = false;  ///< program must run to its end (with the watchdog)
  bool expect_frozen_alarm = false;       ///< the watchdog must count a frozen-controller alarm
  /// Busy processes (CPU spin) beside both executables for the run with the watchdog.
  int load = 0;
  std::vector<std::string> controller_args;  ///< extra arguments, passed verbatim
  std::vector<std::string> watchdog_args;
  /// Variants that share this key share one baseline run (link settings and faults do not
  /// matter when no watchdog runs).
  [[nodiscard]] std::string baseline_key() const;
};

/// Named link profiles: clean, delay50, delay100, jitter_loss, blind, bursty, bursty_heavy
/// (docs/formats/scenario.md).
[[nodiscard]] const std::map<std::string, LinkSettings>& builtin_link_profiles();

/// Loads a scenario file and expands its matrix. Errors name the file, line and field.
Result<std::vector<Scenario>, ScenarioErr> load_scenario_file(const std::filesystem::path& file);
/// The same from text; `file` names it in messages and anchors its relative paths.
Result<std::vector<Scenario>, ScenarioErr> parse_scenario_text(const std::string& text,
                                                               const std::filesystem::path& file);

/// Loads every *.yaml of a folder (sorted by name), expanded.
Result<std::vector<Scenario>, ScenarioErr> load_battery(const std::filesystem::path& dir);

/// Resolves NAME|FILE: an existing file, or a base or expanded scenario name in dir.
/// A base name with a matrix gives all its variants.
Result<std::vector<Scenario>, ScenarioErr> resolve(const std::string& name_or_file,
                                                   const std::filesystem::path& dir);

/// Glob-style match ('*' and '?') used by --filter.
[[nodiscard]] bool glob_match(const std::string& pattern, const std::string& text) noexcept;

/// The shipped battery folder: $VIGIL_SCENARIO_DIR or <reference cell>/scenarios
/// (cell::reference_cell_dir()).
[[nodiscard]] std::filesystem::path default_battery_dir();

}  // namespace vigil::scenario
