// params.yaml -> firmware::ControllerConfig (+ link and servo settings). docs/params.md.
#include "vigil/sim/params.hpp"

#include "vigil/firmware/controller.hpp"

#include <array>
#include <cmath>

namespace vigil::sim {

using config::ConfigError;
using config::Range;
using config::Reader;

std::filesystem::path default_params_file(const std::filesystem::path& cell_dir) {
  return cell_dir / "params.yaml";
}

namespace {

constexpr double kMsToNs = 1e6;

/// Index of the cell joint with q index `q`, or nullptr.
const kinematics::TreeJoint* tree_joint(const cell::CellModel& cell, std::size_t q) {
  for (const auto& j : cell.tree.joints) {
    if (j.q_index == static_cast<int>(q)) return &j;
  }
  return nullptr;
}

/// A per-joint list in degrees (or deg/s, deg/s^2) of exactly dof values.
bool joint_list(Reader& r, std::string_view key, std::size_t dof, const Range& range,
                const JointArray& fallback_rad, JointArray& out_rad) {
  std::vector<double> fb;
  for (std::size_t j = 0; j < dof; ++j) fb.push_back(rad2deg(fallback_rad[j]));
  const auto v = r.numbers(key, dof, dof, range, fb);
  out_rad = fallback_rad;
  if (v.size() != dof) return false;
  for (std::size_t j = 0; j < dof; ++j) out_rad[j] = deg2rad(v[j]);
  return r.has(key);
}

void read_controller(Reader& root, const cell::CellModel& cell, SimParams& p) {
  auto& c = p.controller;
  Reader s = root.section("controller");
  const std::size_t dof = c.dof;

  const double cycle_ms = s.number("cycle_ms", 16.0, {1.0, 1000.0, "ms"});
  c.cycle_ns = static_cast<std::int64_t>(std::llround(cycle_ms * kMsToNs));

  JointArray qd_default{}, qdd_default{};
  for (std::size_t j = 0; j < dof; ++j) {
    const auto* tj = tree_joint(cell, j);
    qd_default[j] = (tj && tj->velocity_limit > 0.0) ? tj->velocity_limit : deg2rad(90.0);
    if (static_cast<int>(j) < static_cast<int>(kArmJoints) && j < 6 && cell.arm.qd_max[j] > 0.0) {
      qd_default[j] = cell.arm.qd_max[j];
    }
    qdd_default[j] = 4.0 * qd_default[j];  // full speed in 0.25 s
  }
  (void)joint_list(s, "joint_speed_max_deg_s", dof, {0.1, 3600.0, "deg/s"}, qd_default, c.qd_max_rad_s);
  // A configured speed may be lower than the cell's limit, never higher.
  for (std::size_t j = 0; j < dof && !s.failed(); ++j) {
    if (c.qd_max_rad_s[j] > qd_default[j] * (1.0 + 1e-9)) {
      s.fail("joint_speed_max_deg_s", ConfigError::OutOfRange,
             "joint " + std::to_string(j + 1) + ": " + std::to_string(rad2deg(c.qd_max_rad_s[j])) +
                 " deg/s exceeds the cell's limit of " + std::to_string(rad2deg(qd_default[j])) +
                 " deg/s");
    }
  }
  (void)joint_list(s, "joint_accel_max_deg_s2", dof, {1.0, 100000.0, "deg/s^2"}, qdd_default,
                   c.qdd_max_rad_s2);

  c.linear_speed_max_m_s = s.number("linear_speed_max_mm_s", 1000.0, {1.0, 5000.0, "mm/s"}) * 1e-3;
  c.linear_accel_max_m_s2 = s.number("linear_accel_max_mm_s2", 4000.0, {10.0, 100000.0, "mm/s^2"}) * 1e-3;
  c.angular_speed_max_rad_s = deg2rad(s.number("angular_speed_max_deg_s", 180.0, {1.0, 2000.0, "deg/s"}));
  c.angular_accel_max_rad_s2 =
      deg2rad(s.number("angular_accel_max_deg_s2", 720.0, {1.0, 100000.0, "deg/s^2"}));
  c.ik_max_joint_step_rad = deg2rad(s.number("ik_max_joint_step_deg", 11.5, {0.1, 90.0, "deg"}));
  c.jog_tool_speed_cap_m_s = s.number("jog_tool_speed_cap_mm_s", 250.0, {1.0, 250.0, "mm/s"}) * 1e-3;
  c.jog_angular_speed_max_rad_s =
      deg2rad(s.number("jog_angular_speed_max_deg_s", 28.6, {0.1, 360.0, "deg/s"}));
  c.jog_joint_speed_pct_max = s.number("jog_joint_speed_pct", 25.0, {0.1, 100.0, "%"});
  c.jog_accel_pct = s.number("jog_accel_pct", 50.0, {0.1, 100.0, "%"});
  c.monitor_speed_slew_pct_per_s = s.number("monitor_speed_slew_pct_s", 100.0, {1.0, 10000.0, "%/s"});
  c.estop_decel_pct = s.number("estop_decel_pct", 100.0, {1.0, 100.0, "%"});
  c.standstill_rad_s = deg2rad(s.number("standstill_deg_s", 0.0057, {1e-6, 10.0, "deg/s"}));
  p.servo_bandwidth_hz = s.number("servo_bandwidth_hz", 0.0, {0.0, 1000.0, "Hz"});
  if (p.servo_bandwidth_hz > 0.0 && p.servo_bandwidth_hz < 0.1) {
    s.fail("servo_bandwidth_hz", ConfigError::OutOfRange, "use 0 (one-cycle lag) or at least 0.1 Hz");
  }

  JointArray home = cell.home;
  (void)joint_list(s, "initial_joints_deg", dof, {-720.0, 720.0, "deg"}, home, c.initial_q_rad);
  for (std::size_t j = 0; j < dof && !s.failed(); ++j) {
    if (c.initial_q_rad[j] < c.q_min_rad[j] - 1e-9 || c.initial_q_rad[j] > c.q_max_rad[j] + 1e-9) {
      s.fail("initial_joints_deg", ConfigError::OutOfRange,
             "joint " + std::to_string(j + 1) + " = " + std::to_string(rad2deg(c.initial_q_rad[j])) +
                 " deg is outside its limits [" + std::to_string(rad2deg(c.q_min_rad[j])) + ", " +
                 std::to_string(rad2deg(c.q_max_rad[j])) + "] deg");
    }
  }
}

void read_heartbeat(Reader& root, SimParams& p) {
  auto& h = p.controller.heartbeat;
  Reader s = root.section("heartbeat");
  h.enabled = s.boolean("enabled", true);
  const double period = s.number("period_ms", 32.0, {1.0, 10000.0, "ms"});
  const double late = s.number("late_ms", 100.0, {1.0, 60000.0, "ms"});
  const double lost = s.number("lost_ms", 300.0, {1.0, 60000.0, "ms"});
  h.ramp_down_per_s = s.number("ramp_down_per_s", 4.0, {0.01, 1000.0, "1/s"});
  h.ramp_up_per_s = s.number("ramp_up_per_s", 1.0, {0.01, 1000.0, "1/s"});
  h.curve_exponent = s.number("curve_exponent", 1.0, {0.1, 10.0});
  h.recover_ok_cycles = static_cast<std::uint32_t>(s.integer("recover_ok_cycles", 3, {1, 1000, "cycles"}));
  if (!s.failed() && late <= period) {
    s.fail("late_ms", ConfigError::InvalidValue, "must be greater than period_ms (" + std::to_string(period) + ")");
  }
  if (!s.failed() && lost <= late) {
    s.fail("lost_ms", ConfigError::InvalidValue, "must be greater than late_ms (" + std::to_string(late) + ")");
  }
  h.nominal_period_ns = static_cast<std::int64_t>(std::llround(period * kMsToNs));
  h.late_ns = static_cast<std::int64_t>(std::llround(late * kMsToNs));
  h.lost_ns = static_cast<std::int64_t>(std::llround(lost * kMsToNs));
}

void read_noise(Reader& root, SimParams& p) {
  auto& n = p.controller.noise;
  Reader s = root.section("noise");
  n.enabled = s.boolean("enabled", false);
  n.seed = static_cast<std::uint64_t>(s.integer("seed", 1, {0.0, 9007199254740992.0}));
  n.amplitude_rad = deg2rad(s.number("amplitude_deg", 0.0, {0.0, 1.0, "deg"}));
  const double nyquist = 0.5e9 / static_cast<double>(p.controller.cycle_ns);
  n.frequency_hz = s.number("frequency_hz", 12.0, {0.01, 1000.0, "Hz"});
  if (!s.failed() && n.frequency_hz >= nyquist) {
    s.fail("frequency_hz", ConfigError::OutOfRange,
           "must be below the cycle's Nyquist frequency (" + std::to_string(nyquist) + " Hz)");
  }
}

void read_obstacles(Reader& root, SimParams& p) {
  auto items = root.list("native_obstacles", 0, kMaxNativeObstacles);
  constexpr std::array<std::string_view, 4> kKinds{"box", "cylinder", "sphere", "frustum"};
  const Range len{0.1, 100000.0, "mm"};
  const Range pos{-100000.0, 100000.0, "mm"};
  for (auto& o : items) {
    firmware::NativeObstacle ob;
    p.obstacle_names.push_back(o.text("name", o.path()));
    const std::size_t kind = o.choice("kind", kKinds, 0, true);
    ob.kind = static_cast<firmware::NativeObstacleKind>(kind);
    const auto c = o.numbers("center_mm", 3, 3, pos, {0, 0, 0}, true);
    for (std::size_t i = 0; i < 3 && i < c.size(); ++i) ob.center_m[i] = c[i] * 1e-3;
    switch (ob.kind) {
      case firmware::NativeObstacleKind::Box: {
        const auto sz = o.numbers("size_mm", 3, 3, len, {1, 1, 1}, true);
        for (std::size_t i = 0; i < 3 && i < sz.size(); ++i) ob.half_extents_m[i] = 0.5e-3 * sz[i];
        break;
      }
      case firmware::NativeObstacleKind::Sphere:
        ob.radius_m = o.number("radius_mm", 1.0, len, true) * 1e-3;
        break;
      case firmware::NativeObstacleKind::Cylinder:
        ob.radius_m = o.number("radius_mm", 1.0, len, true) * 1e-3;
        ob.height_m = o.number("height_mm", 1.0, len, true) * 1e-3;
        break;
      case firmware::NativeObstacleKind::Frustum:
        ob.radius_m = o.number("radius_mm", 1.0, len, true) * 1e-3;
        ob.radius_top_m = o.number("radius_top_mm", 0.0, {0.0, 100000.0, "mm"}, true) * 1e-3;
        ob.height_m = o.number("height_mm", 1.0, len, true) * 1e-3;
        break;
    }
    (void)p.controller.native_obstacles.push_back(ob);  // count checked by list()
  }
}

void read_link(Reader& root, SimParams& p, const LinkSectionHook& hook) {
  Reader s = root.section("link");
  p.link.publish_every_cycles =
      static_cast<std::uint32_t>(s.integer("publish_every_cycles", 2, {1, 1000, "cycles"}));
  if (hook) hook(s);
}

config::ConfigResult<SimParams> load_params_from(Reader root, const cell::CellModel& cell,
                                                 const LinkSectionHook& link_hook) {
  SimParams p;
  auto& c = p.controller;
  // Kinematics and limits from the cell.
  c.arm = cell.arm;
  c.dof = cell.tree.dof > 0 ? cell.tree.dof : 7;
  if (c.dof > kMaxJoints) c.dof = kMaxJoints;
  c.table_q_index = cell.table_q_index;
  for (std::size_t j = 0; j < c.dof; ++j) {
    if (j < kArmJoints) {
      c.q_min_rad[j] = cell.arm.q_min[j];
      c.q_max_rad[j] = cell.arm.q_max[j];
    } else if (const auto* tj = tree_joint(cell, j)) {
      c.q_min_rad[j] = tj->continuous ? -4.0 * kPi : tj->lower;
      c.q_max_rad[j] = tj->continuous ? 4.0 * kPi : tj->upper;
    }
  }
  read_controller(root, cell, p);
  read_heartbeat(root, p);
  read_noise(root, p);
  read_obstacles(root, p);
  read_link(root, p, link_hook);
  root.skip_known_sections();
  if (auto st = root.finish(); !st.ok()) return st.error();
  if (const char* why = firmware::config_error(p.controller)) {
    return config::ConfigErrorInfo{ConfigError::InvalidValue,
                                   root.origin() + ": parameters rejected by the controller: " + why};
  }
  return p;
}

}  // namespace

config::ConfigResult<SimParams> load_params(const std::filesystem::path& file,
                                            const cell::CellModel& cell,
                                            const LinkSectionHook& link_hook) {
  auto r = Reader::from_file(file);
  if (!r.ok()) return r.error();
  return load_params_from(std::move(r).value(), cell, link_hook);
}

config::ConfigResult<SimParams> load_params_text(const std::string& text, const std::string& origin,
                                                 const cell::CellModel& cell,
                                                 const LinkSectionHook& link_hook) {
  auto r = Reader::from_string(text, origin);
  if (!r.ok()) return r.error();
  return load_params_from(std::move(r).value(), cell, link_hook);
}

}  // namespace vigil::sim
