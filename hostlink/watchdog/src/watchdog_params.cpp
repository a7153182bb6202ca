// Parser of the `watchdog:` section (strict) and of the controller limits (read only).
#include "vigil/watchdog/watchdog_params.hpp"

#include <algorithm>
#include <cmath>

namespace vigil::watchdog {
namespace {

using config::ConfigError;
using config::Range;
using config::Reader;

std::int64_t ms_to_ns(double ms) { return static_cast<std::int64_t>(std::llround(ms * 1e6)); }

void read_controller_limits(Reader& root, const cell::CellModel& cell, ControllerLimits& c) {
  // Same defaults and keys as the emulator (sim_controller/src/params.cpp); the emulator's
  // parser is the one that validates this section strictly.
  Reader s = root.section("controller");
  const std::size_t dof = std::min<std::size_t>(cell.tree.dof ? cell.tree.dof : 7, kMaxJoints);
  c.cycle_ns = ms_to_ns(s.number("cycle_ms", 16.0, {1.0, 1000.0, "ms"}));
  JointArray qd{}, qdd{};
  for (std::size_t j = 0; j < dof; ++j) {
    qd[j] = deg2rad(90.0);
    for (const auto& tj : cell.tree.joints) {
      if (tj.q_index == static_cast<int>(j) && tj.velocity_limit > 0.0) qd[j] = tj.velocity_limit;
    }
    if (j < kArmJoints && cell.arm.qd_max[j] > 0.0) qd[j] = cell.arm.qd_max[j];
    qdd[j] = 4.0 * qd[j];
  }
  auto joint_list = [&](const char* key, const Range& range, JointArray& out) {
    std::vector<double> fb;
    for (std::size_t j = 0; j < dof; ++j) fb.push_back(rad2deg(out[j]));
    const auto v = s.numbers(key, dof, dof, range, fb);
    for (std::size_t j = 0; j < v.size() && j < dof; ++j) out[j] = deg2rad(v[j]);
  };
  joint_list("joint_speed_max_deg_s", {0.1, 3600.0, "deg/s"}, qd);
  joint_list("joint_accel_max_deg_s2", {1.0, 100000.0, "deg/s^2"}, qdd);
  motion::MotionLimits& m = c.motion;
  m.dof = dof;
  m.table_index = cell.table_q_index;
  m.qd_max_rad_s = qd;
  m.qdd_max_rad_s2 = qdd;
  m.linear_speed_max_m_s = s.number("linear_speed_max_mm_s", 1000.0, {1.0, 5000.0, "mm/s"}) * 1e-3;
  m.linear_accel_max_m_s2 = s.number("linear_accel_max_mm_s2", 4000.0, {10.0, 100000.0, "mm/s^2"}) * 1e-3;
  m.angular_speed_max_rad_s = deg2rad(s.number("angular_speed_max_deg_s", 180.0, {1.0, 2000.0, "deg/s"}));
  m.angular_accel_max_rad_s2 = deg2rad(s.number("angular_accel_max_deg_s2", 720.0, {1.0, 100000.0, "deg/s^2"}));
  m.max_joint_step_rad = deg2rad(s.number("ik_max_joint_step_deg", 11.5, {0.1, 90.0, "deg"}));
  const double estop_pct = s.number("estop_decel_pct", 100.0, {1.0, 100.0, "%"});
  m.stop_decel_pct = estop_pct;
  const double jog_pct = s.number("jog_joint_speed_pct", 25.0, {0.1, 100.0, "%"});
  const double jog_accel_pct = s.number("jog_accel_pct", 50.0, {0.1, 100.0, "%"});
  c.jog.tcp_speed_m_s = s.number("jog_tool_speed_cap_mm_s", 250.0, {1.0, 250.0, "mm/s"}) * 1e-3;
  c.jog.angular_speed_rad_s = deg2rad(s.number("jog_angular_speed_max_deg_s", 28.6, {0.1, 360.0, "deg/s"}));
  for (std::size_t j = 0; j < dof; ++j) {
    c.jog.joint_speed_rad_s[j] = jog_pct / 100.0 * qd[j];
    c.joint_stop_decel_rad_s2[j] = std::max(estop_pct, jog_accel_pct) / 100.0 * qdd[j];
  }
  c.linear_stop_decel_m_s2 = std::max(estop_pct, jog_accel_pct) / 100.0 * m.linear_accel_max_m_s2;
  c.angular_stop_decel_rad_s2 = std::max(estop_pct, jog_accel_pct) / 100.0 * m.angular_accel_max_rad_s2;
  c.monitor_slew_pct_per_s = s.number("monitor_speed_slew_pct_s", 100.0, {1.0, 10000.0, "%/s"});
  // The heartbeat scale's ramps (same keys and ranges as the emulator's heartbeat: section).
  Reader h = root.section("heartbeat");
  c.hb_ramp_down_per_s = h.number("ramp_down_per_s", 4.0, {0.01, 1000.0, "1/s"});
  c.hb_ramp_up_per_s = h.number("ramp_up_per_s", 1.0, {0.01, 1000.0, "1/s"});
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
    if (t.d_high_m < t.d_low_m) e.fail("d_high_mm", ConfigError::InvalidValue, "d_high_mm must be >= d_low_mm");
    for (const auto* name : {&t.link_a, &t.link_b}) {
      if (!name->empty() && cell.link_index(*name) < 0)
        e.fail(name == &t.link_a ? "a" : "b", ConfigError::InvalidValue, "no link '" + *name + "' in the cell");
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
  // Frozen-controller alarm: no new state for this long (default 3 state periods + 50 ms).
  const double frozen_default_ms = 3.0 * static_cast<double>(p.horizon.watchdog_period_ns) / 1e6 + 50.0;
  p.frozen_after_ns = ms_to_ns(w.number("frozen_after_ms", frozen_default_ms, {1.0, 60000.0, "ms"}));

  Reader sw = w.section("swept");
  p.swept.max_depth = static_cast<std::size_t>(sw.integer("max_depth", 6, {0, static_cast<double>(kMaxSweepDepth)}));
  p.swept.max_queries = static_cast<std::size_t>(sw.integer("max_queries", 96, {1, 10000}));

  Reader d = w.section("decision");
  p.decision.closer_epsilon_m = d.number("closer_epsilon_mm", 1.0, {0.0, 100.0, "mm"}) * 1e-3;
  p.swept.closer_epsilon_m = p.decision.closer_epsilon_m;
  p.decision.beep_hold_ns = ms_to_ns(d.number("beep_hold_ms", 400.0, {0.0, 60000.0, "ms"}));
  p.decision.beep_leave_band_m = d.number("beep_leave_band_mm", 3.0, {0.0, 100.0, "mm"}) * 1e-3;
  p.decision.speed_hold_ns = ms_to_ns(d.number("speed_hold_ms", 500.0, {0.0, 60000.0, "ms"}));
  p.decision.speed_release_pct_per_s = d.number("speed_release_pct_s", 50.0, {0.1, 10000.0, "%/s"});
  p.decision.speed_min_step_pct = d.number("speed_min_step_pct", 2.0, {0.0, 50.0, "%"});

  Reader j = w.section("jog");
  p.jog.window = static_cast<std::size_t>(j.integer("window", 12, {4, static_cast<double>(kMaxFitWindow)}));
  p.jog.min_samples = static_cast<std::size_t>(j.integer("min_samples", 5, {3, static_cast<double>(kMaxFitWindow)}));
  if (p.jog.min_samples > p.jog.window) j.fail("min_samples", ConfigError::InvalidValue, "min_samples must be <= window");
  p.jog.speed_window = static_cast<std::size_t>(j.integer("speed_window", 6, {3, static_cast<double>(kMaxFitWindow)}));
  p.jog.huber_m = j.number("huber_mm", 0.4, {0.001, 100.0, "mm"}) * 1e-3;
  p.jog.rotation_length_m = j.number("rotation_length_mm", 100.0, {1.0, 10000.0, "mm"}) * 1e-3;
  p.jog.table_length_m = j.number("table_length_mm", 300.0, {1.0, 10000.0, "mm"}) * 1e-3;
  p.jog.standstill_travel_m = j.number("standstill_travel_mm", 1.5, {0.0, 100.0, "mm"}) * 1e-3;
  p.jog.standstill_speed_m_s = j.number("standstill_speed_mm_s", 5.0, {0.0, 1000.0, "mm/s"}) * 1e-3;
  p.jog.cartesian_bias = j.number("cartesian_bias", 1.15, {0.5, 5.0});
  p.jog.dof = std::min<std::size_t>(cell.tree.dof ? cell.tree.dof : 7, 7);
}

/// `strict` and `limits` are two parses of the same text: the first reads `watchdog:` and
/// must consume every key of it; the second only reads the controller limits (its other keys
/// are the emulator's, validated by the emulator's own strict parser).
config::ConfigResult<WatchdogParams> finish(config::ConfigResult<Reader> strict,
                                            config::ConfigResult<Reader> limits,
                                            const cell::CellModel& cell) {
  if (!strict) return strict.error();
  if (!limits) return limits.error();
  Reader root = std::move(strict.value());
  WatchdogParams p;
  read_watchdog(root, cell, p);
  root.skip_known_sections();
  auto st = root.finish();
  if (!st) return st.error();
  Reader other = std::move(limits.value());
  read_controller_limits(other, cell, p.controller);
  if (other.failed()) {
    auto e = other.finish();
    if (!e) return e.error();
  }
  return p;
}

}  // namespace

config::ConfigResult<WatchdogParams> load_watchdog_params(const std::filesystem::path& file,
                                                          const cell::CellModel& cell) {
  return finish(Reader::from_file(file), Reader::from_file(file), cell);
}

config::ConfigResult<WatchdogParams> load_watchdog_params_text(const std::string& text,
                                                               const std::string& origin,
                                                               const cell::CellModel& cell) {
  return finish(Reader::from_string(text, origin), Reader::from_string(text, origin), cell);
}

}  // namespace vigil::watchdog
