// C sample <-> C++ message conversions.
#include "vigil/wire/codec.hpp"

#include <cmath>
#include <cstring>

namespace vigil::wire {
namespace {

template <std::size_t N>
void copy_out(const std::array<Scalar, N>& a, double (&c)[N]) noexcept {
  for (std::size_t i = 0; i < N; ++i) c[i] = a[i];
}
template <std::size_t N>
bool copy_in(const double (&c)[N], std::array<Scalar, N>& a) noexcept {
  for (std::size_t i = 0; i < N; ++i) {
    if (!std::isfinite(c[i])) return false;
    a[i] = c[i];
  }
  return true;
}
bool finite(double v) noexcept { return std::isfinite(v); }

void encode_move(const Move& in, vigil_wire_Move& out) noexcept {
  out.type = static_cast<std::uint8_t>(in.type);
  out.cartesian_target = in.cartesian_target;
  copy_out(in.q_target_rad, out.q_target_rad);
  copy_out(in.p_target_m, out.p_target_m);
  copy_out(in.quat_target_wxyz, out.quat_target_wxyz);
  out.table_target_rad = in.table_target_rad;
  out.speed_pct = in.speed_pct;
  out.accel_pct = in.accel_pct;
  out.decel_pct = in.decel_pct;
  out.delay_s = in.delay_s;
  out.id = in.id;
}
bool decode_move(const vigil_wire_Move& in, Move& out) noexcept {
  if (in.type > static_cast<std::uint8_t>(MoveType::Delay)) return false;
  out.type = static_cast<MoveType>(in.type);
  out.cartesian_target = in.cartesian_target;
  if (!copy_in(in.q_target_rad, out.q_target_rad) || !copy_in(in.p_target_m, out.p_target_m) ||
      !copy_in(in.quat_target_wxyz, out.quat_target_wxyz)) {
    return false;
  }
  if (!finite(in.table_target_rad) || !finite(in.speed_pct) || !finite(in.accel_pct) || !finite(in.decel_pct) ||
      !finite(in.delay_s)) {
    return false;
  }
  out.table_target_rad = in.table_target_rad;
  out.speed_pct = in.speed_pct;
  out.accel_pct = in.accel_pct;
  out.decel_pct = in.decel_pct;
  out.delay_s = in.delay_s;
  out.id = in.id;
  return true;
}
bool valid_kind(std::uint8_t k) noexcept { return k <= static_cast<std::uint8_t>(RequestKind::Motion); }

}  // namespace

void encode(const RobotState& in, vigil_wire_RobotState& out) noexcept {
  std::memset(&out, 0, sizeof out);
  out.seq = in.seq;
  out.controller_time_ns = in.controller_time_ns;
  out.publish_time_ns = in.publish_time_ns;
  out.cycle = in.cycle;
  out.dof = in.dof;
  copy_out(in.q_cmd_rad, out.q_cmd_rad);
  copy_out(in.q_meas_rad, out.q_meas_rad);
  copy_out(in.qd_meas_rad_s, out.qd_meas_rad_s);
  copy_out(in.tool_p_m, out.tool_p_m);
  copy_out(in.tool_quat_wxyz, out.tool_quat_wxyz);
  out.mode = static_cast<std::uint8_t>(in.mode);
  out.estop_latched = in.estop_latched;
  out.moving = in.moving;
  out.monitor_speed_cmd_pct = in.monitor_speed_cmd_pct;
  out.monitor_speed_eff_pct = in.monitor_speed_eff_pct;
  out.heartbeat_scale = in.heartbeat_scale;
  out.heartbeat_target = in.heartbeat_target;
  out.monitor_speed_slewed_pct = in.monitor_speed_slewed_pct;
  out.heartbeat_age_ns = in.heartbeat_age_ns;
  out.supervision = static_cast<std::uint8_t>(in.supervision);
  out.degradations = in.degradations;
  encode_move(in.motion.spec, out.motion_spec);
  copy_out(in.motion.q_start_rad, out.motion_q_start_rad);
  copy_out(in.motion.q_dest_rad, out.motion_q_dest_rad);
  out.motion_path_s = in.motion.path_s;
  out.motion_path_sd_per_s = in.motion.path_sd_per_s;
  out.motion_queue_length = in.motion.queue_length;
  out.motion_stopping = in.motion.stopping;
  encode_move(in.motion.next, out.motion_next);
  out.motion_next_delay_s = in.motion.next_delay_s;
  out.stop_reason = static_cast<std::uint8_t>(in.stop_reason);
  out.fault_code = in.fault_code;
  out.instructions_done = in.instructions_done;
  out.program_idle = in.program_idle;
  out.beep_level = in.beep_level;
  out.message_code = in.message_code;
  out.echo_heartbeat_seq = in.echo_heartbeat_seq;
  out.echo_heartbeat_send_time_ns = in.echo_heartbeat_send_time_ns;
  out.echo_hold_ns = in.echo_hold_ns;
  static_assert(sizeof out.cell_fingerprint == kCellFingerprintBytes && sizeof out.cell_label == kCellLabelChars);
  std::memcpy(out.cell_fingerprint, in.cell_fingerprint.data(), kCellFingerprintBytes);
  std::memcpy(out.cell_label, in.cell_label.data(), kCellLabelChars);
  out.cell_label[kCellLabelChars - 1] = '\0';
}

bool decode(const vigil_wire_RobotState& in, RobotState& out) noexcept {
  if (in.dof == 0 || in.dof > kMaxJoints) return false;
  if (in.mode > static_cast<std::uint8_t>(Mode::Auto)) return false;
  if (in.supervision > static_cast<std::uint8_t>(Supervision::Lost)) return false;
  if (in.stop_reason > static_cast<std::uint8_t>(StopReason::ProgramError)) return false;
  RobotState s;
  s.seq = in.seq;
  s.controller_time_ns = in.controller_time_ns;
  s.publish_time_ns = in.publish_time_ns;
  s.cycle = in.cycle;
  s.dof = in.dof;
  if (!copy_in(in.q_cmd_rad, s.q_cmd_rad) || !copy_in(in.q_meas_rad, s.q_meas_rad) ||
      !copy_in(in.qd_meas_rad_s, s.qd_meas_rad_s) || !copy_in(in.tool_p_m, s.tool_p_m) ||
      !copy_in(in.tool_quat_wxyz, s.tool_quat_wxyz) || !copy_in(in.motion_q_start_rad, s.motion.q_start_rad) ||
      !copy_in(in.motion_q_dest_rad, s.motion.q_dest_rad)) {
    return false;
  }
  if (!finite(in.monitor_speed_cmd_pct) || !finite(in.monitor_speed_eff_pct) || !finite(in.heartbeat_scale) ||
      !finite(in.motion_path_s) || !finite(in.motion_path_sd_per_s) || !finite(in.heartbeat_target) ||
      !finite(in.monitor_speed_slewed_pct) || !finite(in.motion_next_delay_s) || in.motion_next_delay_s < 0.0) {
    return false;
  }
  s.mode = static_cast<Mode>(in.mode);
  s.estop_latched = in.estop_latched;
  s.moving = in.moving;
  s.monitor_speed_cmd_pct = in.monitor_speed_cmd_pct;
  s.monitor_speed_eff_pct = in.monitor_speed_eff_pct;
  s.heartbeat_scale = in.heartbeat_scale;
  s.heartbeat_target = in.heartbeat_target;
  s.monitor_speed_slewed_pct = in.monitor_speed_slewed_pct;
  s.heartbeat_age_ns = in.heartbeat_age_ns;
  s.supervision = static_cast<Supervision>(in.supervision);
  s.degradations = in.degradations;
  if (!decode_move(in.motion_spec, s.motion.spec)) return false;
  s.motion.path_s = in.motion_path_s;
  s.motion.path_sd_per_s = in.motion_path_sd_per_s;
  s.motion.queue_length = in.motion_queue_length;
  s.motion.stopping = in.motion_stopping;
  if (!decode_move(in.motion_next, s.motion.next)) return false;
  s.motion.next_delay_s = in.motion_next_delay_s;
  s.stop_reason = static_cast<StopReason>(in.stop_reason);
  s.fault_code = in.fault_code;
  s.instructions_done = in.instructions_done;
  s.program_idle = in.program_idle;
  s.beep_level = in.beep_level;
  s.message_code = in.message_code;
  s.echo_heartbeat_seq = in.echo_heartbeat_seq;
  s.echo_heartbeat_send_time_ns = in.echo_heartbeat_send_time_ns;
  s.echo_hold_ns = in.echo_hold_ns;
  std::memcpy(s.cell_fingerprint.data(), in.cell_fingerprint, kCellFingerprintBytes);
  std::memcpy(s.cell_label.data(), in.cell_label, kCellLabelChars);
  s.cell_label[kCellLabelChars - 1] = '\0';  // an unterminated label is cut, never read past
  out = s;
  return true;
}

void encode(const Heartbeat& in, vigil_wire_Heartbeat& out) noexcept {
  out.seq = in.seq;
  out.send_time_ns = in.send_time_ns;
  out.last_state_seq = in.last_state_seq;
  out.echo_state_time_ns = in.echo_state_time_ns;
  out.pc_hold_ns = in.pc_hold_ns;
}
bool decode(const vigil_wire_Heartbeat& in, Heartbeat& out) noexcept {
  if (in.pc_hold_ns < 0) return false;
  out.seq = in.seq;
  out.send_time_ns = in.send_time_ns;
  out.last_state_seq = in.last_state_seq;
  out.echo_state_time_ns = in.echo_state_time_ns;
  out.pc_hold_ns = in.pc_hold_ns;
  return true;
}

void encode(const Request& in, vigil_wire_Request& out) noexcept {
  out.kind = static_cast<std::uint8_t>(in.kind);
  out.seq = in.seq;
  out.send_time_ns = in.send_time_ns;
  out.monitor_speed_pct = in.monitor_speed_pct;
  out.beep_level = in.beep_level;
  out.message_code = in.message_code;
}
bool decode(const vigil_wire_Request& in, Request& out) noexcept {
  if (in.kind != static_cast<std::uint8_t>(RequestKind::MonitorSpeed) &&
      in.kind != static_cast<std::uint8_t>(RequestKind::EStop) &&
      in.kind != static_cast<std::uint8_t>(RequestKind::PendantFeedback)) {
    return false;
  }
  if (!finite(in.monitor_speed_pct)) return false;
  out.kind = static_cast<RequestKind>(in.kind);
  out.seq = in.seq;
  out.send_time_ns = in.send_time_ns;
  out.monitor_speed_pct = in.monitor_speed_pct;
  out.beep_level = in.beep_level;
  out.message_code = in.message_code;
  return true;
}

void encode(const MotionInstruction& in, vigil_wire_MotionInstruction& out) noexcept {
  std::memset(&out, 0, sizeof out);
  out.seq = in.seq;
  out.send_time_ns = in.send_time_ns;
  encode_move(in.move, out.move);
}
bool decode(const vigil_wire_MotionInstruction& in, MotionInstruction& out) noexcept {
  MotionInstruction m;
  m.seq = in.seq;
  m.send_time_ns = in.send_time_ns;
  if (!decode_move(in.move, m.move)) return false;
  out = m;
  return true;
}

void encode(const Ack& in, vigil_wire_Ack& out) noexcept {
  out.kind = static_cast<std::uint8_t>(in.kind);
  out.seq = in.seq;
  out.code = static_cast<std::uint8_t>(in.code);
  out.controller_time_ns = in.controller_time_ns;
}
bool decode(const vigil_wire_Ack& in, Ack& out) noexcept {
  if (!valid_kind(in.kind) || in.code > static_cast<std::uint8_t>(AckCode::RejectedStale)) return false;
  out.kind = static_cast<RequestKind>(in.kind);
  out.seq = in.seq;
  out.code = static_cast<AckCode>(in.code);
  out.controller_time_ns = in.controller_time_ns;
  return true;
}

}  // namespace vigil::wire
