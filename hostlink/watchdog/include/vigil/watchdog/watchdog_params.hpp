// The `watchdog:` section of params.yaml (docs/watchdog.md), plus the controller limits the
// predictor must share with the firmware (read from the same file's `controller:` section).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "vigil/cell/cell_model.hpp"
#include "vigil/config/reader.hpp"
#include "vigil/motion/move.hpp"
#include "vigil/watchdog/decision.hpp"
#include "vigil/watchdog/horizon.hpp"
#include "vigil/watchdog/jog_identifier.hpp"
#include "vigil/watchdog/swept_check.hpp"

namespace vigil::watchdog {

/// Thresholds of all pairs between two links (either order).
struct PairThreshold {
  std::string link_a, link_b;
  Scalar d_low_m = 0.010, d_high_m = 0.050;
};

/// The controller's motion limits as the predictor needs them (same keys as the emulator).
struct ControllerLimits {
  std::int64_t cycle_ns = 16'000'000;
  motion::MotionLimits motion;           ///< for motion::plan when reconstructing AUTO moves
  JogLimits jog;                         ///< jog speed caps at pendant 100 %
  JointArray joint_stop_decel_rad_s2{};  ///< e-stop decel per joint (estop_decel_pct of the limits)
  Scalar linear_stop_decel_m_s2 = 4.0;
  Scalar angular_stop_decel_rad_s2 = 12.0;
  Scalar monitor_slew_pct_per_s = 100.0;
  Scalar hb_ramp_down_per_s = 4.0;  ///< heartbeat scale ramps (params `heartbeat:`)
  Scalar hb_ramp_up_per_s = 1.0;
};

struct WatchdogParams {
  Scalar default_d_low_m = 0.010;
  Scalar default_d_high_m = 0.050;
  std::vector<PairThreshold> pairs;
  DecisionConfig decision;
  HorizonConfig horizon;
  SweptConfig swept;
  JogFitConfig jog;
  ControllerLimits controller;
  Scalar stop_margin_m = 0.005;    ///< kept before d_low on top of the stopping distance
  Scalar brake_factor = 0.8;       ///< the predictor assumes this fraction of the stop decel
  Scalar slow_decel_factor = 0.5;  ///< speed law: fraction of the achievable path decel
  Scalar path_step_s = 0.032;      ///< spacing of predicted poses (before refinement)
  std::int64_t frozen_after_ns = 146'000'000;  ///< no new state this long: frozen-controller alarm
};

/// Reads `watchdog:` and the controller's sections (`controller`, `heartbeat`, `noise`,
/// `native_obstacles`, `link`, through common/params, the reader vigil-controller uses) in one
/// strict parse: unknown keys and out-of-range values are errors naming file:line, exactly as
/// in vigil-controller. Absent sections give the defaults. Arm limits come from the cell.
config::ConfigResult<WatchdogParams> load_watchdog_params(const std::filesystem::path& file,
                                                          const cell::CellModel& cell);
config::ConfigResult<WatchdogParams> load_watchdog_params_text(const std::string& text,
                                                               const std::string& origin,
                                                               const cell::CellModel& cell);

}  // namespace vigil::watchdog
