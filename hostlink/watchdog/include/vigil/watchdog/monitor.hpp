// The seam between the watchdog loop (link, heartbeats, report) and the collision logic.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <span>
#include <string>

#include <nlohmann/json_fwd.hpp>

#include "vigil/core/limits.hpp"
#include "vigil/core/result.hpp"
#include "vigil/core/types.hpp"
#include "vigil/link/link_stats.hpp"
#include "vigil/watchdog/cause.hpp"
#include "vigil/wire/messages.hpp"

namespace vigil::watchdog {

/// "Not known" in the Actions' measurement fields.
inline constexpr Scalar kNan = std::numeric_limits<Scalar>::quiet_NaN();

/// What the Monitor wants done after one state sample. The runtime turns it into requests:
/// feedback and monitor speed are sent when they change (and re-sent if the controller rejected
/// them), the e-stop is sent while `estop` is true and the state does not show it latched.
struct Actions {
  std::uint8_t beep_level = 0;       ///< pendant feedback, 0 = silent .. 10 = continuous
  std::uint16_t message_code = 0;    ///< pendant message code (0 = none)
  bool set_monitor_speed = false;    ///< AUTO only: false = no opinion this sample
  Scalar monitor_speed_pct = 100.0;  ///< target when set_monitor_speed, 0..100 %
  bool estop = false;                ///< request the emergency stop
  bool slowing = false;              ///< a monitor-speed reduction of the Monitor's is in force

  // Why (event lines, counts by cause, status line); the runtime only reports these.
  Cause cause = Cause::None;   ///< of the e-stop, else of the slow-down point ahead
  const char* pair = nullptr;  ///< pair behind the decision (cause, else the beep); nullptr: none
  Scalar pair_now_m = kNan;    ///< its clearance now, m
  Scalar pair_predicted_m = kNan;      ///< its smallest predicted clearance along the horizon, m
  Scalar pair_d_low_m = kNan;          ///< its d_low, m
  Scalar time_s = kNan;                ///< controller time of the sample (cycle x cycle period), s
  Scalar horizon_s = kNan;             ///< stop horizon of this sample (reaction + braking), s
  std::uint16_t queries = 0;           ///< geometry queries this sample
  const char* closest_pair = nullptr;  ///< pair with the least clearance above its d_low now
  Scalar closest_m = kNan;             ///< its clearance now, m
  Scalar closest_d_low_m = kNan;       ///< its d_low, m
};

/// A motion instruction the PC is about to send (semi-automatic mode), and the verdict on it.
struct MotionVerdict {
  bool allowed = true;
  char reason[160] = {};  ///< why not (e.g. the pair and the clearance)
};

/// The cell a Monitor guards (docs/cell.md, "Cell fingerprint"). An empty fingerprint (all zero)
/// means the Monitor has no cell (the passive monitor) and heartbeats any controller.
struct GuardedCell {
  std::array<std::uint8_t, kCellFingerprintBytes> fingerprint{};
  std::string dir;          ///< the cell folder loaded
  std::string params_file;  ///< the params file loaded
  /// Links with collision geometry that no `watchdog.pairs` entry names: every pair with them
  /// uses the section's default d_low/d_high. The runtime says so at start (docs/cell.md).
  std::string default_threshold_note;
  [[nodiscard]] bool empty() const noexcept {
    for (std::uint8_t b : fingerprint) {
      if (b != 0) return false;
    }
    return true;
  }
};

/// The collision logic. Called from the watchdog loop on every accepted state sample
/// (newest first; stale, duplicate and reordered samples never reach it).
class Monitor {
 public:
  virtual ~Monitor() = default;
  [[nodiscard]] virtual const char* name() const noexcept = 0;
  /// The cell this Monitor's decisions are computed for; the runtime heartbeats only a
  /// controller that publishes the same fingerprint. Default: none (no check).
  [[nodiscard]] virtual GuardedCell guarded_cell() const { return {}; }
  /// Per-sample path: noexcept, no heap, bounded. now_ns: PC CLOCK_MONOTONIC.
  [[nodiscard]] virtual Actions on_state(const wire::RobotState& state,
                                         const link::LinkStats& stats,
                                         std::int64_t now_ns) noexcept = 0;
  /// After the decision of a sample (not on the decision path): what the Monitor predicted and
  /// decided, for the diagnostics topic. noexcept, no heap. False: nothing to publish (default).
  [[nodiscard]] virtual bool diagnostics(const wire::RobotState& /*state*/,
                                         const Actions& /*actions*/,
                                         wire::Diagnostics& /*out*/) const noexcept {
    return false;
  }
  /// The diagnostics of a sample as published (after its decision and requests, not on the
  /// decision path): a Monitor with a trace keeps what viewers drew. noexcept, no heap.
  virtual void on_diagnostics(const wire::Diagnostics& /*published*/) noexcept {}
  /// Called before a motion instruction leaves the PC; the default allows everything.
  [[nodiscard]] virtual MotionVerdict check_motion(const wire::MotionInstruction&,
                                                   const wire::RobotState& /*latest*/) noexcept {
    return {};
  }
  /// At exit, before the report (not real-time): flush what the Monitor keeps (e.g. a trace).
  virtual void at_exit() {}
  /// At exit (not real-time): add the Monitor's own fields to the watchdog's JSON report.
  virtual void write_report(nlohmann::json& /*report*/) const {}
  /// No new state for this long is the frozen-controller alarm (params), ns; 0: the runtime's
  /// default (or its --frozen-after-ms).
  [[nodiscard]] virtual std::int64_t frozen_after_ns() const noexcept { return 0; }
};

enum class MonitorError : std::uint8_t { BadArgument = 0, LoadFailed = 1 };
const char* to_string(MonitorError e) noexcept;

/// Builds the Monitor that vigil-watchdog runs, from the command-line arguments vigil-watchdog
/// did not consume itself (e.g. a cell or parameter file). Unknown arguments are an error that
/// names them. Defined in hostlink/watchdog/src/monitor_factory.cpp (the collision logic takes
/// that file over); without any argument it may return a Monitor that never acts.
[[nodiscard]] Result<std::unique_ptr<Monitor>, Error<MonitorError>> make_monitor(
    std::span<const std::string> args);
/// Usage lines for the arguments make_monitor understands (for --help).
const char* monitor_usage() noexcept;

}  // namespace vigil::watchdog
