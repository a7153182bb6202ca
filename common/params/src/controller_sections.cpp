// The controller's sections of params.yaml: keys, units, defaults and ranges (docs/params.md).
#include "vigil/params/controller_sections.hpp"

#include <cmath>
#include <string_view>

#include "vigil/core/limits.hpp"

namespace vigil::params {

using config::ConfigError;
using config::Range;
using config::Reader;

namespace {

constexpr double kMsToNs = 1e6;

const kinematics::TreeJoint* tree_joint(const cell::CellModel& cell, std::size_t q) {
  for (const auto& j : cell.tree.joints) {
    if (j.q_index == static_cast<int>(q)) return &j;
  }
  return nullptr;
}

/// A per-joint list in degrees (or deg/s, deg/s^2) of exactly dof values.
void joint_list(Reader& r, std::string_view key, std::size_t dof, const Range& range,
                const JointArray& fallback_rad, JointArray& out_rad) {
  std::vector<double> fb;
  for (std::size_t j = 0; j < dof; ++j) fb.push_back(rad2deg(fallback_rad[j]));
  const auto v = r.numbers(key, dof, dof, range, fb);
  out_rad = fallback_rad;
  if (v.size() != dof) return;
  for (std::size_t j = 0; j < dof; ++j) out_rad[j] = deg2rad(v[j]);
}

void read_controller(Reader& root, const CellLimits& cell, ControllerSections& c) {
  Reader s = root.section("controller");
  const std::size_t dof = cell.dof;
  const double cycle_ms = s.number("cycle_ms", 16.0, {1.0, 1000.0, "ms"});
  c.cycle_ns = static_cast<std::int64_t>(std::llround(cycle_ms * kMsToNs));

  JointArray qdd_default{};
  for (std::size_t j = 0; j < dof; ++j)
    qdd_default[j] = 4.0 * cell.qd_limit_rad_s[j];  // full speed in 0.25 s
  joint_list(s, "joint_speed_max_deg_s", dof, {0.1, 3600.0, "deg/s"}, cell.qd_limit_rad_s,
             c.qd_max_rad_s);
  // A configured speed may be lower than the cell's limit, never higher.
  for (std::size_t j = 0; j < dof && !s.failed(); ++j) {
    if (c.qd_max_rad_s[j] > cell.qd_limit_rad_s[j] * (1.0 + 1e-9)) {
      s.fail("joint_speed_max_deg_s", ConfigError::OutOfRange,
             "joint " + std::to_string(j + 1) + ": " + std::to_string(rad2deg(c.qd_max_rad_s[j])) +
                 " deg/s exceeds the cell's limit of " +
                 std::to_string(rad2deg(cell.qd_limit_rad_s[j])) + " deg/s");
    }
  }
  joint_list(s, "joint_accel_max_deg_s2", dof, {1.0, 100000.0, "deg/s^2"}, qdd_default,
             c.qdd_max_rad_s2);

  c.linear_speed_max_m_s = s.number("linear_speed_max_mm_s", 1000.0, {1.0, 5000.0, "mm/s"}) * 1e-3;
  c.linear_accel_max_m_s2 =
      s.number("linear_accel_max_mm_s2", 4000.0, {10.0, 100000.0, "mm/s^2"}) * 1e-3;
  c.angular_speed_max_rad_s =
      deg2rad(s.number("angular_speed_max_deg_s", 180.0, {1.0, 2000.0, "deg/s"}));
  c.angular_accel_max_rad_s2 =
      deg2rad(s.number("angular_accel_max_deg_s2", 720.0, {1.0, 100000.0, "deg/s^2"}));
  c.ik_max_joint_step_rad = deg2rad(s.number("ik_max_joint_step_deg", 11.5, {0.1, 90.0, "deg"}));
  c.jog_tool_speed_cap_m_s =
      s.number("jog_tool_speed_cap_mm_s", 250.0, {1.0, 250.0, "mm/s"}) * 1e-3;
  c.jog_angular_speed_max_rad_s =
      deg2rad(s.number("jog_angular_speed_max_deg_s", 28.6, {0.1, 360.0, "deg/s"}));
  c.jog_joint_speed_pct = s.number("jog_joint_speed_pct", 25.0, {0.1, 100.0, "%"});
  c.jog_accel_pct = s.number("jog_accel_pct", 50.0, {0.1, 100.0, "%"});
  c.monitor_speed_slew_pct_per_s =
      s.number("monitor_speed_slew_pct_s", 100.0, {1.0, 10000.0, "%/s"});
  c.estop_decel_pct = s.number("estop_decel_pct", 100.0, {1.0, 100.0, "%"});
  c.standstill_rad_s = deg2rad(s.number("standstill_deg_s", 0.0057, {1e-6, 10.0, "deg/s"}));
  c.servo_bandwidth_hz = s.number("servo_bandwidth_hz", 0.0, {0.0, 1000.0, "Hz"});
  if (c.servo_bandwidth_hz > 0.0 && c.servo_bandwidth_hz < 0.1) {
    s.fail("servo_bandwidth_hz", ConfigError::OutOfRange,
           "use 0 (one-cycle lag) or at least 0.1 Hz");
  }

  joint_list(s, "initial_joints_deg", dof, {-720.0, 720.0, "deg"}, cell.home_rad, c.initial_q_rad);
  for (std::size_t j = 0; j < dof && !s.failed(); ++j) {
    if (c.initial_q_rad[j] < cell.q_min_rad[j] - 1e-9 ||
        c.initial_q_rad[j] > cell.q_max_rad[j] + 1e-9) {
      s.fail("initial_joints_deg", ConfigError::OutOfRange,
             "joint " + std::to_string(j + 1) + " = " +
                 std::to_string(rad2deg(c.initial_q_rad[j])) + " deg is outside its limits [" +
                 std::to_string(rad2deg(cell.q_min_rad[j])) + ", " +
                 std::to_string(rad2deg(cell.q_max_rad[j])) + "] deg");
    }
  }
}

void read_heartbeat(Reader& root, ControllerSections& h) {
  Reader s = root.section("heartbeat");
  h.heartbeat_enabled = s.boolean("enabled", true);
  // period_ms: the watchdog's heartbeat period, which its link accepts in 1..1000 ms.
  const double period = s.number("period_ms", 32.0, {1.0, 1000.0, "ms"});
  const double late = s.number("late_ms", 100.0, {1.0, 60000.0, "ms"});
  const double lost = s.number("lost_ms", 300.0, {1.0, 60000.0, "ms"});
  h.heartbeat_ramp_down_per_s = s.number("ramp_down_per_s", 4.0, {0.01, 1000.0, "1/s"});
  h.heartbeat_ramp_up_per_s = s.number("ramp_up_per_s", 1.0, {0.01, 1000.0, "1/s"});
  h.heartbeat_curve_exponent = s.number("curve_exponent", 1.0, {0.1, 10.0});
  h.heartbeat_recover_ok_cycles =
      static_cast<std::uint32_t>(s.integer("recover_ok_cycles", 3, {1, 1000, "cycles"}));
  // The echo age (newest state the watchdog has seen) has its own thresholds: its nominal
  // includes a state period, the watchdog's hold and the round trip (docs/firmware.md).
  const double echo_late = s.number("echo_late_ms", 400.0, {1.0, 60000.0, "ms"});
  const double echo_lost = s.number("echo_lost_ms", 600.0, {1.0, 60000.0, "ms"});
  if (!s.failed() && late <= period) {
    s.fail("late_ms", ConfigError::InvalidValue,
           "must be greater than period_ms (" + std::to_string(period) + ")");
  }
  if (!s.failed() && lost <= late) {
    s.fail("lost_ms", ConfigError::InvalidValue,
           "must be greater than late_ms (" + std::to_string(late) + ")");
  }
  if (!s.failed() && echo_late < late) {
    s.fail("echo_late_ms", ConfigError::InvalidValue,
           "must not be below late_ms (" + std::to_string(late) +
               "): the echo age is never smaller than the heartbeat age");
  }
  if (!s.failed() && echo_lost <= echo_late) {
    s.fail("echo_lost_ms", ConfigError::InvalidValue,
           "must be greater than echo_late_ms (" + std::to_string(echo_late) + ")");
  }
  h.heartbeat_echo_late_ns = static_cast<std::int64_t>(std::llround(echo_late * kMsToNs));
  h.heartbeat_echo_lost_ns = static_cast<std::int64_t>(std::llround(echo_lost * kMsToNs));
  h.heartbeat_period_ns = static_cast<std::int64_t>(std::llround(period * kMsToNs));
  h.heartbeat_late_ns = static_cast<std::int64_t>(std::llround(late * kMsToNs));
  h.heartbeat_lost_ns = static_cast<std::int64_t>(std::llround(lost * kMsToNs));
}

void read_noise(Reader& root, ControllerSections& n) {
  Reader s = root.section("noise");
  n.noise_enabled = s.boolean("enabled", false);
  n.noise_seed = static_cast<std::uint64_t>(s.integer("seed", 1, {0.0, 9007199254740992.0}));
  n.noise_amplitude_rad = deg2rad(s.number("amplitude_deg", 0.0, {0.0, 1.0, "deg"}));
  const double nyquist = 0.5e9 / static_cast<double>(n.cycle_ns);
  n.noise_frequency_hz = s.number("frequency_hz", 12.0, {0.01, 1000.0, "Hz"});
  if (!s.failed() && n.noise_frequency_hz >= nyquist) {
    s.fail("frequency_hz", ConfigError::OutOfRange,
           "must be below the cycle's Nyquist frequency (" + std::to_string(nyquist) + " Hz)");
  }
}

void read_obstacles(Reader& root, ControllerSections& p) {
  auto items = root.list("native_obstacles", 0, kMaxNativeObstacles);
  constexpr std::array<std::string_view, 4> kKinds{"box", "cylinder", "sphere", "frustum"};
  // Sizes and positions within kMaxCoordinateM (100 m), in mm.
  const Range len{0.1, kMaxCoordinateM * 1e3, "mm"};
  const Range pos{-kMaxCoordinateM * 1e3, kMaxCoordinateM * 1e3, "mm"};
  for (auto& o : items) {
    NativeObstacleSpec ob;
    ob.name = o.text("name", o.path());
    ob.kind = static_cast<ObstacleKind>(o.choice("kind", kKinds, 0, true));
    const auto c = o.numbers("center_mm", 3, 3, pos, {0, 0, 0}, true);
    for (std::size_t i = 0; i < 3 && i < c.size(); ++i) ob.center_m[i] = c[i] * 1e-3;
    switch (ob.kind) {
      case ObstacleKind::Box: {
        const auto sz = o.numbers("size_mm", 3, 3, len, {1, 1, 1}, true);
        for (std::size_t i = 0; i < 3 && i < sz.size(); ++i) ob.half_extents_m[i] = 0.5e-3 * sz[i];
        break;
      }
      case ObstacleKind::Sphere:
        ob.radius_m = o.number("radius_mm", 1.0, len, true) * 1e-3;
        break;
      case ObstacleKind::Cylinder:
        ob.radius_m = o.number("radius_mm", 1.0, len, true) * 1e-3;
        ob.height_m = o.number("height_mm", 1.0, len, true) * 1e-3;
        break;
      case ObstacleKind::Frustum:
        ob.radius_m = o.number("radius_mm", 1.0, len, true) * 1e-3;
        ob.radius_top_m =
            o.number("radius_top_mm", 0.0, {0.0, kMaxCoordinateM * 1e3, "mm"}, true) * 1e-3;
        ob.height_m = o.number("height_mm", 1.0, len, true) * 1e-3;
        break;
    }
    p.native_obstacles.push_back(std::move(ob));  // count checked by list()
  }
}

void read_link(Reader& root, ControllerSections& p) {
  Reader s = root.section("link");
  // 1..100: the range the DDS link accepts (sim_controller/src/dds_host_link.cpp).
  p.publish_every_cycles =
      static_cast<std::uint32_t>(s.integer("publish_every_cycles", 2, {1, 100, "cycles"}));
}

}  // namespace

CellLimits cell_limits(const cell::CellModel& cell) {
  CellLimits l;
  l.dof = cell.tree.dof > 0 ? cell.tree.dof : 7;
  if (l.dof > kMaxJoints) l.dof = kMaxJoints;
  for (std::size_t j = 0; j < l.dof; ++j) {
    const auto* tj = tree_joint(cell, j);
    l.qd_limit_rad_s[j] = (tj && tj->velocity_limit > 0.0) ? tj->velocity_limit : deg2rad(90.0);
    if (j < kArmJoints && cell.arm.qd_max[j] > 0.0) l.qd_limit_rad_s[j] = cell.arm.qd_max[j];
    if (j < kArmJoints) {
      l.q_min_rad[j] = cell.arm.q_min[j];
      l.q_max_rad[j] = cell.arm.q_max[j];
    } else if (tj != nullptr) {
      l.q_min_rad[j] = tj->continuous ? -4.0 * kPi : tj->lower;
      l.q_max_rad[j] = tj->continuous ? 4.0 * kPi : tj->upper;
    }
  }
  l.home_rad = cell.home;
  return l;
}

ControllerSections read_controller_sections(Reader& root, const CellLimits& cell) {
  ControllerSections s;
  read_controller(root, cell, s);
  read_heartbeat(root, s);
  read_noise(root, s);
  read_obstacles(root, s);
  read_link(root, s);
  return s;
}

}  // namespace vigil::params
