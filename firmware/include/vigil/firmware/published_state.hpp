// What the firmware publishes of a cycle: its output as the protocol's state sample. One
// conversion, used by the controller's DDS endpoint, the offline program check and the
// watchdog's closed-loop tests, so that those test exactly what is sent.
#pragma once

#include <cstdint>

#include "vigil/firmware/types.hpp"
#include "vigil/protocol/robot_state.hpp"

namespace vigil::firmware {

/// The state sample of one cycle. Filled: everything the firmware knows. Left to the endpoint:
/// seq, the heartbeat echo (echo_heartbeat_*, echo_hold_ns) and the cell identity, which belong
/// to the link; publish_time_ns is the cycle's time until the endpoint stamps its own.
[[nodiscard]] inline protocol::RobotState published_state(const StepOutput& out,
                                                          std::uint8_t dof) noexcept {
  protocol::RobotState s;
  s.controller_time_ns = out.time_ns;
  s.publish_time_ns = out.time_ns;
  s.cycle = out.cycle;
  s.dof = dof;
  s.q_cmd_rad = out.q_cmd_rad;
  s.q_meas_rad = out.q_meas_rad;
  s.qd_meas_rad_s = out.qd_meas_rad_s;
  s.tool_p_m = out.tool_p_m;
  s.tool_quat_wxyz = out.tool_quat_wxyz;
  s.mode = out.mode;
  s.estop_latched = out.estop_latched;
  s.moving = out.moving;
  s.monitor_speed_cmd_pct = out.monitor_speed_cmd_pct;
  s.monitor_speed_eff_pct = out.monitor_speed_eff_pct;
  s.heartbeat_scale = out.heartbeat_scale;
  s.heartbeat_target = out.motion.speed.hb_target;
  s.monitor_speed_slewed_pct = out.motion.speed.monitor_pct;
  s.heartbeat_age_ns = out.heartbeat_age_ns;
  s.supervision = out.supervision;
  s.degradations = out.degradations;
  s.motion.spec = out.motion.spec;
  s.motion.q_start_rad = out.motion.q_start_rad;
  s.motion.q_dest_rad = out.motion.q_dest_rad;
  s.motion.path_s = out.motion.path_s;
  s.motion.path_sd_per_s = out.motion.path_sd;
  s.motion.queue_length = out.motion.queue_length;
  s.motion.stopping = out.motion.active && out.motion.state.stopping;
  s.motion.next = out.motion.next;
  s.motion.next_delay_s = out.motion.next_delay_s;
  s.stop_reason = out.stop_reason;
  s.fault_code = out.fault_code;
  s.instructions_done = out.instructions_done;
  s.program_idle = out.program_idle;
  s.beep_level = out.beep_level;
  s.message_code = out.message_code;
  s.echo_age_ns = out.echo_age_ns;
  s.echo_supervision = out.echo_supervision;
  return s;
}

}  // namespace vigil::firmware
