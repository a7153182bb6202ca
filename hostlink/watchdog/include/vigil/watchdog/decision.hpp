// From swept clearances to graded actions: eq. 5, "heading closer", stopping-distance speed
// law, e-stop, hysteresis. Pure logic in path units; the predictors supply the units.
#pragma once

#include <cstdint>

#include "vigil/core/types.hpp"
#include "vigil/watchdog/cause.hpp"
#include "vigil/watchdog/swept_check.hpp"

namespace vigil::watchdog {

/// Eq. 5 of the paper: 0 below d_low, 1 above d_high, sin(pi/2 * x)^gamma in between with
/// x = (d - d_low) / (d_high - d_low). (The paper prints "* pi"; that would fall back to 0 at
/// d_high. pi/2 is the reading that makes f_C rise monotonically from 0 to 1.) Never NaN.
[[nodiscard]] Scalar constraint_fc(Scalar d_m, Scalar d_low_m, Scalar d_high_m,
                                   Scalar gamma) noexcept;

/// Pendant beep level 0..10 for a predicted clearance: round-up of 10 * (1 - f_C).
[[nodiscard]] std::uint8_t beep_level_for(Scalar d_m, Scalar d_low_m, Scalar d_high_m,
                                          Scalar gamma) noexcept;

/// Largest speed v (path units/s) that still stops within `distance` when the reaction takes
/// reaction_s at constant speed and braking then runs at `decel`: v t + v^2 / (2 a) <= D.
[[nodiscard]] Scalar stoppable_speed(Scalar distance, Scalar reaction_s, Scalar decel) noexcept;

/// Stopping distance from speed v: v * reaction_s + v^2 / (2 decel).
[[nodiscard]] Scalar stopping_distance(Scalar v, Scalar reaction_s, Scalar decel) noexcept;

enum class OperatingMode : std::uint8_t { Manual = 0, Auto = 1 };

/// Thresholds and timings of the decision (params.yaml `watchdog:`).
struct DecisionConfig {
  Scalar gamma_c = 1.0;              ///< eq. 5 exponent
  Scalar closer_epsilon_m = 1.0e-3;  ///< predicted decrease below this is noise, not approach
  std::int64_t beep_hold_ns = 400'000'000;  ///< a beep level is held this long before it may fall
  Scalar beep_leave_band_m = 0.003;         ///< to lower the level, clearance must clear it by this
  std::int64_t speed_hold_ns = 500'000'000;  ///< a speed reduction is held this long
  Scalar speed_release_pct_per_s = 50.0;     ///< then it rises at most this fast
  Scalar speed_min_step_pct = 2.0;           ///< do not send changes smaller than this
  std::uint16_t message_warning = 101;       ///< pendant message codes
  std::uint16_t message_slowdown = 102;
  std::uint16_t message_estop = 103;
  std::uint16_t message_query_failed = 104;
};

/// What the predictor knows about the motion, in the path units of the swept path.
struct MotionContext {
  OperatingMode mode = OperatingMode::Manual;
  std::int64_t now_ns = 0;
  Scalar speed = 0.0;          ///< current path speed, units/s
  Scalar reaction_s = 0.0;     ///< horizon without braking (latency, periods, cycle, margin)
  Scalar estop_decel = 1.0;    ///< path decel of an e-stop, units/s^2
  Scalar stop_distance = 0.0;  ///< path distance an e-stop sent now needs (reaction + braking)
  Scalar margin = 0.0;         ///< extra path distance kept before a d_low violation
  Scalar sigma_origin = 0.0;   ///< sigma of the swept path where these units start (next move)
  // AUTO only:
  Scalar slow_decel = 1.0;         ///< path decel a monitor-speed reduction achieves, units/s^2
  Scalar speed_per_pct = 0.0;      ///< cruise path speed per % of monitor speed (0: unknown)
  Scalar monitor_pct = 100.0;      ///< effective monitor speed now
  Scalar monitor_cmd_pct = 100.0;  ///< last accepted monitor speed request
  bool estop_latched = false;
};

/// Why the decision did what it did (for traces and tests).
struct DecisionDetail {
  bool heading_closer = false;
  bool violation_ahead = false;
  int worst_pair = -1;                          ///< pair driving the beep level
  Scalar predicted_clearance_m = kNoViolation;  ///< smallest predicted clearance of a closing pair
  Scalar distance_to_violation = kNoViolation;  ///< path units
  Scalar allowed_speed = kNoViolation;          ///< path units/s
  std::uint8_t raw_beep = 0;
  /// Why the e-stop (if any) or else the slow-down point ahead: a predicted violation, a
  /// segment the budget left unproven, or a failed query; None when neither.
  Cause cause = Cause::None;
  int cause_pair = -1;  ///< the pair behind `cause` (-1: none / query failed)
};

/// The decision for one sample (the monitor turns it into watchdog Actions).
struct Decision {
  std::uint8_t beep_level = 0;  ///< 0 silent .. 10 continuous
  std::uint16_t message_code = 0;
  bool set_monitor_speed = false;  ///< AUTO only
  Scalar monitor_speed_pct = 100.0;
  bool estop = false;
  bool slowing = false;  ///< a monitor-speed reduction of ours is in force
};

/// What one swept result says before any hysteresis: the raw beep level, the cause and the
/// point ahead (in `detail`), and whether to stop now.
struct SweepAssessment {
  bool estop = false;  ///< a failed query, a closing pair inside d_low, or d_low within reach
  DecisionDetail detail;
  int inside_pair = -1;  ///< a pair already inside d_low and still closing
  Cause inside_cause = Cause::None;
};

/// First step of a decision, pure: which pairs head closer (eq. 5 on their predicted
/// clearance gives the raw beep), the earliest violation or unproven segment ahead, and the
/// e-stop when d_low is reached within ctx.stop_distance + ctx.margin or a closing pair is
/// already inside it. A failed query (swept.ok false) is an e-stop at level 10.
[[nodiscard]] SweepAssessment assess_sweep(const SweptResult& swept, const ClearanceOracle& oracle,
                                           const MotionContext& ctx,
                                           const DecisionConfig& config) noexcept;

/// Stateful decider (hysteresis). noexcept, no heap. While the state shows the e-stop latched
/// it requests no monitor speed (its slow-down state is kept for after the release).
class Decider {
 public:
  explicit Decider(const DecisionConfig& config = {}) noexcept : config_(config) {}
  void reset() noexcept;

  /// Actions for one sample. `swept` must come from the same path as `ctx`. Three steps:
  /// assess_sweep, the beep level's hysteresis, and in AUTO the speed law.
  [[nodiscard]] Decision decide(const SweptResult& swept, const ClearanceOracle& oracle,
                                const MotionContext& ctx,
                                DecisionDetail* detail = nullptr) noexcept;

  [[nodiscard]] const DecisionConfig& config() const noexcept { return config_; }
  // Counters for the report.
  [[nodiscard]] std::uint64_t warnings() const noexcept { return warnings_; }
  [[nodiscard]] std::uint64_t speed_requests() const noexcept { return speed_requests_; }
  [[nodiscard]] std::uint64_t estops() const noexcept { return estops_; }
  [[nodiscard]] std::uint64_t query_failures() const noexcept { return query_failures_; }

 private:
  /// Beep level: rises at once, falls only after beep_hold_ns and by beep_leave_band_m; 10
  /// on an e-stop. Sets out.beep_level and the warning message.
  void step_beep(const SweepAssessment& a, bool swept_ok, const ClearanceOracle& oracle,
                 std::int64_t now, Decision& out) noexcept;
  /// AUTO speed law: the stoppable speed before the violation ahead, held, then released at
  /// speed_release_pct_per_s; requests only changes of speed_min_step_pct or more.
  void step_speed(const MotionContext& ctx, Scalar dt_s, DecisionDetail& d, Decision& out) noexcept;

  DecisionConfig config_;
  std::uint8_t beep_ = 0;
  std::int64_t beep_since_ns_ = 0;
  bool speed_active_ = false;    ///< a reduction of ours is in force
  Scalar speed_pct_ = 100.0;     ///< our current target (internal, ramped)
  Scalar sent_pct_ = 100.0;      ///< last value sent
  Scalar baseline_pct_ = 100.0;  ///< the operator's monitor speed before we intervened
  std::int64_t speed_since_ns_ = 0;
  std::int64_t last_ns_ = 0;
  bool estop_ = false;
  bool warned_ = false;
  std::uint64_t warnings_ = 0, speed_requests_ = 0, estops_ = 0, query_failures_ = 0;
};

}  // namespace vigil::watchdog
