// params.yaml -> firmware::ControllerConfig (+ link and servo settings). docs/params.md.
#include "vigil/params/controller_params.hpp"

#include "vigil/firmware/controller.hpp"
#include "vigil/params/controller_sections.hpp"

namespace vigil::params {

using config::ConfigError;
using config::Reader;

std::filesystem::path default_params_file(const std::filesystem::path& cell_dir) {
  return cell_dir / "params.yaml";
}

namespace {

/// The motion limits of `controller:` into the firmware's configuration.
void set_motion(const ControllerSections& s, firmware::ControllerConfig& c) {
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
}

/// `heartbeat:` and `noise:` into the firmware's configuration.
void set_heartbeat_and_noise(const ControllerSections& s, firmware::ControllerConfig& c) {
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
}

/// `native_obstacles:` into the firmware's envelopes, their names beside them.
Status<config::ConfigErrorInfo> set_obstacles(const ControllerSections& s,
                                              const std::string& origin, ControllerParams& p) {
  for (const auto& o : s.native_obstacles) {
    firmware::NativeObstacle ob;
    ob.kind = static_cast<firmware::NativeObstacleKind>(o.kind);
    ob.center_m = o.center_m;
    ob.half_extents_m = o.half_extents_m;
    ob.radius_m = o.radius_m;
    ob.radius_top_m = o.radius_top_m;
    ob.height_m = o.height_m;
    if (!p.controller.native_obstacles.push_back(ob)) {  // list() bounds the count; never drop one
      return config::ConfigErrorInfo{ConfigError::OutOfRange,
                                     origin + ": more than kMaxNativeObstacles native obstacles"};
    }
    p.obstacle_names.push_back(o.name);
  }
  return {};
}

config::ConfigResult<ControllerParams> load_from(Reader root, const cell::CellModel& cell) {
  ControllerParams p;
  auto& c = p.controller;
  // Kinematics and limits from the cell; the sections through the reader every executable
  // shares (read_controller_sections), so a file the controller refuses, the watchdog refuses.
  const CellLimits limits = cell_limits(cell);
  c.arm = cell.arm;
  c.dof = limits.dof;
  c.table_q_index = cell.table_q_index;
  c.q_min_rad = limits.q_min_rad;
  c.q_max_rad = limits.q_max_rad;
  const ControllerSections s = read_controller_sections(root, limits);
  root.skip_known_sections();
  if (auto st = root.finish(); !st.ok()) return st.error();
  set_motion(s, c);
  set_heartbeat_and_noise(s, c);
  p.servo_bandwidth_hz = s.servo_bandwidth_hz;
  if (auto st = set_obstacles(s, root.origin(), p); !st.ok()) return st.error();
  p.link.publish_every_cycles = s.publish_every_cycles;
  if (auto why = firmware::check_config(p.controller); !why.ok()) {
    return config::ConfigErrorInfo{
        ConfigError::InvalidValue,
        root.origin() + ": parameters rejected by the controller: " + why.error().message};
  }
  return p;
}

}  // namespace

config::ConfigResult<ControllerParams> load_controller_params(const std::filesystem::path& file,
                                                              const cell::CellModel& cell) {
  auto r = Reader::from_file(file);
  if (!r.ok()) return r.error();
  return load_from(std::move(r).value(), cell);
}

config::ConfigResult<ControllerParams> load_controller_params_text(const std::string& text,
                                                                   const std::string& origin,
                                                                   const cell::CellModel& cell) {
  auto r = Reader::from_string(text, origin);
  if (!r.ok()) return r.error();
  return load_from(std::move(r).value(), cell);
}

}  // namespace vigil::params
