// C sample <-> C++ message conversions. Each message has one field table (a `*_fields`
// function) that names every field once with its check; Encoder runs it C++ -> IDL, Decoder runs
// it IDL -> C++ and stops at the first failing check, in table order (docs/link.md,
// "Validation").
#include "vigil/wire/codec.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

namespace vigil::wire {
namespace {

using R = RejectReason;
constexpr Scalar kQuatComponentMax = 1.0 + 1e-3;  // unit quaternion components, with rounding
constexpr std::uint8_t kMaxBeepLevel = 10;

/// Not known (or no violation ahead): NaN on the wire; infinities never leave the encoder.
double finite_or_nan(Scalar v) noexcept { return std::isfinite(v) ? v : std::nan(""); }

/// C++ -> IDL: every mapping copies; checks are the decoder's business.
struct Encoder {
  template <typename T, typename W>
  void plain(const T& c, W& w) noexcept {
    w = c;
  }
  template <typename T, typename W>
  void at_most(const T& c, W& w, W, R = R::OutOfRange) noexcept {
    w = c;
  }
  void joints(const std::uint8_t& c, std::uint8_t& w) noexcept { w = c; }
  void count(const std::uint16_t& c, std::uint16_t& w, std::uint16_t max) noexcept {
    w = std::min(c, max);  // never more entries than the sample holds
  }
  template <protocol::NamedEnum E>
  void named(const E& c, std::uint8_t& w) noexcept {
    w = static_cast<std::uint8_t>(c);
  }
  template <typename E>
  void code(const E& c, std::uint8_t& w, E) noexcept {
    w = static_cast<std::uint8_t>(c);
  }
  void request_kind(const RequestKind& c, std::uint8_t& w) noexcept { named(c, w); }
  void flag(const bool& c, bool& w) noexcept { w = c; }
  void number(const Scalar& c, double& w, double, double) noexcept { w = c; }
  void nan_or_within(const Scalar& c, double& w, double) noexcept { w = finite_or_nan(c); }
  void time(const std::int64_t& c, std::int64_t& w,
            std::int64_t = std::numeric_limits<std::int64_t>::max()) noexcept {
    w = c;
  }
  template <std::size_t N>
  void array(const std::array<Scalar, N>& c, double (&w)[N], Scalar) noexcept {
    for (std::size_t i = 0; i < N; ++i) w[i] = c[i];
  }
  template <typename T, std::size_t N>
  void text(const std::array<T, N>& c, T (&w)[N]) noexcept {
    std::memcpy(w, c.data(), N);
    w[N - 1] = '\0';
  }
  template <typename T, std::size_t N>
  void bytes(const std::array<T, N>& c, T (&w)[N]) noexcept {
    std::memcpy(w, c.data(), N);
  }
  void check(bool, R) noexcept {}
};

/// IDL -> C++: each mapping checks the wire value first; after the first failure nothing more
/// is read or written, and `reason` says why.
struct Decoder {
  R reason = R::None;

  [[nodiscard]] bool failed() const noexcept { return reason != R::None; }
  void check(bool bad, R why) noexcept {
    if (!failed() && bad) reason = why;
  }
  template <typename T, typename W>
  void plain(T& c, const W& w) noexcept {
    if (!failed()) c = w;
  }
  /// An unsigned number at most max (beep level: OutOfRange; a code: UnknownEnum).
  template <typename T, typename W>
  void at_most(T& c, const W& w, W max, R why = R::OutOfRange) noexcept {
    check(w > max, why);
    plain(c, w);
  }
  /// The valid entries of the joint arrays: 1..kMaxJoints.
  void joints(std::uint8_t& c, const std::uint8_t& w) noexcept {
    check(w == 0 || w > kMaxJoints, R::BadCount);
    plain(c, w);
  }
  /// A count of valid entries: 0..max.
  void count(std::uint16_t& c, const std::uint16_t& w, std::uint16_t max) noexcept {
    check(w > max, R::BadCount);
    plain(c, w);
  }
  /// A wire number that the protocol enum E's name table lists.
  template <protocol::NamedEnum E>
  void named(E& c, const std::uint8_t& w) noexcept {
    check(!protocol::from_raw<E>(w).has_value(), R::UnknownEnum);
    if (!failed()) c = static_cast<E>(w);
  }
  template <typename E>
  void code(E& c, const std::uint8_t& w, E max) noexcept {
    check(w > static_cast<std::uint8_t>(max), R::UnknownEnum);
    if (!failed()) c = static_cast<E>(w);
  }
  /// The kinds a request may carry (heartbeats and motions have their own topics).
  void request_kind(RequestKind& c, const std::uint8_t& w) noexcept {
    check(w != static_cast<std::uint8_t>(RequestKind::MonitorSpeed) &&
              w != static_cast<std::uint8_t>(RequestKind::EStop) &&
              w != static_cast<std::uint8_t>(RequestKind::PendantFeedback),
          R::UnknownEnum);
    if (!failed()) c = static_cast<RequestKind>(w);
  }
  /// A boolean read as a byte: one holding another value than 0 or 1 must not be loaded.
  void flag(bool& c, const bool& w) noexcept {
    std::uint8_t raw = 0;
    static_assert(sizeof w == 1);
    std::memcpy(&raw, &w, 1);
    check(raw > 1, R::UnknownEnum);
    if (!failed()) c = raw == 1;
  }
  /// Finite and within [lo, hi].
  void number(Scalar& c, const double& w, double lo, double hi) noexcept {
    check(!std::isfinite(w), R::NonFinite);
    check(!(w >= lo && w <= hi), R::OutOfRange);
    plain(c, w);
  }
  /// NaN ("not known") or finite within +-bound.
  void nan_or_within(Scalar& c, const double& w, double bound) noexcept {
    if (!std::isnan(w)) {
      check(!std::isfinite(w), R::NonFinite);
      check(std::fabs(w) > bound, R::OutOfRange);
    }
    plain(c, w);
  }
  /// A time or duration: 0..max.
  void time(std::int64_t& c, const std::int64_t& w,
            std::int64_t max = std::numeric_limits<std::int64_t>::max()) noexcept {
    check(w < 0 || w > max, R::TimeImplausible);
    plain(c, w);
  }
  /// A finite array whose entries all lie within +-bound.
  template <std::size_t N>
  void array(std::array<Scalar, N>& c, const double (&w)[N], Scalar bound) noexcept {
    for (std::size_t i = 0; i < N && !failed(); ++i) {
      check(!std::isfinite(w[i]), R::NonFinite);
      check(std::fabs(w[i]) > bound, R::OutOfRange);
      plain(c[i], w[i]);
    }
  }
  /// Characters, NUL-terminated: an unterminated text is cut, never read past.
  template <typename T, std::size_t N>
  void text(std::array<T, N>& c, const T (&w)[N]) noexcept {
    if (failed()) return;
    std::memcpy(c.data(), w, N);
    c[N - 1] = '\0';
  }
  template <typename T, std::size_t N>
  void bytes(std::array<T, N>& c, const T (&w)[N]) noexcept {
    if (!failed()) std::memcpy(c.data(), w, N);
  }
};

// The field tables. M is Encoder (C const) or Decoder (W const); the order is the order of the
// decoder's checks.

template <typename M, typename C, typename W>
void move_fields(M& m, C& c, W& w) noexcept {
  m.named(c.type, w.type);
  m.plain(c.cartesian_target, w.cartesian_target);
  m.array(c.q_target_rad, w.q_target_rad, kMaxAbsJointRad);
  m.array(c.p_target_m, w.p_target_m, kMaxAbsPositionM);
  m.array(c.quat_target_wxyz, w.quat_target_wxyz, kQuatComponentMax);
  m.number(c.table_target_rad, w.table_target_rad, -kMaxAbsJointRad, kMaxAbsJointRad);
  m.number(c.speed_pct, w.speed_pct, 0.0, 100.0);
  m.number(c.accel_pct, w.accel_pct, 0.0, 100.0);
  m.number(c.decel_pct, w.decel_pct, 0.0, 100.0);
  m.number(c.delay_s, w.delay_s, 0.0, kMaxDelayS);
  m.plain(c.id, w.id);
}

/// The state's counts, enumerations and arrays (checked first).
template <typename M, typename C, typename W>
void state_shape_fields(M& m, C& c, W& w) noexcept {
  m.joints(c.dof, w.dof);
  m.named(c.mode, w.mode);
  m.named(c.supervision, w.supervision);
  m.named(c.echo_supervision, w.echo_supervision);
  m.named(c.stop_reason, w.stop_reason);
  m.array(c.q_cmd_rad, w.q_cmd_rad, kMaxAbsJointRad);
  m.array(c.q_meas_rad, w.q_meas_rad, kMaxAbsJointRad);
  m.array(c.qd_meas_rad_s, w.qd_meas_rad_s, kMaxAbsJointSpeedRadS);
  m.array(c.tool_p_m, w.tool_p_m, kMaxAbsPositionM);
  m.array(c.tool_quat_wxyz, w.tool_quat_wxyz, kQuatComponentMax);
  m.array(c.motion.q_start_rad, w.motion_q_start_rad, kMaxAbsJointRad);
  m.array(c.motion.q_dest_rad, w.motion_q_dest_rad, kMaxAbsJointRad);
}

/// The state's numbers, times and moves.
template <typename M, typename C, typename W>
void state_value_fields(M& m, C& c, W& w) noexcept {
  m.number(c.monitor_speed_cmd_pct, w.monitor_speed_cmd_pct, 0.0, 100.0);
  m.number(c.monitor_speed_eff_pct, w.monitor_speed_eff_pct, 0.0, 100.0);
  m.number(c.monitor_speed_slewed_pct, w.monitor_speed_slewed_pct, 0.0, 100.0);
  m.number(c.heartbeat_scale, w.heartbeat_scale, 0.0, 1.0);
  m.number(c.heartbeat_target, w.heartbeat_target, 0.0, 1.0);
  m.number(c.motion.path_s, w.motion_path_s, -1e-6, kQuatComponentMax);
  m.number(c.motion.path_sd_per_s, w.motion_path_sd_per_s, -1e6, 1e6);
  m.number(c.motion.next_delay_s, w.motion_next_delay_s, 0.0, kMaxDelayS * 8.0);
  m.time(c.controller_time_ns, w.controller_time_ns);
  m.time(c.publish_time_ns, w.publish_time_ns);
  m.time(c.echo_heartbeat_send_time_ns, w.echo_heartbeat_send_time_ns);
  m.time(c.echo_hold_ns, w.echo_hold_ns);
  m.time(c.heartbeat_age_ns, w.heartbeat_age_ns);
  m.time(c.echo_age_ns, w.echo_age_ns);
  m.at_most(c.motion.queue_length, w.motion_queue_length,
            static_cast<std::uint32_t>(kMotionQueueCapacity));
  m.at_most(c.beep_level, w.beep_level, kMaxBeepLevel);
  move_fields(m, c.motion.spec, w.motion_spec);
  move_fields(m, c.motion.next, w.motion_next);
}

/// The state's fields without a check of their own.
template <typename M, typename C, typename W>
void state_plain_fields(M& m, C& c, W& w) noexcept {
  m.plain(c.seq, w.seq);
  m.plain(c.cycle, w.cycle);
  m.plain(c.estop_latched, w.estop_latched);
  m.plain(c.moving, w.moving);
  m.plain(c.degradations, w.degradations);
  m.plain(c.motion.stopping, w.motion_stopping);
  m.plain(c.fault_code, w.fault_code);
  m.plain(c.instructions_done, w.instructions_done);
  m.plain(c.program_idle, w.program_idle);
  m.plain(c.message_code, w.message_code);
  m.plain(c.echo_heartbeat_seq, w.echo_heartbeat_seq);
  static_assert(sizeof w.cell_fingerprint == kCellFingerprintBytes &&
                sizeof w.cell_label == kCellLabelChars);
  m.bytes(c.cell_fingerprint, w.cell_fingerprint);
  m.text(c.cell_label, w.cell_label);
}

template <typename M, typename C, typename W>
void fields(M& m, C& c, W& w, const RobotState*) noexcept {
  state_shape_fields(m, c, w);
  state_value_fields(m, c, w);
  state_plain_fields(m, c, w);
}

template <typename M, typename C, typename W>
void fields(M& m, C& c, W& w, const Heartbeat*) noexcept {
  m.time(c.send_time_ns, w.send_time_ns);
  m.time(c.echo_state_time_ns, w.echo_state_time_ns);
  m.time(c.pc_hold_ns, w.pc_hold_ns, kMaxHoldNs);
  // The decision: a boolean is 0 or 1 on the wire, the target a percentage, the beep 0..10,
  // and an e-stop wanted names the request that carried it.
  m.flag(c.estop_wanted, w.estop_wanted);
  m.number(c.monitor_speed_target_pct, w.monitor_speed_target_pct, 0.0, 100.0);
  m.at_most(c.beep_level, w.beep_level, kMaxBeepLevel);
  m.plain(c.estop_request_seq, w.estop_request_seq);
  m.check(c.estop_wanted && c.estop_request_seq == 0, R::OutOfRange);
  m.plain(c.seq, w.seq);
  m.plain(c.last_state_seq, w.last_state_seq);
  m.plain(c.monitor_speed_request_seq, w.monitor_speed_request_seq);
  m.plain(c.message_code, w.message_code);
  m.plain(c.feedback_request_seq, w.feedback_request_seq);
}

template <typename M, typename C, typename W>
void fields(M& m, C& c, W& w, const Request*) noexcept {
  m.request_kind(c.kind, w.kind);
  m.number(c.monitor_speed_pct, w.monitor_speed_pct, 0.0, 100.0);
  m.time(c.send_time_ns, w.send_time_ns);
  m.at_most(c.beep_level, w.beep_level, kMaxBeepLevel);
  m.plain(c.seq, w.seq);
  m.plain(c.message_code, w.message_code);
}

template <typename M, typename C, typename W>
void fields(M& m, C& c, W& w, const MotionInstruction*) noexcept {
  m.time(c.send_time_ns, w.send_time_ns);
  move_fields(m, c.move, w.move);
  m.plain(c.seq, w.seq);
}

template <typename M, typename C, typename W>
void fields(M& m, C& c, W& w, const Ack*) noexcept {
  m.named(c.kind, w.kind);
  m.named(c.code, w.code);
  m.time(c.controller_time_ns, w.controller_time_ns);
  m.plain(c.seq, w.seq);
}

template <typename M, typename C, typename W>
void pair_fields(M& m, C& c, W& w) noexcept {
  m.check(w.index < -1 || w.index >= static_cast<int>(kMaxPairs), R::OutOfRange);
  m.nan_or_within(c.now_m, w.now_m, kMaxAbsPositionM);
  m.nan_or_within(c.predicted_m, w.predicted_m, kMaxAbsPositionM);
  m.nan_or_within(c.d_low_m, w.d_low_m, kMaxAbsPositionM);
  m.nan_or_within(c.d_high_m, w.d_high_m, kMaxAbsPositionM);
  m.plain(c.index, w.index);
  static_assert(sizeof w.name == kDiagPairChars);
  m.text(c.name, w.name);
}

/// The valid path points (w.path_count, already mapped and at most kMaxPathPoints).
template <typename M, typename C, typename W>
void path_fields(M& m, C& c, W& w) noexcept {
  static_assert(sizeof w.path_tool_m / sizeof(double) == kMaxPathPoints * 3);
  static_assert(sizeof w.path_q_rad / sizeof(double) == kMaxPathPoints * kMaxJoints);
  const std::size_t n = std::min<std::size_t>(w.path_count, kMaxPathPoints);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t k = 0; k < 3; ++k) {
      m.number(c.path_tool_m[i][k], w.path_tool_m[3 * i + k], -kMaxAbsPositionM, kMaxAbsPositionM);
    }
    for (std::size_t j = 0; j < kMaxJoints; ++j) {
      m.number(c.path_q_rad[i][j], w.path_q_rad[kMaxJoints * i + j], -kMaxAbsJointRad,
               kMaxAbsJointRad);
    }
  }
}

template <typename M, typename C, typename W>
void fields(M& m, C& c, W& w, const Diagnostics*) noexcept {
  m.joints(c.dof, w.dof);
  m.count(c.path_count, w.path_count, static_cast<std::uint16_t>(kMaxPathPoints));
  m.named(c.mode, w.mode);
  m.code(c.decision, w.decision, DiagDecision::EStop);
  m.at_most(c.cause, w.cause, kDiagCauseMax, R::UnknownEnum);
  m.at_most(c.beep_level, w.beep_level, kMaxBeepLevel);
  m.time(c.publish_time_ns, w.publish_time_ns);
  m.number(c.speed_target_pct, w.speed_target_pct, 0.0, 100.0);
  m.nan_or_within(c.horizon_s, w.horizon_s, kMaxDelayS);
  m.nan_or_within(c.reaction_s, w.reaction_s, kMaxDelayS);
  m.check(w.horizon_s < 0.0 || w.reaction_s < 0.0, R::OutOfRange);  // NaN compares false
  path_fields(m, c, w);
  pair_fields(m, c.worst, w.worst);
  pair_fields(m, c.closest, w.closest);
  m.plain(c.state_seq, w.state_seq);
  m.plain(c.cycle, w.cycle);
  m.plain(c.queries, w.queries);
  m.plain(c.set_speed, w.set_speed);
  m.plain(c.query_ok, w.query_ok);
}

template <typename Msg, typename Sample>
void encode_with_table(const Msg& in, Sample& out) noexcept {
  std::memset(&out, 0, sizeof out);
  Encoder m;
  fields(m, in, out, &in);
}

/// Decodes into a copy, so that `out` is untouched by a rejected sample.
template <typename Msg, typename Sample>
DecodeStatus decode_with_table(const Sample& in, Msg& out) noexcept {
  Msg decoded{};
  Decoder m;
  fields(m, decoded, in, &decoded);
  if (m.failed()) return {m.reason};
  out = decoded;
  return {};
}

}  // namespace

void encode(const RobotState& in, vigil_wire_RobotState& out) noexcept {
  encode_with_table(in, out);
}
void encode(const Heartbeat& in, vigil_wire_Heartbeat& out) noexcept { encode_with_table(in, out); }
void encode(const Request& in, vigil_wire_Request& out) noexcept { encode_with_table(in, out); }
void encode(const MotionInstruction& in, vigil_wire_MotionInstruction& out) noexcept {
  encode_with_table(in, out);
}
void encode(const Ack& in, vigil_wire_Ack& out) noexcept { encode_with_table(in, out); }
void encode(const Diagnostics& in, vigil_wire_Diagnostics& out) noexcept {
  encode_with_table(in, out);
}

DecodeStatus decode(const vigil_wire_RobotState& in, RobotState& out) noexcept {
  return decode_with_table(in, out);
}
DecodeStatus decode(const vigil_wire_Heartbeat& in, Heartbeat& out) noexcept {
  return decode_with_table(in, out);
}
DecodeStatus decode(const vigil_wire_Request& in, Request& out) noexcept {
  return decode_with_table(in, out);
}
DecodeStatus decode(const vigil_wire_MotionInstruction& in, MotionInstruction& out) noexcept {
  return decode_with_table(in, out);
}
DecodeStatus decode(const vigil_wire_Ack& in, Ack& out) noexcept {
  return decode_with_table(in, out);
}
DecodeStatus decode(const vigil_wire_Diagnostics& in, Diagnostics& out) noexcept {
  return decode_with_table(in, out);
}

}  // namespace vigil::wire
