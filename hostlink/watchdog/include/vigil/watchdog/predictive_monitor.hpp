// The predictive collision monitor (paper section III): per state sample, predict the motion
// (AUTO: the firmware's motion code; MANUAL: eq. 1/2 identification), sweep the predicted
// path through the scene and decide feedback, monitor speed and e-stop.
#pragma once

#include <array>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "vigil/cell/cell_model.hpp"
#include "vigil/core/histogram.hpp"
#include "vigil/geometry/scene.hpp"
#include "vigil/watchdog/auto_predictor.hpp"
#include "vigil/watchdog/clearance_oracle.hpp"
#include "vigil/watchdog/decision.hpp"
#include "vigil/watchdog/horizon.hpp"
#include "vigil/watchdog/jog_identifier.hpp"
#include "vigil/watchdog/link_health.hpp"
#include "vigil/watchdog/monitor.hpp"
#include "vigil/watchdog/swept_check.hpp"
#include "vigil/watchdog/watchdog_params.hpp"

namespace vigil::watchdog {

/// What the last sample did (tests, traces).
struct MonitorTrace {
  OperatingMode mode = OperatingMode::Manual;
  JogModel jog_model = JogModel::Unknown;
  Horizon horizon;
  std::size_t path_points = 0;
  std::size_t queries = 0;
  DecisionDetail detail;
  Decision decision;
  Scalar stop_distance = 0.0;
  LinkHealthEstimate link;  ///< the link estimate behind the horizon
};

/// One row of the watchdog trace (--trace FILE): what one state sample predicted and did.
struct TraceRow {
  std::uint64_t cycle = 0;  ///< controller cycle of the sample (time = cycle * period)
  std::uint32_t seq = 0;
  OperatingMode mode = OperatingMode::Manual;
  JogModel jog_model = JogModel::Unknown;
  bool next_move = false;  ///< the first violation lies in the next move (its units)
  Scalar reaction_s = 0.0;
  Scalar stop_s = 0.0;
  std::uint16_t path_points = 0;
  std::uint16_t queries = 0;
  Scalar now_clearance_m = kNoViolation;      ///< smallest clearance at the first path point
  Scalar min_predicted_m = kNoViolation;      ///< smallest predicted clearance, any pair
  Scalar closing_predicted_m = kNoViolation;  ///< smallest predicted clearance of a closing pair
  int worst_pair = -1;
  Cause cause = Cause::None;  ///< DecisionDetail::cause
  int cause_pair = -1;
  bool budget_exhausted = false;                ///< the query budget left a segment unproven
  Scalar distance_to_violation = kNoViolation;  ///< path units (kNoViolation: none ahead)
  Scalar stop_distance = 0.0;                   ///< same units
  std::uint8_t beep_level = 0;
  bool estop = false;
  bool set_speed = false;
  Scalar speed_pct = 100.0;
  std::int64_t query_ns = 0;
  LinkHealthEstimate link;      ///< the measured bursts and RTT tail behind the horizon
  int retry_periods = 0;        ///< periods the horizon allowed for lost packets
  bool horizon_capped = false;  ///< the burst needed more than the cap: fail safe
  /// Filled after the decision from the sample's published diagnostics (on_diagnostics): what
  /// vigil-view draws live, for its replay. path_count 0 and pairs -1 until then.
  std::int16_t decision_pair = -1;  ///< the diagnostics' `worst` (cause pair, else worst pair)
  float decision_now_m = 0.0F, decision_predicted_m = 0.0F;
  std::int16_t closest_pair = -1;  ///< the pair nearest its d_low now
  float closest_now_m = 0.0F, closest_predicted_m = 0.0F;
  std::uint8_t path_count = 0;  ///< predicted tool points kept (decimated)
  std::array<std::array<float, 3>, kWatchdogTracePathPoints> path_tool_m{};  ///< world, m
};

/// Why the watchdog trace (enable_trace) was not written.
enum class TraceError : std::uint8_t { CannotOpen = 0, WriteFailed = 1 };
[[nodiscard]] const char* to_string(TraceError e) noexcept;

class PredictiveMonitor final : public Monitor {
 public:
  /// The monitor queries `oracle` (normally a SceneOracle over the cell's Scene, with the
  /// params' thresholds applied); both must outlive it. Not real-time (allocates once).
  PredictiveMonitor(const cell::CellModel& cell, const WatchdogParams& params,
                    ClearanceOracle& oracle);

  [[nodiscard]] const char* name() const noexcept override { return "predictive"; }
  [[nodiscard]] Actions on_state(const wire::RobotState& state, const link::LinkStats& stats,
                                 std::int64_t now_ns) noexcept override;
  /// Pre-motion check (semi-automatic mode): the instruction's whole path, swept.
  [[nodiscard]] MotionVerdict check_motion(const wire::MotionInstruction& instruction,
                                           const wire::RobotState& latest) noexcept override;
  /// The last sample's path (tool point and joints per point), pairs, decision and cause.
  [[nodiscard]] bool diagnostics(const wire::RobotState& state, const Actions& actions,
                                 wire::Diagnostics& out) const noexcept override;
  /// Keeps the published diagnostics' path and pairs in the sample's trace row (after the
  /// decision; a copy of at most kWatchdogTracePathPoints points, no heap).
  void on_diagnostics(const wire::Diagnostics& published) noexcept override;
  void at_exit() override;  ///< writes the trace (enable_trace)
  void write_report(nlohmann::json& report) const override;
  [[nodiscard]] std::int64_t frozen_after_ns() const noexcept override {
    return params_.frozen_after_ns;
  }

  [[nodiscard]] const MonitorTrace& last() const noexcept { return trace_; }
  /// Keeps a row per state sample (up to kMaxWatchdogTraceRows, reserved here) and writes
  /// them as CSV to `file` at exit (at_exit()). Not real-time (allocates once).
  void enable_trace(const std::filesystem::path& file);
  [[nodiscard]] std::span<const TraceRow> trace_rows() const noexcept { return trace_rows_; }
  /// Writes the trace CSV; the error names the file.
  [[nodiscard]] Status<Error<TraceError>> write_trace() const;
  [[nodiscard]] const Decider& decider() const noexcept { return decider_; }
  [[nodiscard]] const LatencyHistogram& query_time() const noexcept { return query_ns_; }
  [[nodiscard]] const LinkHealth& link_health() const noexcept { return link_health_; }
  [[nodiscard]] Scalar min_predicted_clearance_m() const noexcept { return min_predicted_m_; }
  [[nodiscard]] const SweptResult& last_sweep() const noexcept { return swept_; }
  /// Checks a move from q_start offline (vigil-check program). verdict.reason as above.
  [[nodiscard]] MotionVerdict check_move(const wire::Move& move, const JointArray& q_start,
                                         JointArray* q_end = nullptr) noexcept;

 private:
  // The steps of on_state(): the link figures the horizon widens with (resets the jog model
  // on a mode change or a controller restart), the decision's context in the units of the
  // move where the first violation lies, the Actions, and the capped-horizon fail safe.
  LinkTiming observe_link(const wire::RobotState& st, const link::LinkStats& stats,
                          std::int64_t now_ns) noexcept;
  MotionContext decision_context(const wire::RobotState& st, bool manual, std::int64_t now_ns,
                                 bool& in_next) const noexcept;
  Actions to_actions(const wire::RobotState& st, const Decision& d, bool manual) noexcept;
  void apply_horizon_cap(const wire::RobotState& st, bool manual, Actions& a) noexcept;
  void describe(Actions& a) const noexcept;
  void predict_manual(const wire::RobotState& st, const Horizon& h) noexcept;
  [[nodiscard]] Scalar margin_units(const motion::MoveState& move) const noexcept;
  void predict_auto(const wire::RobotState& st, const LinkTiming& timing) noexcept;

  const cell::CellModel& cell_;
  WatchdogParams params_;
  ClearanceOracle& oracle_;
  SweptChecker checker_;
  SweptChecker premotion_checker_;  ///< whole-move check: deeper, larger budget
  JogIdentifier jog_;
  AutoPredictor auto_;
  Decider decider_;
  PredictedPath path_;
  SweptResult swept_;
  MonitorTrace trace_;
  LatencyHistogram query_ns_;
  Scalar min_predicted_m_ = std::numeric_limits<Scalar>::infinity();
  std::uint64_t samples_ = 0;
  std::int64_t last_controller_ns_ = 0;
  bool have_mode_ = false;
  wire::Mode last_mode_ = wire::Mode::Auto;
  std::uint64_t motion_checks_ = 0, motion_refused_ = 0;
  std::uint64_t unproven_samples_ = 0;  ///< samples whose query budget left a segment unproven
  LinkHealth link_health_;
  std::uint64_t widened_samples_ = 0;  ///< samples whose horizon allowed more than retry_periods
  std::uint64_t capped_samples_ = 0;   ///< samples whose measured burst exceeded max_retry_periods
  int max_retry_used_ = 0;
  bool link_halt_ = false;  ///< AUTO halted by the capped horizon, not yet released
  std::int64_t rtt_tail_max_ns_ = -1;
  std::filesystem::path trace_file_;
  std::vector<TraceRow> trace_rows_;  ///< reserved once; never grows past its capacity
  std::uint64_t trace_dropped_ = 0;
  bool trace_written_ = false;
  std::string trace_error_;
  void record_trace(const wire::RobotState& st, const MotionContext& ctx, bool in_next,
                    std::int64_t query_ns) noexcept;
};

/// Builds the monitor from a cell folder and a params file: loads the cell, the Scene, applies
/// the pair thresholds. Errors name the file and field.
struct PredictiveSetup {
  std::unique_ptr<cell::CellModel> cell;
  std::unique_ptr<geometry::Scene> scene;
  std::unique_ptr<ClearanceOracle> oracle;
  std::unique_ptr<PredictiveMonitor> monitor;
};
[[nodiscard]] Result<PredictiveSetup, Error<MonitorError>> make_predictive(
    const std::filesystem::path& cell_dir, const std::filesystem::path& params_file);

}  // namespace vigil::watchdog
