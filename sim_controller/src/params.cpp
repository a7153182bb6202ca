// params.yaml -> firmware::ControllerConfig (+ link and servo settings). docs/params.md.
#include "vigil/sim/params.hpp"

#include "vigil/firmware/controller.hpp"

#include <array>
#include <cmath>

#include "vigil/params/controller_sections.hpp"

namespace vigil::sim {

using config::ConfigError;
using config::Reader;

std::filesystem::path default_params_file(const std::filesystem::path& cell_dir) {
  return cell_dir / "params.yaml";
}

namespace {

config::ConfigResult<SimParams> load_params_from(Reader root, const cell::CellModel& cell,
                                                 const LinkSectionHook& link_hook) {
  SimParams p;
  auto& c = p.controller;
  // Kinematics and limits from the cell; the sections through the reader every executable
  // shares (common/params), so a file the controller refuses, the watchdog refuses too.
  const params::CellLimits limits = params::cell_limits(cell);
  c.arm = cell.arm;
  c.dof = limits.dof;
  c.table_q_index = cell.table_q_index;
  c.q_min_rad = limits.q_min_rad;
  c.q_max_rad = limits.q_max_rad;
  const params::ControllerSections s = params::read_controller_sections(root, limits, link_hook);
  root.skip_known_sections();
  if (auto st = root.finish(); !st.ok()) return st.error();
  c.cycle_ns = s.cycle_ns;
  c.qd_max_rad_s = s.qd_max_rad_s;
  c.qdd_max_rad_s2 = s.qdd_max_rad_s2;
  c.linear_speed_max_m_s = s.linear_speed_max_m_s;
  c.linear_accel_max_m_s2 = s.linear_accel_max_m_s2;
  c.angular_speed_max_rad_s = s.angular_speed_max_rad_s;
  c.angular_accel_max_rad_s2 = s.angular_accel_max_rad_s2;
  c.ik_max_joint_step_rad = s.ik_max_joint_step_rad;
  c.jog_tool_speed_cap_m_s = s.jog_tool_speed_cap_m_s;
  c.jog_angular_speed_max_rad_s = s.jog_angular_speed_max_rad_s;
  c.jog_joint_speed_pct_max = s.jog_joint_speed_pct;
  c.jog_accel_pct = s.jog_accel_pct;
  c.monitor_speed_slew_pct_per_s = s.monitor_speed_slew_pct_per_s;
  c.estop_decel_pct = s.estop_decel_pct;
  c.standstill_rad_s = s.standstill_rad_s;
  c.initial_q_rad = s.initial_q_rad;
  p.servo_bandwidth_hz = s.servo_bandwidth_hz;
  auto& h = c.heartbeat;
  h.enabled = s.heartbeat_enabled;
  h.nominal_period_ns = s.heartbeat_period_ns;
  h.late_ns = s.heartbeat_late_ns;
  h.lost_ns = s.heartbeat_lost_ns;
  h.ramp_down_per_s = s.heartbeat_ramp_down_per_s;
  h.ramp_up_per_s = s.heartbeat_ramp_up_per_s;
  h.curve_exponent = s.heartbeat_curve_exponent;
  h.recover_ok_cycles = s.heartbeat_recover_ok_cycles;
  h.echo_late_ns = s.heartbeat_echo_late_ns;
  h.echo_lost_ns = s.heartbeat_echo_lost_ns;
  auto& n = c.noise;
  n.enabled = s.noise_enabled;
  n.seed = s.noise_seed;
  n.amplitude_rad = s.noise_amplitude_rad;
  n.frequency_hz = s.noise_frequency_hz;
  for (const auto& o : s.native_obstacles) {
    firmware::NativeObstacle ob;
    ob.kind = static_cast<firmware::NativeObstacleKind>(o.kind);
    ob.center_m = o.center_m;
    ob.half_extents_m = o.half_extents_m;
    ob.radius_m = o.radius_m;
    ob.radius_top_m = o.radius_top_m;
    ob.height_m = o.height_m;
    if (!c.native_obstacles.push_back(ob)) {  // list() bounds the count; never silently drop one
      return config::ConfigErrorInfo{
          ConfigError::OutOfRange,
          root.origin() + ": more than kMaxNativeObstacles native obstacles"};
    }
    p.obstacle_names.push_back(o.name);
  }
  p.link.publish_every_cycles = s.publish_every_cycles;
  if (auto why = firmware::check_config(p.controller); !why.ok()) {
    return config::ConfigErrorInfo{
        ConfigError::InvalidValue,
        root.origin() + ": parameters rejected by the controller: " + why.error().message};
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
