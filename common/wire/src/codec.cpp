// C sample <-> C++ message conversions.
#include "vigil/wire/codec.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <initializer_list>

namespace vigil::wire {
namespace {

template <std::size_t N>
void copy_out(const std::array<Scalar, N>& a, double (&c)[N]) noexcept {
  for (std::size_t i = 0; i < N; ++i) c[i] = a[i];
}
using R = RejectReason;
constexpr Scalar kQuatComponentMax = 1.0 + 1e-3;  // unit quaternion components, with rounding
/// Copies a finite array whose entries all lie within +-bound.
template <std::size_t N>
R copy_in(const double (&c)[N], std::array<Scalar, N>& a, Scalar bound) noexcept {
  for (std::size_t i = 0; i < N; ++i) {
    if (!std::isfinite(c[i])) return R::NonFinite;
    if (std::fabs(c[i]) > bound) return R::OutOfRange;
    a[i] = c[i];
  }
  return R::None;
}
/// Finite and within [lo, hi].
R in_range(double v, double lo, double hi) noexcept {
  if (!std::isfinite(v)) return R::NonFinite;
  return v >= lo && v <= hi ? R::None : R::OutOfRange;
}
/// A wire number that the protocol enum E's name table lists.
template <protocol::NamedEnum E>
bool known(std::uint8_t raw) noexcept {
  return protocol::from_raw<E>(raw).has_value();
}
R time_ok(std::int64_t t_ns) noexcept { return t_ns >= 0 ? R::None : R::TimeImplausible; }
R hold_ok(std::int64_t d_ns) noexcept {
  return d_ns >= 0 && d_ns <= kMaxHoldNs ? R::None : R::TimeImplausible;
}
/// The first failing check, or None.
R first(std::initializer_list<R> rs) noexcept {
  for (R r : rs) {
    if (r != R::None) return r;
  }
  return R::None;
}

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
R decode_move(const vigil_wire_Move& in, Move& out) noexcept {
  if (!known<MoveType>(in.type)) return R::UnknownEnum;
  out.type = static_cast<MoveType>(in.type);
  out.cartesian_target = in.cartesian_target;
  const R r = first({copy_in(in.q_target_rad, out.q_target_rad, kMaxAbsJointRad),
                     copy_in(in.p_target_m, out.p_target_m, kMaxAbsPositionM),
                     copy_in(in.quat_target_wxyz, out.quat_target_wxyz, kQuatComponentMax),
                     in_range(in.table_target_rad, -kMaxAbsJointRad, kMaxAbsJointRad),
                     in_range(in.speed_pct, 0.0, 100.0), in_range(in.accel_pct, 0.0, 100.0),
                     in_range(in.decel_pct, 0.0, 100.0), in_range(in.delay_s, 0.0, kMaxDelayS)});
  if (r != R::None) return r;
  out.table_target_rad = in.table_target_rad;
  out.speed_pct = in.speed_pct;
  out.accel_pct = in.accel_pct;
  out.decel_pct = in.decel_pct;
  out.delay_s = in.delay_s;
  out.id = in.id;
  return R::None;
}
bool valid_kind(std::uint8_t k) noexcept { return known<RequestKind>(k); }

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
  static_assert(sizeof out.cell_fingerprint == kCellFingerprintBytes &&
                sizeof out.cell_label == kCellLabelChars);
  std::memcpy(out.cell_fingerprint, in.cell_fingerprint.data(), kCellFingerprintBytes);
  std::memcpy(out.cell_label, in.cell_label.data(), kCellLabelChars);
  out.cell_label[kCellLabelChars - 1] = '\0';
  out.echo_age_ns = in.echo_age_ns;
  out.echo_supervision = static_cast<std::uint8_t>(in.echo_supervision);
}

DecodeStatus decode(const vigil_wire_RobotState& in, RobotState& out) noexcept {
  if (in.dof == 0 || in.dof > kMaxJoints) return {R::BadCount};
  if (!known<Mode>(in.mode) || !known<Supervision>(in.supervision) ||
      !known<Supervision>(in.echo_supervision) || !known<StopReason>(in.stop_reason)) {
    return {R::UnknownEnum};
  }
  RobotState s;
  s.seq = in.seq;
  s.controller_time_ns = in.controller_time_ns;
  s.publish_time_ns = in.publish_time_ns;
  s.cycle = in.cycle;
  s.dof = in.dof;
  const R arrays = first({copy_in(in.q_cmd_rad, s.q_cmd_rad, kMaxAbsJointRad),
                          copy_in(in.q_meas_rad, s.q_meas_rad, kMaxAbsJointRad),
                          copy_in(in.qd_meas_rad_s, s.qd_meas_rad_s, kMaxAbsJointSpeedRadS),
                          copy_in(in.tool_p_m, s.tool_p_m, kMaxAbsPositionM),
                          copy_in(in.tool_quat_wxyz, s.tool_quat_wxyz, kQuatComponentMax),
                          copy_in(in.motion_q_start_rad, s.motion.q_start_rad, kMaxAbsJointRad),
                          copy_in(in.motion_q_dest_rad, s.motion.q_dest_rad, kMaxAbsJointRad)});
  if (arrays != R::None) return {arrays};
  const R scalars =
      first({in_range(in.monitor_speed_cmd_pct, 0.0, 100.0),
             in_range(in.monitor_speed_eff_pct, 0.0, 100.0),
             in_range(in.monitor_speed_slewed_pct, 0.0, 100.0),
             in_range(in.heartbeat_scale, 0.0, 1.0), in_range(in.heartbeat_target, 0.0, 1.0),
             in_range(in.motion_path_s, -1e-6, kQuatComponentMax),
             in_range(in.motion_path_sd_per_s, -1e6, 1e6),
             in_range(in.motion_next_delay_s, 0.0, kMaxDelayS * 8.0)});
  if (scalars != R::None) return {scalars};
  const R times = first({time_ok(in.controller_time_ns), time_ok(in.publish_time_ns),
                         time_ok(in.echo_heartbeat_send_time_ns), time_ok(in.echo_hold_ns),
                         time_ok(in.heartbeat_age_ns), time_ok(in.echo_age_ns)});
  if (times != R::None) return {times};
  if (in.motion_queue_length > kMotionQueueCapacity || in.beep_level > 10) return {R::OutOfRange};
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
  if (const R r = decode_move(in.motion_spec, s.motion.spec); r != R::None) return {r};
  s.motion.path_s = in.motion_path_s;
  s.motion.path_sd_per_s = in.motion_path_sd_per_s;
  s.motion.queue_length = in.motion_queue_length;
  s.motion.stopping = in.motion_stopping;
  if (const R r = decode_move(in.motion_next, s.motion.next); r != R::None) return {r};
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
  s.echo_age_ns = in.echo_age_ns;
  s.echo_supervision = static_cast<Supervision>(in.echo_supervision);
  out = s;
  return {};
}

void encode(const Heartbeat& in, vigil_wire_Heartbeat& out) noexcept {
  out.seq = in.seq;
  out.send_time_ns = in.send_time_ns;
  out.last_state_seq = in.last_state_seq;
  out.echo_state_time_ns = in.echo_state_time_ns;
  out.pc_hold_ns = in.pc_hold_ns;
  out.estop_wanted = in.estop_wanted;
  out.estop_request_seq = in.estop_request_seq;
  out.monitor_speed_target_pct = in.monitor_speed_target_pct;
  out.monitor_speed_request_seq = in.monitor_speed_request_seq;
  out.beep_level = in.beep_level;
  out.message_code = in.message_code;
  out.feedback_request_seq = in.feedback_request_seq;
}
DecodeStatus decode(const vigil_wire_Heartbeat& in, Heartbeat& out) noexcept {
  if (const R r =
          first({time_ok(in.send_time_ns), time_ok(in.echo_state_time_ns), hold_ok(in.pc_hold_ns)});
      r != R::None) {
    return {r};
  }
  // The decision: a boolean is 0 or 1 on the wire, the target a percentage, the beep 0..10,
  // and an e-stop wanted names the request that carried it.
  std::uint8_t flag = 0;  // read as a byte: a bool holding another value must not be loaded
  static_assert(sizeof in.estop_wanted == 1);
  std::memcpy(&flag, &in.estop_wanted, 1);
  if (flag > 1) return {R::UnknownEnum};
  if (const R r = in_range(in.monitor_speed_target_pct, 0.0, 100.0); r != R::None) return {r};
  if (in.beep_level > 10) return {R::OutOfRange};
  if (flag == 1 && in.estop_request_seq == 0) return {R::OutOfRange};
  out.seq = in.seq;
  out.send_time_ns = in.send_time_ns;
  out.last_state_seq = in.last_state_seq;
  out.echo_state_time_ns = in.echo_state_time_ns;
  out.pc_hold_ns = in.pc_hold_ns;
  out.estop_wanted = flag == 1;
  out.estop_request_seq = in.estop_request_seq;
  out.monitor_speed_target_pct = in.monitor_speed_target_pct;
  out.monitor_speed_request_seq = in.monitor_speed_request_seq;
  out.beep_level = in.beep_level;
  out.message_code = in.message_code;
  out.feedback_request_seq = in.feedback_request_seq;
  return {};
}

void encode(const Request& in, vigil_wire_Request& out) noexcept {
  out.kind = static_cast<std::uint8_t>(in.kind);
  out.seq = in.seq;
  out.send_time_ns = in.send_time_ns;
  out.monitor_speed_pct = in.monitor_speed_pct;
  out.beep_level = in.beep_level;
  out.message_code = in.message_code;
}
DecodeStatus decode(const vigil_wire_Request& in, Request& out) noexcept {
  if (in.kind != static_cast<std::uint8_t>(RequestKind::MonitorSpeed) &&
      in.kind != static_cast<std::uint8_t>(RequestKind::EStop) &&
      in.kind != static_cast<std::uint8_t>(RequestKind::PendantFeedback)) {
    return {R::UnknownEnum};
  }
  if (const R r = first({in_range(in.monitor_speed_pct, 0.0, 100.0), time_ok(in.send_time_ns)});
      r != R::None) {
    return {r};
  }
  if (in.beep_level > 10) return {R::OutOfRange};
  out.kind = static_cast<RequestKind>(in.kind);
  out.seq = in.seq;
  out.send_time_ns = in.send_time_ns;
  out.monitor_speed_pct = in.monitor_speed_pct;
  out.beep_level = in.beep_level;
  out.message_code = in.message_code;
  return {};
}

void encode(const MotionInstruction& in, vigil_wire_MotionInstruction& out) noexcept {
  std::memset(&out, 0, sizeof out);
  out.seq = in.seq;
  out.send_time_ns = in.send_time_ns;
  encode_move(in.move, out.move);
}
DecodeStatus decode(const vigil_wire_MotionInstruction& in, MotionInstruction& out) noexcept {
  MotionInstruction m;
  m.seq = in.seq;
  m.send_time_ns = in.send_time_ns;
  if (const R r = time_ok(in.send_time_ns); r != R::None) return {r};
  if (const R r = decode_move(in.move, m.move); r != R::None) return {r};
  out = m;
  return {};
}

void encode(const Ack& in, vigil_wire_Ack& out) noexcept {
  out.kind = static_cast<std::uint8_t>(in.kind);
  out.seq = in.seq;
  out.code = static_cast<std::uint8_t>(in.code);
  out.controller_time_ns = in.controller_time_ns;
}
DecodeStatus decode(const vigil_wire_Ack& in, Ack& out) noexcept {
  if (!valid_kind(in.kind) || !known<AckCode>(in.code)) return {R::UnknownEnum};
  if (in.controller_time_ns < 0) return {R::TimeImplausible};
  out.kind = static_cast<RequestKind>(in.kind);
  out.seq = in.seq;
  out.code = static_cast<AckCode>(in.code);
  out.controller_time_ns = in.controller_time_ns;
  return {};
}

namespace {
static_assert(sizeof(vigil_wire_Diagnostics::path_tool_m) / sizeof(double) == kMaxPathPoints * 3);
static_assert(sizeof(vigil_wire_Diagnostics::path_q_rad) / sizeof(double) ==
              kMaxPathPoints * kMaxJoints);
static_assert(sizeof(vigil_wire_DiagPair::name) == kDiagPairChars);

/// Not known (or no violation ahead): NaN on the wire; infinities never leave the encoder.
double finite_or_nan(Scalar v) noexcept { return std::isfinite(v) ? v : std::nan(""); }
/// NaN ("not known") or finite within +-bound.
R nan_or_within(double v, double bound) noexcept {
  if (std::isnan(v)) return R::None;
  if (!std::isfinite(v)) return R::NonFinite;
  return std::fabs(v) <= bound ? R::None : R::OutOfRange;
}

void encode_pair(const DiagPair& in, vigil_wire_DiagPair& out) noexcept {
  out.index = in.index;
  std::memcpy(out.name, in.name.data(), kDiagPairChars);
  out.name[kDiagPairChars - 1] = '\0';
  out.now_m = finite_or_nan(in.now_m);
  out.predicted_m = finite_or_nan(in.predicted_m);
  out.d_low_m = finite_or_nan(in.d_low_m);
  out.d_high_m = finite_or_nan(in.d_high_m);
}
R decode_pair(const vigil_wire_DiagPair& in, DiagPair& out) noexcept {
  if (in.index < -1 || in.index >= static_cast<int>(kMaxPairs)) return R::OutOfRange;
  if (const R r = first({nan_or_within(in.now_m, kMaxAbsPositionM),
                         nan_or_within(in.predicted_m, kMaxAbsPositionM),
                         nan_or_within(in.d_low_m, kMaxAbsPositionM),
                         nan_or_within(in.d_high_m, kMaxAbsPositionM)});
      r != R::None) {
    return r;
  }
  out.index = in.index;
  std::memcpy(out.name.data(), in.name, kDiagPairChars);
  out.name[kDiagPairChars - 1] = '\0';  // an unterminated name is cut, never read past
  out.now_m = in.now_m;
  out.predicted_m = in.predicted_m;
  out.d_low_m = in.d_low_m;
  out.d_high_m = in.d_high_m;
  return R::None;
}
}  // namespace

void encode(const Diagnostics& in, vigil_wire_Diagnostics& out) noexcept {
  std::memset(&out, 0, sizeof out);
  out.state_seq = in.state_seq;
  out.cycle = in.cycle;
  out.publish_time_ns = in.publish_time_ns;
  out.mode = static_cast<std::uint8_t>(in.mode);
  out.dof = in.dof;
  out.path_count = static_cast<std::uint16_t>(std::min<std::size_t>(in.path_count, kMaxPathPoints));
  for (std::size_t i = 0; i < out.path_count; ++i) {
    for (std::size_t k = 0; k < 3; ++k) out.path_tool_m[3 * i + k] = in.path_tool_m[i][k];
    for (std::size_t j = 0; j < kMaxJoints; ++j)
      out.path_q_rad[kMaxJoints * i + j] = in.path_q_rad[i][j];
  }
  out.horizon_s = finite_or_nan(in.horizon_s);
  out.reaction_s = finite_or_nan(in.reaction_s);
  out.queries = in.queries;
  encode_pair(in.worst, out.worst);
  encode_pair(in.closest, out.closest);
  out.decision = static_cast<std::uint8_t>(in.decision);
  out.beep_level = in.beep_level;
  out.set_speed = in.set_speed;
  out.speed_target_pct = in.speed_target_pct;
  out.cause = in.cause;
  out.query_ok = in.query_ok;
}

DecodeStatus decode(const vigil_wire_Diagnostics& in, Diagnostics& out) noexcept {
  if (in.dof == 0 || in.dof > kMaxJoints || in.path_count > kMaxPathPoints) return {R::BadCount};
  if (!known<Mode>(in.mode) || in.decision > static_cast<std::uint8_t>(DiagDecision::EStop) ||
      in.cause > kDiagCauseMax) {
    return {R::UnknownEnum};
  }
  if (in.beep_level > 10) return {R::OutOfRange};
  if (const R r = first({time_ok(in.publish_time_ns), in_range(in.speed_target_pct, 0.0, 100.0),
                         nan_or_within(in.horizon_s, kMaxDelayS),
                         nan_or_within(in.reaction_s, kMaxDelayS)});
      r != R::None) {
    return {r};
  }
  if ((!std::isnan(in.horizon_s) && in.horizon_s < 0.0) ||
      (!std::isnan(in.reaction_s) && in.reaction_s < 0.0)) {
    return {R::OutOfRange};
  }
  Diagnostics d;
  for (std::size_t i = 0; i < in.path_count; ++i) {
    for (std::size_t k = 0; k < 3; ++k) {
      const double v = in.path_tool_m[3 * i + k];
      if (const R r = in_range(v, -kMaxAbsPositionM, kMaxAbsPositionM); r != R::None) return {r};
      d.path_tool_m[i][k] = v;
    }
    for (std::size_t j = 0; j < kMaxJoints; ++j) {
      const double v = in.path_q_rad[kMaxJoints * i + j];
      if (const R r = in_range(v, -kMaxAbsJointRad, kMaxAbsJointRad); r != R::None) return {r};
      d.path_q_rad[i][j] = v;
    }
  }
  if (const R r = first({decode_pair(in.worst, d.worst), decode_pair(in.closest, d.closest)});
      r != R::None)
    return {r};
  d.state_seq = in.state_seq;
  d.cycle = in.cycle;
  d.publish_time_ns = in.publish_time_ns;
  d.mode = static_cast<Mode>(in.mode);
  d.dof = in.dof;
  d.path_count = in.path_count;
  d.horizon_s = in.horizon_s;
  d.reaction_s = in.reaction_s;
  d.queries = in.queries;
  d.decision = static_cast<DiagDecision>(in.decision);
  d.beep_level = in.beep_level;
  d.set_speed = in.set_speed;
  d.speed_target_pct = in.speed_target_pct;
  d.cause = in.cause;
  d.query_ok = in.query_ok;
  out = d;
  return {};
}

}  // namespace vigil::wire
