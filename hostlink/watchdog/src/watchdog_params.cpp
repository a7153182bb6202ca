// Parser of the `watchdog:` section (strict) and of the controller limits (read only).
#include "vigil/watchdog/watchdog_params.hpp"

#include <algorithm>
#include <cmath>

#include "vigil/motion/move_planning.hpp"
#include "vigil/params/controller_sections.hpp"
#include "vigil/watchdog/link_health.hpp"

namespace vigil::watchdog {
namespace {

using config::ConfigError;
using config::Range;
using config::Reader;

std::int64_t ms_to_ns(double ms) { return static_cast<std::int64_t>(std::llround(ms * 1e6)); }

/// The controller's limits, through the reader every executable shares (common/params): the
/// same keys, ranges and errors as vigil-controller, so a file is refused by both or neither.
void read_controller_limits(Reader& root, const cell::CellModel& cell, ControllerLimits& c) {
  const params::CellLimits limits = params::cell_limits(cell);
  const params::ControllerSections s = params::read_controller_sections(root, limits);
  const std::size_t dof = limits.dof;
  c.cycle_ns = s.cycle_ns;
  // The firmware maps its configuration with the same function (firmware::motion_limits).
  c.motion = motion::limits_of(s, dof, cell.table_q_index);
  const motion::MotionLimits& m = c.motion;
  c.jog.tcp_speed_m_s = s.jog_tool_speed_cap_m_s;
  c.jog.angular_speed_rad_s = s.jog_angular_speed_max_rad_s;
  const double stop_pct = std::max(s.estop_decel_pct, s.jog_accel_pct);
  for (std::size_t j = 0; j < dof; ++j) {
    c.jog.joint_speed_rad_s[j] = s.jog_joint_speed_pct / 100.0 * s.qd_max_rad_s[j];
    c.joint_stop_decel_rad_s2[j] = stop_pct / 100.0 * s.qdd_max_rad_s2[j];
  }
  c.linear_stop_decel_m_s2 = stop_pct / 100.0 * m.linear_accel_max_m_s2;
  c.angular_stop_decel_rad_s2 = stop_pct / 100.0 * m.angular_accel_max_rad_s2;
  c.monitor_slew_pct_per_s = s.monitor_speed_slew_pct_per_s;
  c.hb_ramp_down_per_s = s.heartbeat_ramp_down_per_s;
  c.hb_ramp_up_per_s = s.heartbeat_ramp_up_per_s;
}

void read_watchdog(Reader& root, const cell::CellModel& cell, WatchdogParams& p) {
  Reader w = root.section("watchdog");
  p.default_d_low_m = w.number("d_low_mm", 10.0, {0.0, 1000.0, "mm"}) * 1e-3;
  p.default_d_high_m = w.number("d_high_mm", 50.0, {0.0, 1000.0, "mm"}) * 1e-3;
  if (p.default_d_high_m < p.default_d_low_m)
    w.fail("d_high_mm", ConfigError::InvalidValue, "d_high_mm must be >= d_low_mm");
  p.decision.gamma_c = w.number("gamma_c", 1.0, {0.05, 20.0});
  for (Reader& e : w.list("pairs", 0, kMaxPairs)) {
    PairThreshold t;
    t.link_a = e.text("a", "", true);
    t.link_b = e.text("b", "", true);
    t.d_low_m = e.number("d_low_mm", 10.0, {0.0, 1000.0, "mm"}, true) * 1e-3;
    t.d_high_m = e.number("d_high_mm", 50.0, {0.0, 1000.0, "mm"}, true) * 1e-3;
    if (t.d_high_m < t.d_low_m)
      e.fail("d_high_mm", ConfigError::InvalidValue, "d_high_mm must be >= d_low_mm");
    for (const auto* name : {&t.link_a, &t.link_b}) {
      if (!name->empty() && cell.link_index(*name) < 0)
        e.fail(name == &t.link_a ? "a" : "b", ConfigError::InvalidValue,
               "no link '" + *name + "' in the cell");
    }
    p.pairs.push_back(t);
  }
  p.stop_margin_m = w.number("stop_margin_mm", 5.0, {0.0, 500.0, "mm"}) * 1e-3;
  p.brake_factor = w.number("brake_factor", 0.8, {0.1, 1.0});
  p.slow_decel_factor = w.number("slow_decel_factor", 0.5, {0.05, 1.0});
  p.path_step_s = w.number("path_step_ms", 32.0, {4.0, 200.0, "ms"}) * 1e-3;

  Reader h = w.section("horizon");
  p.horizon.default_rtt_ns = ms_to_ns(h.number("default_rtt_ms", 50.0, {0.0, 10000.0, "ms"}));
  p.horizon.watchdog_period_ns = ms_to_ns(h.number("period_ms", 32.0, {1.0, 1000.0, "ms"}));
  p.horizon.margin_s = h.number("margin_ms", 30.0, {0.0, 5000.0, "ms"}) * 1e-3;
  p.horizon.warn_lookahead_s = h.number("warn_lookahead_ms", 500.0, {0.0, 10000.0, "ms"}) * 1e-3;
  p.horizon.retry_periods = static_cast<int>(h.integer("retry_periods", 1, {0, 10}));
  // Adaptive horizon (docs/watchdog.md, "Horizon"): the measured burst widens it up to the cap.
  p.horizon.max_retry_periods = static_cast<int>(
      h.integer("max_retry_periods", 10, {1, static_cast<double>(kMaxRetryPeriods)}));
  if (p.horizon.max_retry_periods < p.horizon.retry_periods)
    h.fail("max_retry_periods", ConfigError::InvalidValue,
           "max_retry_periods must be >= retry_periods");
  p.horizon.burst_window_ns = ms_to_ns(h.number("burst_window_s", 10.0, {1.0, 30.0, "s"}) * 1e3);
  p.horizon.burst_decay_ns = ms_to_ns(h.number("burst_decay_ms", 1000.0, {100.0, 2000.0, "ms"}));
  // Frozen-controller alarm: no new state for this long (default 3 state periods + 50 ms).
  const double frozen_default_ms =
      3.0 * static_cast<double>(p.horizon.watchdog_period_ns) / 1e6 + 50.0;
  p.frozen_after_ns =
      ms_to_ns(w.number("frozen_after_ms", frozen_default_ms, {1.0, 60000.0, "ms"}));

  Reader sw = w.section("swept");
  p.swept.max_depth = static_cast<std::size_t>(
      sw.integer("max_depth", 6, {0, static_cast<double>(kMaxSweepDepth)}));
  p.swept.max_queries = static_cast<std::size_t>(sw.integer("max_queries", 96, {1, 10000}));

  Reader d = w.section("decision");
  p.decision.closer_epsilon_m = d.number("closer_epsilon_mm", 1.0, {0.0, 100.0, "mm"}) * 1e-3;
  p.swept.closer_epsilon_m = p.decision.closer_epsilon_m;
  p.swept.sample_band_m =
      p.decision.beep_leave_band_m;  // the beep's hysteresis looks that far above d_high
  p.decision.beep_hold_ns = ms_to_ns(d.number("beep_hold_ms", 400.0, {0.0, 60000.0, "ms"}));
  p.decision.beep_leave_band_m = d.number("beep_leave_band_mm", 3.0, {0.0, 100.0, "mm"}) * 1e-3;
  p.decision.speed_hold_ns = ms_to_ns(d.number("speed_hold_ms", 500.0, {0.0, 60000.0, "ms"}));
  p.decision.speed_release_pct_per_s = d.number("speed_release_pct_s", 50.0, {0.1, 10000.0, "%/s"});
  p.decision.speed_min_step_pct = d.number("speed_min_step_pct", 2.0, {0.0, 50.0, "%"});

  Reader j = w.section("jog");
  p.jog.window =
      static_cast<std::size_t>(j.integer("window", 12, {4, static_cast<double>(kMaxFitWindow)}));
  p.jog.min_samples = static_cast<std::size_t>(
      j.integer("min_samples", 5, {3, static_cast<double>(kMaxFitWindow)}));
  if (p.jog.min_samples > p.jog.window)
    j.fail("min_samples", ConfigError::InvalidValue, "min_samples must be <= window");
  p.jog.speed_window = static_cast<std::size_t>(
      j.integer("speed_window", 6, {3, static_cast<double>(kMaxFitWindow)}));
  p.jog.huber_m = j.number("huber_mm", 0.4, {0.001, 100.0, "mm"}) * 1e-3;
  p.jog.rotation_length_m = j.number("rotation_length_mm", 100.0, {1.0, 10000.0, "mm"}) * 1e-3;
  p.jog.table_length_m = j.number("table_length_mm", 300.0, {1.0, 10000.0, "mm"}) * 1e-3;
  p.jog.standstill_travel_m = j.number("standstill_travel_mm", 1.5, {0.0, 100.0, "mm"}) * 1e-3;
  p.jog.standstill_speed_m_s = j.number("standstill_speed_mm_s", 5.0, {0.0, 1000.0, "mm/s"}) * 1e-3;
  p.jog.cartesian_bias = j.number("cartesian_bias", 1.15, {0.5, 5.0});
  p.jog.dof = std::min<std::size_t>(cell.tree.dof ? cell.tree.dof : 7, 7);
}

/// One strict parse: `watchdog:` and the controller's sections, every key consumed.
config::ConfigResult<WatchdogParams> finish(config::ConfigResult<Reader> parsed,
                                            const cell::CellModel& cell) {
  if (!parsed) return parsed.error();
  Reader root = std::move(parsed.value());
  WatchdogParams p;
  read_controller_limits(root, cell, p.controller);
  read_watchdog(root, cell, p);
  root.skip_known_sections();
  auto st = root.finish();
  if (!st) return st.error();
  return p;
}

}  // namespace

config::ConfigResult<WatchdogParams> load_watchdog_params(const std::filesystem::path& file,
                                                          const cell::CellModel& cell) {
  return finish(Reader::from_file(file), cell);
}

config::ConfigResult<WatchdogParams> load_watchdog_params_text(const std::string& text,
                                                               const std::string& origin,
                                                               const cell::CellModel& cell) {
  return finish(Reader::from_string(text, origin), cell);
}

}  // namespace vigil::watchdog
