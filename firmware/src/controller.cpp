// Controller core (docs/firmware.md): modes, stops, AUTO queue, jog, heartbeat, native check.
#include "vigil/firmware/controller.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <initializer_list>
#include <iterator>

#include <Eigen/LU>

#include "vigil/motion/move_planning.hpp"

namespace vigil::firmware {

namespace {

using Vec6 = Eigen::Matrix<Scalar, 6, 1>;
using Mat6 = Eigen::Matrix<Scalar, 6, 6>;

constexpr Scalar kLimitTolRad = 1e-9;        // rounding allowed at a joint limit
constexpr Scalar kJogLimitMarginRad = 1e-6;  // Cartesian jog stops this short of a limit
constexpr Scalar kReachMarginM = 0.01;       // reach sphere: rounding, not a working margin

bool finite(Scalar v) noexcept { return std::isfinite(v); }
bool pct_ok(Scalar p) noexcept { return std::isfinite(p) && p > 0.0 && p <= 100.0; }

bool spec_valid(const MoveSpec& m, std::size_t dof) noexcept {
  if (m.type != MoveType::Joint && m.type != MoveType::Linear && m.type != MoveType::Delay)
    return false;
  if (m.type == MoveType::Delay)
    return finite(m.delay_s) && m.delay_s >= 0.0 && m.delay_s <= 3600.0;
  if (!pct_ok(m.speed_pct) || !pct_ok(m.accel_pct) || !pct_ok(m.decel_pct)) return false;
  if (m.cartesian_target) {
    for (Scalar v : m.p_target_m)
      if (!finite(v)) return false;
    Scalar n2 = 0.0;
    for (Scalar v : m.quat_target_wxyz) {
      if (!finite(v)) return false;
      n2 += v * v;
    }
    if (!(n2 > 1e-12)) return false;
    if (!finite(m.table_target_rad)) return false;
  } else {
    for (std::size_t j = 0; j < dof; ++j)
      if (!finite(m.q_target_rad[j])) return false;
  }
  return true;
}

/// Reach sphere of the arm (docs/firmware.md, "PC motions"): centred on the shoulder (DH frame
/// 0 origin raised by d1), radius the sum of the link lengths past it plus the tool offset.
/// Every reachable tool point lies inside; a target outside can never be reached.
void reach_sphere(const kinematics::ArmKinematics& arm, Vec3& centre, Scalar& radius) noexcept {
  const kinematics::DhParams& d = arm.dh;
  centre = arm.T_world_base * Vec3(0.0, 0.0, d.d1);
  radius = std::fabs(d.a1) + std::fabs(d.a2) + std::hypot(d.a3, d.d4) + std::fabs(d.d6) +
           arm.T_flange_tool.translation().norm() + kReachMarginM;
}

/// A PC motion checked against this controller: well formed, inside the joint limits (joint
/// targets, the table for Cartesian ones) and inside the reach sphere (Cartesian targets).
AckCode host_motion_check(const MoveSpec& m, const ControllerConfig& c) noexcept {
  if (!spec_valid(m, c.dof)) return AckCode::RejectedInvalid;
  if (m.type == MoveType::Delay) return AckCode::Accepted;
  if (m.cartesian_target) {
    if (c.table_q_index >= 0) {
      const auto ti = static_cast<std::size_t>(c.table_q_index);
      if (m.table_target_rad < c.q_min_rad[ti] || m.table_target_rad > c.q_max_rad[ti]) {
        return AckCode::RejectedJointLimit;
      }
    }
    Vec3 centre;
    Scalar radius = 0.0;
    reach_sphere(c.arm, centre, radius);
    const Vec3 p(m.p_target_m[0], m.p_target_m[1], m.p_target_m[2]);
    return (p - centre).norm() <= radius ? AckCode::Accepted : AckCode::RejectedWorkspace;
  }
  for (std::size_t j = 0; j < c.dof; ++j) {
    if (m.q_target_rad[j] < c.q_min_rad[j] - kLimitTolRad ||
        m.q_target_rad[j] > c.q_max_rad[j] + kLimitTolRad) {
      return AckCode::RejectedJointLimit;
    }
  }
  return AckCode::Accepted;
}

Scalar clamp01(Scalar v) noexcept { return std::isfinite(v) ? std::clamp(v, 0.0, 1.0) : 0.0; }

/// The first bad field of a config (what == nullptr: none), with no heap, for the constructor.
struct ConfigProblem {
  ConfigError code;
  const char* what;
};

constexpr ConfigProblem kConfigOk{ConfigError::Dof, nullptr};

bool positive(Scalar v) noexcept { return std::isfinite(v) && v > 0.0; }

/// dof, cycle, table index and every joint's limits and start.
ConfigProblem joint_problem(const ControllerConfig& c) noexcept {
  if (c.dof < kArmJoints || c.dof > kMaxJoints)
    return {ConfigError::Dof, "dof: must be in [6, kMaxJoints]"};
  if (c.cycle_ns <= 0 || c.cycle_ns > 1'000'000'000)
    return {ConfigError::CycleNs, "cycle_ns: must be in (0, 1 s]"};
  if (c.table_q_index != -1 && (c.table_q_index < static_cast<int>(kArmJoints) ||
                                c.table_q_index >= static_cast<int>(c.dof))) {
    return {ConfigError::TableQIndex, "table_q_index: must be -1 or an index in [6, dof)"};
  }
  for (std::size_t j = 0; j < c.dof; ++j) {
    if (!finite(c.q_min_rad[j]) || !finite(c.q_max_rad[j]) || !(c.q_min_rad[j] < c.q_max_rad[j])) {
      return {ConfigError::JointLimits,
              "q_min_rad/q_max_rad: need finite q_min < q_max for every joint"};
    }
    if (!(c.qd_max_rad_s[j] > 0.0) || !finite(c.qd_max_rad_s[j]))
      return {ConfigError::JointLimits, "qd_max_rad_s: must be > 0"};
    if (!(c.qdd_max_rad_s2[j] > 0.0) || !finite(c.qdd_max_rad_s2[j]))
      return {ConfigError::JointLimits, "qdd_max_rad_s2: must be > 0"};
    if (!finite(c.initial_q_rad[j]) || c.initial_q_rad[j] < c.q_min_rad[j] ||
        c.initial_q_rad[j] > c.q_max_rad[j]) {
      return {ConfigError::JointLimits, "initial_q_rad: outside the joint limits"};
    }
  }
  return kConfigOk;
}

/// Cartesian and jog limits, stopping: each rule holds or names its field.
ConfigProblem motion_problem(const ControllerConfig& c) noexcept {
  const auto pos = positive;
  struct Rule {
    bool broken;
    ConfigError code;
    const char* what;
  };
  const Rule rules[] = {
      {!pos(c.linear_speed_max_m_s), ConfigError::CartesianLimits,
       "linear_speed_max_m_s: must be > 0"},
      {!pos(c.linear_accel_max_m_s2), ConfigError::CartesianLimits,
       "linear_accel_max_m_s2: must be > 0"},
      {!pos(c.angular_speed_max_rad_s), ConfigError::CartesianLimits,
       "angular_speed_max_rad_s: must be > 0"},
      {!pos(c.angular_accel_max_rad_s2), ConfigError::CartesianLimits,
       "angular_accel_max_rad_s2: must be > 0"},
      {!pos(c.ik_max_joint_step_rad), ConfigError::CartesianLimits,
       "ik_max_joint_step_rad: must be > 0"},
      {!pos(c.jog_tool_speed_cap_m_s), ConfigError::Jog, "jog_tool_speed_cap_m_s: must be > 0"},
      {!pos(c.jog_angular_speed_max_rad_s), ConfigError::Jog,
       "jog_angular_speed_max_rad_s: must be > 0"},
      {!pct_ok(c.jog_joint_speed_pct_max), ConfigError::Jog,
       "jog_joint_speed_pct_max: must be in (0, 100]"},
      {!pct_ok(c.jog_accel_pct), ConfigError::Jog, "jog_accel_pct: must be in (0, 100]"},
      {!pct_ok(c.estop_decel_pct), ConfigError::Stopping, "estop_decel_pct: must be in (0, 100]"},
      {!pos(c.monitor_speed_slew_pct_per_s), ConfigError::Stopping,
       "monitor_speed_slew_pct_per_s: must be > 0"},
      {!(c.standstill_rad_s >= 0.0) || !finite(c.standstill_rad_s), ConfigError::Stopping,
       "standstill_rad_s: must be >= 0"},
  };
  for (const Rule& r : rules) {
    if (r.broken) return {r.code, r.what};
  }
  return kConfigOk;
}

/// Heartbeat supervision, vibration noise and native obstacles.
ConfigProblem supervision_problem(const ControllerConfig& c) noexcept {
  const auto pos = positive;
  const HeartbeatConfig& h = c.heartbeat;
  if (h.late_ns <= 0 || h.lost_ns <= h.late_ns)
    return {ConfigError::Heartbeat, "heartbeat: need 0 < late_ns < lost_ns"};
  if (h.echo_late_ns <= 0 || h.echo_lost_ns <= h.echo_late_ns)
    return {ConfigError::Heartbeat, "heartbeat: need 0 < echo_late_ns < echo_lost_ns"};
  if (h.nominal_period_ns <= 0)
    return {ConfigError::Heartbeat, "heartbeat.nominal_period_ns: must be > 0"};
  if (!pos(h.ramp_down_per_s) || !pos(h.ramp_up_per_s))
    return {ConfigError::Heartbeat, "heartbeat.ramp_*_per_s: must be > 0"};
  if (!pos(h.curve_exponent) || h.curve_exponent > 10.0)
    return {ConfigError::Heartbeat, "heartbeat.curve_exponent: must be in (0, 10]"};
  const NoiseConfig& n = c.noise;
  if (!(n.amplitude_rad >= 0.0) || !finite(n.amplitude_rad))
    return {ConfigError::Noise, "noise.amplitude_rad: must be >= 0"};
  if (!(n.frequency_hz >= 0.0) || !finite(n.frequency_hz))
    return {ConfigError::Noise, "noise.frequency_hz: must be >= 0"};
  for (const NativeObstacle& o : c.native_obstacles) {
    for (Scalar v : o.center_m)
      if (!finite(v)) return {ConfigError::NativeObstacles, "native_obstacles: non-finite centre"};
    for (Scalar v : o.half_extents_m)
      if (!(v >= 0.0) || !finite(v))
        return {ConfigError::NativeObstacles, "native_obstacles: bad half_extents"};
    if (!(o.radius_m >= 0.0) || !(o.radius_top_m >= 0.0) || !(o.height_m >= 0.0) ||
        !finite(o.radius_m) || !finite(o.radius_top_m) || !finite(o.height_m)) {
      return {ConfigError::NativeObstacles,
              "native_obstacles: radius/height must be finite and >= 0"};
    }
    if (static_cast<int>(o.kind) > static_cast<int>(NativeObstacleKind::Frustum))
      return {ConfigError::NativeObstacles, "native_obstacles: bad kind"};
  }
  return kConfigOk;
}

ConfigProblem first_config_problem(const ControllerConfig& c) noexcept {
  for (auto check : {joint_problem, motion_problem, supervision_problem}) {
    if (const ConfigProblem p = check(c); p.what != nullptr) return p;
  }
  return kConfigOk;
}

}  // namespace

const char* to_string(ConfigError e) noexcept {
  static constexpr const char* kNames[] = {
      "Dof", "CycleNs",  "TableQIndex", "JointLimits", "CartesianLimits",
      "Jog", "Stopping", "Heartbeat",   "Noise",       "NativeObstacles"};
  static_assert(std::size(kNames) == static_cast<std::size_t>(ConfigError::NativeObstacles) + 1);
  const auto i = static_cast<std::size_t>(e);
  return i < std::size(kNames) ? kNames[i] : "Unknown";
}

Status<Error<ConfigError>> check_config(const ControllerConfig& cfg) {
  const ConfigProblem p = first_config_problem(cfg);
  if (p.what == nullptr) return {};
  return Error<ConfigError>{p.code, p.what};
}

motion::MotionLimits motion_limits(const ControllerConfig& c) noexcept {
  return motion::limits_of(c, c.dof, c.table_q_index);
}

motion::MoveRequest move_request(const MoveSpec& spec, const ControllerConfig& cfg) noexcept {
  return motion::move_request(spec, cfg.arm);
}

bool rebuild_move_state(const ControllerConfig& cfg, const MoveSpec& resolved,
                        const JointArray& q_start, Scalar path_s, Scalar path_sd,
                        const JointArray& q_cmd, bool stopping, motion::MoveState& out) noexcept {
  motion::MoveState st;
  if (motion::plan(move_request(resolved, cfg), q_start, cfg.arm, motion_limits(cfg), st) !=
      motion::PlanStatus::Ok) {
    return false;
  }
  st.s = path_s;
  st.sd = path_sd;
  st.q_rad = q_cmd;
  st.stopping = stopping;
  out = st;
  return true;
}

Controller::Controller(const ControllerConfig& cfg) noexcept : cfg_(cfg) {
  if (const char* e = first_config_problem(cfg).what) {
    std::fprintf(stderr, "vigil::firmware::Controller: invalid config: %s\n", e);
    std::abort();
  }
  lim_ = motion_limits(cfg_);
  dt_ = static_cast<Scalar>(cfg_.cycle_ns) * 1e-9;
  q_cmd_ = cfg_.initial_q_rad;
  q_cmd_prev_ = q_cmd_;
  speed_.monitor_cmd_pct = 100.0;
  speed_.monitor_pct = 100.0;
  speed_.slew_pct_per_s = cfg_.monitor_speed_slew_pct_per_s;
  speed_.hb_ramp_up_per_s = cfg_.heartbeat.ramp_up_per_s;
  speed_.hb_ramp_down_per_s = cfg_.heartbeat.ramp_down_per_s;
  speed_.hb_scale = cfg_.heartbeat.enabled ? 0.0 : 1.0;
  speed_.hb_target = speed_.hb_scale;
  supervision_ = cfg_.heartbeat.enabled ? Supervision::Waiting : Supervision::Off;
  rng_ = SplitMix64(cfg_.noise.seed ^ 0x9E3779B97F4A7C15ULL);
  for (std::size_t j = 0; j < kMaxJoints; ++j) {
    noise_phase_[j] = 2.0 * kPi * static_cast<Scalar>(next_random() >> 11) * 0x1.0p-53;
  }
}

bool Controller::load_program(const MoveSpec* moves, std::size_t n) noexcept {
  if (n > kMaxProgramLength || (moves == nullptr && n > 0)) return false;
  for (std::size_t i = 0; i < n; ++i) program_[i] = moves[i];
  program_len_ = n;
  pc_ = 0;
  program_state_ = n > 0 ? ProgramState::Ready : ProgramState::None;
  return true;
}

std::uint64_t Controller::next_random() noexcept { return rng_.next(); }

void Controller::latch(StopReason r, std::uint16_t code) noexcept {
  if (latched_ != StopReason::None) return;  // the first cause is kept
  latched_ = r;
  fault_code_ = code;
}

bool Controller::standstill(const StepInput& in) const noexcept {
  if (move_active_ && move_.sd > 0.0) return false;
  if (jog_.active && jog_.u.sd > 0.0) return false;
  for (std::size_t j = 0; j < cfg_.dof; ++j) {
    if (q_cmd_[j] != q_cmd_prev_[j]) return false;
    if (std::fabs(in.plant.qd_rad_s[j]) > cfg_.standstill_rad_s) return false;
  }
  return true;
}

AckCode Controller::apply_request(const HostMessage& m) noexcept {
  switch (m.kind) {
    case HostMessageKind::Heartbeat:
      break;
    case HostMessageKind::MonitorSpeed:
      if (mode_ != Mode::Auto) return AckCode::RejectedManualMode;
      if (!finite(m.monitor_speed_pct) || m.monitor_speed_pct < 0.0 ||
          m.monitor_speed_pct > 100.0) {
        return AckCode::RejectedOutOfRange;
      }
      monitor_cmd_pct_ = m.monitor_speed_pct;
      break;
    case HostMessageKind::EStop:
      if (latched_ == StopReason::None)
        estop_from_heartbeat_ = false;  // a heartbeat copy sets it again
      latch(StopReason::EStopHost, 0);
      break;
    case HostMessageKind::PendantFeedback:
      if (m.beep_level > 10) return AckCode::RejectedOutOfRange;
      beep_level_ = m.beep_level;
      message_code_ = m.message_code;
      break;
    case HostMessageKind::Motion:
      if (mode_ != Mode::Auto) return AckCode::RejectedManualMode;
      if (latched_ != StopReason::None) return AckCode::RejectedEStopLatched;
      if (const AckCode why = host_motion_check(m.move, cfg_); why != AckCode::Accepted) return why;
      if (!queue_.push(m.move)) return AckCode::RejectedQueueFull;
      break;
  }
  return AckCode::Accepted;
}

void Controller::apply_decision(const HeartbeatDecision& d) noexcept {
  // Each part is the request of that kind with that seq: applied once, as the request would
  // be, if not seen yet. An older decision (seq not newer) never undoes a newer request.
  HostMessage copies[3];
  std::size_t n = 0;
  if (d.estop_wanted && d.estop_seq != 0) {
    copies[n].kind = HostMessageKind::EStop;
    copies[n++].seq = d.estop_seq;
  }
  if (d.monitor_speed_seq != 0) {
    copies[n].kind = HostMessageKind::MonitorSpeed;
    copies[n].seq = d.monitor_speed_seq;
    copies[n++].monitor_speed_pct = d.monitor_speed_pct;
  }
  if (d.feedback_seq != 0) {
    copies[n].kind = HostMessageKind::PendantFeedback;
    copies[n].seq = d.feedback_seq;
    copies[n].beep_level = d.beep_level;
    copies[n++].message_code = d.message_code;
  }
  for (std::size_t i = 0; i < n; ++i) {
    const HostMessage& c = copies[i];
    const auto k = static_cast<std::size_t>(c.kind);
    if (seen_seq_[k] && c.seq <= last_seq_[k]) continue;
    const bool was_latched = latched_ != StopReason::None;
    hb_copy_code_[k] = apply_request(c);
    if (!was_latched && latched_ == StopReason::EStopHost) estop_from_heartbeat_ = true;
    hb_copy_seq_[k] = c.seq;
    seen_seq_[k] = true;
    last_seq_[k] = c.seq;
  }
}

void Controller::note_echo(std::uint32_t state_seq) noexcept {
  if (state_seq == 0) return;  // the PC has seen no state yet
  const EchoEntry& e = echo_ring_[state_seq % kEchoRingCapacity];
  if (e.seq != state_seq) {  // older than the ring, or never published: no echo (fail safe)
    ++echo_unknown_;
    return;
  }
  if (!echo_seen_ || e.time_ns > echo_state_time_ns_) echo_state_time_ns_ = e.time_ns;
  echo_seen_ = true;
}

void Controller::apply_host_messages(const StepInput& in, StepOutput& out) noexcept {
  (void)in;
  for (const HostMessage& m : pending_) {
    const auto k = static_cast<std::size_t>(m.kind);
    Ack ack{m.kind, m.seq, AckCode::Accepted};
    if (k >= seen_seq_.size()) {
      ack.code = AckCode::RejectedInvalid;
      (void)out.acks.push_back(ack);
      continue;
    }
    if (seen_seq_[k] && m.seq <= last_seq_[k]) {
      // The request a heartbeat already carried: acknowledged as it was applied then.
      ack.code = (m.kind != HostMessageKind::Heartbeat && m.seq == hb_copy_seq_[k])
                     ? hb_copy_code_[k]
                     : AckCode::RejectedStale;
      if (m.seq == hb_copy_seq_[k]) hb_copy_seq_[k] = 0;
      (void)out.acks.push_back(ack);
      continue;
    }
    if (m.kind == HostMessageKind::Heartbeat) {
      hb_seen_ = true;
      hb_arrival_ns_ = pending_time_ns_;
      note_echo(m.last_state_seq);
      if (m.decision.estop_wanted) ++heartbeat_estops_;
    } else {
      ack.code = apply_request(m);
    }
    // A request counts as seen (for staleness) whether or not it was accepted.
    seen_seq_[k] = true;
    last_seq_[k] = m.seq;
    (void)out.acks.push_back(ack);
    if (m.kind == HostMessageKind::Heartbeat) apply_decision(m.decision);
  }
  pending_.clear();
}

namespace {

/// Supervision state and curve target of one age on its thresholds (docs/firmware.md).
Supervision age_state(std::int64_t age_ns, std::int64_t late_ns, std::int64_t lost_ns,
                      Scalar exponent, Scalar& target) noexcept {
  if (age_ns <= late_ns) {
    target = 1.0;
    return Supervision::Ok;
  }
  if (age_ns < lost_ns) {
    const Scalar x = static_cast<Scalar>(lost_ns - age_ns) / static_cast<Scalar>(lost_ns - late_ns);
    target = std::pow(clamp01(x), exponent);
    return Supervision::Late;
  }
  target = 0.0;
  return Supervision::Lost;
}

int rank(Supervision s) noexcept {
  return s == Supervision::Late ? 1 : s == Supervision::Lost ? 2 : 0;
}

}  // namespace

void Controller::update_supervision(std::int64_t now_ns) noexcept {
  const HeartbeatConfig& h = cfg_.heartbeat;
  if (!h.enabled) {
    supervision_ = hb_supervision_ = echo_supervision_ = Supervision::Off;
    speed_.hb_target = 1.0;
    hb_age_ns_ = 0;
    echo_age_ns_ = 0;
    hb_hold_ = false;
    return;
  }
  const Supervision before = supervision_;
  // Both ages in the controller's own clock: since the cycle that delivered the newest
  // heartbeat, and since the cycle of the newest state that heartbeats have echoed.
  Scalar hb_target = 0.0;
  Scalar echo_target = 0.0;
  hb_age_ns_ = now_ns - (hb_seen_ ? hb_arrival_ns_ : start_time_ns_);
  echo_age_ns_ = now_ns - (echo_seen_ ? echo_state_time_ns_ : start_time_ns_);
  hb_supervision_ = hb_seen_
                        ? age_state(hb_age_ns_, h.late_ns, h.lost_ns, h.curve_exponent, hb_target)
                        : Supervision::Waiting;
  echo_supervision_ = echo_seen_ ? age_state(echo_age_ns_, h.echo_late_ns, h.echo_lost_ns,
                                             h.curve_exponent, echo_target)
                                 : Supervision::Waiting;
  // The worse of the two: a blind or lagging watchdog counts like a silent one. Until the PC
  // has heard the controller and seen one of its states, nothing moves (Waiting).
  Scalar target = std::min(hb_target, echo_target);
  if (hb_supervision_ == Supervision::Waiting || echo_supervision_ == Supervision::Waiting) {
    supervision_ = Supervision::Waiting;
    target = 0.0;
  } else {
    supervision_ =
        rank(echo_supervision_) > rank(hb_supervision_) ? echo_supervision_ : hb_supervision_;
  }
  if (rank(supervision_) > rank(before)) ++degradations_;
  if (supervision_ == Supervision::Lost) {
    hb_hold_ = true;
    ok_cycles_ = 0;
  } else if (hb_hold_) {
    ok_cycles_ = supervision_ == Supervision::Ok ? ok_cycles_ + 1 : 0;
    if (ok_cycles_ >= h.recover_ok_cycles) hb_hold_ = false;
  }
  speed_.hb_target = hb_hold_ ? 0.0 : target;
  // First heartbeat: nothing has moved yet (Waiting holds all motion), so the scale may
  // start at its target; the path profile's acceleration limit still governs the start.
  // Without this the program would begin under a 1 s ramp that is not a slow-down.
  if (before == Supervision::Waiting && supervision_ == Supervision::Ok && !move_active_ &&
      !jog_.active) {
    speed_.hb_scale = speed_.hb_target;
  }
}

void Controller::publish_next_motion(protocol::MotionState& m) const noexcept {
  m.next = MoveSpec{};
  m.next_delay_s = 0.0;
  Scalar delay = 0.0;
  std::size_t looked = 0;
  // Returns true when `spec` ends the search (a motion found).
  auto consider = [&](const MoveSpec& spec) noexcept {
    ++looked;
    if (spec.type == MoveType::Delay) {
      if (std::isfinite(spec.delay_s) && spec.delay_s > 0.0) delay += spec.delay_s;
      return false;
    }
    if (spec.type != MoveType::Joint && spec.type != MoveType::Linear) return false;
    m.next = spec;
    m.next_delay_s = delay;
    return true;
  };
  for (std::size_t i = 0; i < queue_.size() && looked < kNextMotionLookahead; ++i) {
    if (consider(queue_[i])) return;
  }
  const bool program_feeds =
      program_state_ == ProgramState::Running || program_state_ == ProgramState::Ready;
  if (!program_feeds) return;
  for (std::size_t i = pc_; i < program_len_ && looked < kNextMotionLookahead; ++i) {
    if (consider(program_[i])) return;
  }
}

void Controller::abort_program() noexcept {
  move_active_ = false;
  move_ = motion::MoveState{};
  queue_.clear();
  if (program_state_ == ProgramState::Running) program_state_ = ProgramState::Aborted;
}

void Controller::start_next_move() noexcept {
  if (queue_.empty() && program_state_ == ProgramState::Running) {
    if (pc_ < program_len_) {
      (void)queue_.push(program_[pc_]);
      ++pc_;
    }
  }
  MoveSpec spec;
  if (!queue_.pop(spec)) {
    if (program_state_ == ProgramState::Running && pc_ >= program_len_)
      program_state_ = ProgramState::Completed;
    return;
  }
  if (!spec_valid(spec, cfg_.dof)) {
    latch(StopReason::ProgramError, static_cast<std::uint16_t>(spec.id & 0xFFFF));
    return;
  }
  const auto& arm = cfg_.arm;
  const int t = cfg_.table_q_index;
  if (spec.type == MoveType::Joint || spec.type == MoveType::Linear) {
    if (spec.cartesian_target) {
      // Resolve the tool pose to joints now, nearest to where the robot is (the watchdog
      // predicts the next move with the same motion::resolve_target).
      if (t >= 0) {
        const auto ti = static_cast<std::size_t>(t);
        if (spec.table_target_rad < cfg_.q_min_rad[ti] ||
            spec.table_target_rad > cfg_.q_max_rad[ti]) {
          latch(StopReason::ProgramError, static_cast<std::uint16_t>(t));
          return;
        }
      }
      kinematics::IkStatus ik = kinematics::IkStatus::Unreachable;
      if (!motion::resolve_target(spec, q_cmd_, arm, lim_, spec.q_target_rad, &ik)) {
        latch(ik == kinematics::IkStatus::OutOfLimits ? StopReason::ProgramError
                                                      : StopReason::Unreachable,
              0);
        return;
      }
    } else {
      for (std::size_t j = 0; j < cfg_.dof; ++j) {
        if (spec.q_target_rad[j] < cfg_.q_min_rad[j] || spec.q_target_rad[j] > cfg_.q_max_rad[j]) {
          latch(StopReason::ProgramError, static_cast<std::uint16_t>(j));
          return;
        }
      }
    }
  }
  const motion::MoveRequest req = motion::move_request(spec, arm);
  int fj = -1;
  motion::MoveState st;
  const motion::PlanStatus ps = motion::plan(req, q_cmd_, arm, lim_, st, &fj);
  if (ps != motion::PlanStatus::Ok) {
    const StopReason r = ps == motion::PlanStatus::Unreachable  ? StopReason::Unreachable
                         : ps == motion::PlanStatus::JointLimit ? StopReason::JointLimit
                                                                : StopReason::ProgramError;
    latch(r, static_cast<std::uint16_t>(fj < 0 ? 0 : fj));
    return;
  }
  move_spec_ = spec;
  move_ = st;
  move_active_ = true;
}

void Controller::run_auto() noexcept {
  const bool allow = mode_ == Mode::Auto && latched_ == StopReason::None && !hb_hold_ &&
                     supervision_ != Supervision::Waiting && !jog_.active;
  if (!move_active_) {
    if (!allow) return;
    if (program_state_ == ProgramState::Ready) program_state_ = ProgramState::Running;
    start_next_move();
    if (!move_active_) return;
  } else if (allow && move_.stopping && move_.sd == 0.0) {
    // Resume a held move. If the robot was jogged meanwhile, re-plan from where it is.
    bool moved = false;
    for (std::size_t j = 0; j < cfg_.dof; ++j) moved = moved || q_cmd_[j] != move_.q_rad[j];
    if (moved) {
      motion::MoveRequest req = motion::move_request(move_spec_, cfg_.arm);
      req.delay_s = move_.delay_s * (1.0 - move_.s);
      int fj = -1;
      motion::MoveState st;
      const motion::PlanStatus ps = motion::plan(req, q_cmd_, cfg_.arm, lim_, st, &fj);
      if (ps != motion::PlanStatus::Ok) {
        latch(
            ps == motion::PlanStatus::JointLimit ? StopReason::JointLimit : StopReason::Unreachable,
            static_cast<std::uint16_t>(fj < 0 ? 0 : fj));
        return;
      }
      move_ = st;
    }
  }
  move_.stopping = !allow;
  int fj = -1;
  const motion::StepStatus s = motion::step(move_, cfg_.arm, speed_.scale(), dt_, &fj);
  switch (s) {
    case motion::StepStatus::Moving:
      q_cmd_ = move_.q_rad;
      break;
    case motion::StepStatus::Done:
      q_cmd_ = move_.q_rad;
      move_active_ = false;
      ++instructions_done_;
      if (program_state_ == ProgramState::Running && pc_ >= program_len_ && queue_.empty()) {
        program_state_ = ProgramState::Completed;
      }
      break;
    case motion::StepStatus::Unreachable:
      latch(StopReason::Unreachable, static_cast<std::uint16_t>(fj < 0 ? 0 : fj));
      break;
    case motion::StepStatus::JointLimit:
      latch(StopReason::JointLimit, static_cast<std::uint16_t>(fj < 0 ? 0 : fj));
      break;
  }
}

void Controller::run_jog(const PendantInput& p) noexcept {
  const bool allow = mode_ == Mode::Manual && latched_ == StopReason::None && !hb_hold_ &&
                     supervision_ != Supervision::Waiting && !(move_active_ && move_.sd > 0.0);
  bool key = p.jog_mode != JogMode::None && p.jog_direction != 0 &&
             static_cast<int>(p.jog_mode) <= static_cast<int>(JogMode::Tool);
  if (key) {
    key = p.jog_mode == JogMode::Joint ? p.jog_axis < cfg_.dof : p.jog_axis < 6;
  }
  if (!key) jog_.blocked = false;
  if (!jog_.active) {
    if (!allow || !key || jog_.blocked) return;
    jog_.active = true;
    jog_.mode = p.jog_mode;
    jog_.axis = p.jog_axis;
    jog_.dir = p.jog_direction > 0 ? 1 : -1;
    jog_.u = {};
    jog_.q0 = q_cmd_;
    if (jog_.mode != JogMode::Joint) {
      const Iso3 T = cfg_.arm.tool_pose(motion::arm_part(q_cmd_));
      jog_.p0 = T.translation();
      jog_.r0 = Quat(T.rotation());
      jog_.rotation = jog_.axis >= 3;
      Vec3 e = Vec3::Unit(jog_.axis % 3);
      if (jog_.mode == JogMode::Tool) e = T.rotation() * e;  // constant in world during the jog
      jog_.e = e * static_cast<Scalar>(jog_.dir);
    }
  }
  const bool same = key && p.jog_mode == jog_.mode && p.jog_axis == jog_.axis &&
                    (p.jog_direction > 0 ? 1 : -1) == jog_.dir;
  jog_cycle(p, same, allow);
}

Controller::JogProfile Controller::joint_jog_profile(Scalar pend, const Mat6& J) const noexcept {
  JogProfile f;
  const std::size_t k = jog_.axis;
  f.v_nom = pend * cfg_.jog_joint_speed_pct_max / 100.0 * cfg_.qd_max_rad_s[k];
  if (k < kArmJoints) {
    const Scalar tcp_rate = J.block<3, 1>(0, static_cast<Eigen::Index>(k)).norm();  // m per rad
    if (tcp_rate > 1e-12) f.v_cap = cfg_.jog_tool_speed_cap_m_s / tcp_rate;
  }
  f.accel = cfg_.jog_accel_pct / 100.0 * cfg_.qdd_max_rad_s2[k];
  f.stop_decel = std::max(cfg_.estop_decel_pct / 100.0 * cfg_.qdd_max_rad_s2[k], f.accel);
  // Distance from the start of this jog to the limit ahead: the profile stops exactly there.
  f.remaining = jog_.dir > 0 ? cfg_.q_max_rad[k] - jog_.q0[k] : jog_.q0[k] - cfg_.q_min_rad[k];
  f.remaining = std::max(f.remaining, 0.0);
  return f;
}

Controller::JogProfile Controller::cartesian_jog_profile(Scalar pend,
                                                         const Mat6& J) const noexcept {
  JogProfile f;
  Vec6 twist = Vec6::Zero();
  if (jog_.rotation) {
    twist.tail<3>() = jog_.e;
    f.v_nom = pend * cfg_.jog_angular_speed_max_rad_s;
    f.accel = cfg_.jog_accel_pct / 100.0 * cfg_.angular_accel_max_rad_s2;
    f.stop_decel = std::max(cfg_.estop_decel_pct / 100.0 * cfg_.angular_accel_max_rad_s2, f.accel);
  } else {
    twist.head<3>() = jog_.e;
    f.v_nom = pend * cfg_.jog_tool_speed_cap_m_s;
    f.v_cap = cfg_.jog_tool_speed_cap_m_s;
    f.accel = cfg_.jog_accel_pct / 100.0 * cfg_.linear_accel_max_m_s2;
    f.stop_decel = std::max(cfg_.estop_decel_pct / 100.0 * cfg_.linear_accel_max_m_s2, f.accel);
  }
  const Eigen::PartialPivLU<Mat6> lu(J);
  Vec6 dqdu = Vec6::Zero();
  if (std::fabs(lu.determinant()) > 1e-12) dqdu = lu.solve(twist);
  if (!dqdu.allFinite() || std::fabs(lu.determinant()) <= 1e-12) {
    f.v_cap = 0.0;  // singular: no Cartesian jog from here
    f.remaining = 0.0;
  } else {
    Scalar ahead = motion::kNoEnd;
    for (std::size_t j = 0; j < kArmJoints; ++j) {
      const Scalar r = dqdu[static_cast<Eigen::Index>(j)];
      if (std::fabs(r) > 1e-12) {
        f.v_cap = std::min(
            f.v_cap, cfg_.jog_joint_speed_pct_max / 100.0 * cfg_.qd_max_rad_s[j] / std::fabs(r));
        const Scalar room = r > 0.0 ? cfg_.q_max_rad[j] - kJogLimitMarginRad - q_cmd_[j]
                                    : q_cmd_[j] - (cfg_.q_min_rad[j] + kJogLimitMarginRad);
        ahead = std::min(ahead, std::max(room, 0.0) / std::fabs(r));
      }
    }
    f.remaining = ahead;
  }
  if (std::isfinite(f.remaining)) f.remaining += jog_.u.s;  // end point in the jog coordinate
  return f;
}

bool Controller::jog_joints(Scalar s, bool at_end, const ArmJoints& qa,
                            JointArray& q) const noexcept {
  if (jog_.mode == JogMode::Joint) {
    const std::size_t k = jog_.axis;
    q[k] = jog_.q0[k] + static_cast<Scalar>(jog_.dir) * s;
    if (at_end) q[k] = jog_.dir > 0 ? cfg_.q_max_rad[k] : cfg_.q_min_rad[k];
    q[k] = std::clamp(q[k], cfg_.q_min_rad[k], cfg_.q_max_rad[k]);
    return true;
  }
  Iso3 T = Iso3::Identity();
  if (jog_.rotation) {
    T.linear() = (Quat(Eigen::AngleAxis<Scalar>(s, jog_.e)) * jog_.r0).toRotationMatrix();
    T.translation() = jog_.p0;
  } else {
    T.linear() = jog_.r0.toRotationMatrix();
    T.translation() = jog_.p0 + s * jog_.e;
  }
  ArmJoints sol{};
  bool ok = cfg_.arm.solve_nearest(T, qa, sol);
  for (std::size_t j = 0; ok && j < kArmJoints; ++j) {
    if (std::fabs(sol[j] - qa[j]) > cfg_.ik_max_joint_step_rad) ok = false;
  }
  if (ok)
    for (std::size_t j = 0; j < kArmJoints; ++j) q[j] = sol[j];
  return ok;
}

void Controller::jog_cycle(const PendantInput& p, bool key_same, bool allow) noexcept {
  const Scalar pend = clamp01((finite(p.jog_speed_pct) ? p.jog_speed_pct : 0.0) / 100.0);
  const bool stop_hard = latched_ != StopReason::None || hb_hold_ || mode_ != Mode::Manual;
  const ArmJoints qa = motion::arm_part(q_cmd_);
  const Mat6 J = cfg_.arm.jacobian(qa);
  const JogProfile f =
      jog_.mode == JogMode::Joint ? joint_jog_profile(pend, J) : cartesian_jog_profile(pend, J);

  Scalar target = (allow && key_same) ? std::min(f.v_nom, f.v_cap) * speed_.hb_scale : 0.0;
  const Scalar decel = stop_hard ? f.stop_decel : f.accel;
  motion::PathState u = jog_.u;
  const Scalar u_old = u.s;
  const bool at_end = motion::profile_step(u, target, f.accel, decel, dt_, f.remaining);
  if (!at_end && u.sd > f.v_cap) {  // the cap fell faster than decel: the cap wins
    u.sd = f.v_cap;
    u.s = u_old + f.v_cap * dt_;
  }
  JointArray q = q_cmd_;
  if (u.s != u_old && !jog_joints(u.s, at_end, qa, q)) {
    // Boundary of the reachable/limited space: stop here until the key is released.
    jog_.blocked = true;
    jog_.active = false;
    jog_.u = {};
    return;
  }
  q_cmd_ = q;
  jog_.u = u;
  if (at_end && key_same) jog_.blocked = true;  // reached the limit: wait for a release
  if (u.sd == 0.0 && (target == 0.0 || at_end)) {
    jog_.active = false;
    jog_.u = {};
  }
}

void Controller::native_check() noexcept {
  const Vec3 p = cfg_.arm.tool_pose(motion::arm_part(q_cmd_)).translation();
  for (std::size_t i = 0; i < cfg_.native_obstacles.size(); ++i) {
    const NativeObstacle& o = cfg_.native_obstacles[i];
    const Vec3 c(o.center_m[0], o.center_m[1], o.center_m[2]);
    const Vec3 d = p - c;
    bool in = false;
    const Scalar radial = std::hypot(d.x(), d.y());
    switch (o.kind) {
      case NativeObstacleKind::Box:
        in = std::fabs(d.x()) <= o.half_extents_m[0] && std::fabs(d.y()) <= o.half_extents_m[1] &&
             std::fabs(d.z()) <= o.half_extents_m[2];
        break;
      case NativeObstacleKind::Cylinder:
        in = d.z() >= 0.0 && d.z() <= o.height_m && radial <= o.radius_m;
        break;
      case NativeObstacleKind::Sphere:
        in = d.norm() <= o.radius_m;
        break;
      case NativeObstacleKind::Frustum:
        if (d.z() >= 0.0 && d.z() <= o.height_m && o.height_m > 0.0) {
          in = radial <= o.radius_m + (o.radius_top_m - o.radius_m) * d.z() / o.height_m;
        }
        break;
    }
    if (!std::isfinite(p.x()) || !std::isfinite(p.y()) || !std::isfinite(p.z()))
      in = true;  // fail safe
    if (in && !inside_[i]) latch(StopReason::NativeObstacle, static_cast<std::uint16_t>(i));
    inside_[i] = in;
  }
}

void Controller::step(const StepInput& in, StepOutput& out) noexcept {
  ++cycle_;
  if (!started_) {
    started_ = true;
    start_time_ns_ = in.time_ns;
  }
  out.acks.clear();
  const PendantInput& p = in.pendant;
  mode_ =
      p.mode_switch == Mode::Auto ? Mode::Auto : Mode::Manual;  // unknown values: the safer mode
  if (p.estop_pressed) latch(StopReason::EStopPendant, 0);

  // The state published from the previous cycle's output carries that cycle's time.
  if (in.published_state_seq != 0 && cycle_ > 1) {
    echo_ring_[in.published_state_seq % kEchoRingCapacity] =
        EchoEntry{in.published_state_seq, prev_step_time_ns_};
  }
  prev_step_time_ns_ = in.time_ns;

  apply_host_messages(in, out);
  pending_ = in.host;
  pending_time_ns_ = in.time_ns;

  update_supervision(in.time_ns);

  const bool reset_edge = p.reset_pressed && !prev_reset_;
  const bool start_edge = p.start_pressed && !prev_start_;
  prev_reset_ = p.reset_pressed;
  prev_start_ = p.start_pressed;
  if (reset_edge && latched_ != StopReason::None && !p.estop_pressed && standstill(in)) {
    latched_ = StopReason::None;
    fault_code_ = 0;
  }

  speed_.monitor_cmd_pct = monitor_cmd_pct_;
  speed_.step(dt_);

  q_cmd_prev_ = q_cmd_;
  if (jog_.active || mode_ == Mode::Manual) run_jog(p);
  run_auto();

  // A fault stop flushes the queue once the robot stands (the program is aborted).
  if (latched_ != StopReason::None && (!move_active_ || move_.sd == 0.0) &&
      (move_active_ || !queue_.empty() || program_state_ == ProgramState::Running)) {
    abort_program();
  }
  if (start_edge && mode_ == Mode::Auto && latched_ == StopReason::None && program_len_ > 0 &&
      program_state_ != ProgramState::Running && !move_active_) {
    pc_ = 0;
    program_state_ = ProgramState::Running;
  }

  // Last line of defence: never command beyond a joint limit.
  for (std::size_t j = 0; j < cfg_.dof; ++j) {
    if (q_cmd_[j] > cfg_.q_max_rad[j] + kLimitTolRad ||
        q_cmd_[j] < cfg_.q_min_rad[j] - kLimitTolRad) {
      latch(StopReason::JointLimit, static_cast<std::uint16_t>(j));
    }
    q_cmd_[j] = std::clamp(q_cmd_[j], cfg_.q_min_rad[j], cfg_.q_max_rad[j]);
  }
  native_check();
  fill_output(in, out);
}

// Measured joints as the plant gives them, with the configured sensor noise added.
void Controller::fill_measured(const StepInput& in, StepOutput& out) noexcept {
  out.q_meas_rad = in.plant.q_rad;
  out.qd_meas_rad_s = in.plant.qd_rad_s;
  if (!cfg_.noise.enabled || !(cfg_.noise.amplitude_rad > 0.0)) return;
  const Scalar t = static_cast<Scalar>(in.time_ns) * 1e-9;
  const Scalar w = 2.0 * kPi * cfg_.noise.frequency_hz;
  const Scalar a = cfg_.noise.amplitude_rad;
  for (std::size_t j = 0; j < cfg_.dof; ++j) {
    const Scalar white = (static_cast<Scalar>(next_random() >> 11) * 0x1.0p-53) * 2.0 - 1.0;
    out.q_meas_rad[j] += a * std::sin(w * t + noise_phase_[j]) + 0.25 * a * white;
    out.qd_meas_rad_s[j] += a * w * std::cos(w * t + noise_phase_[j]);
  }
}

// The current move (or the standing robot), its executor and the next one the watchdog should
// predict.
void Controller::fill_motion(protocol::MotionState& m, CurrentMotion& x) const noexcept {
  x.active = move_active_;
  x.speed = speed_;
  m.queue_length = static_cast<std::uint32_t>(queue_.size());
  if (move_active_) {
    m.spec = move_spec_;
    m.q_start_rad = move_.q_start_rad;
    m.q_dest_rad = move_.q_dest_rad;
    m.path_s = move_.s;
    m.path_sd_per_s = move_.sd;
    m.stopping = move_.stopping;
    x.held = move_.stopping && move_.sd == 0.0;
    x.state = move_;
  } else {
    m.spec = MoveSpec{};
    m.q_start_rad = q_cmd_;
    m.q_dest_rad = q_cmd_;
    m.path_s = 0.0;
    m.path_sd_per_s = 0.0;
    m.stopping = false;
    x.held = false;
    x.state = motion::MoveState{};
  }
  publish_next_motion(m);
}

// Stop reason (a heartbeat hold counts as a stop), stop counters and the program's state.
void Controller::fill_stop_and_program(StepOutput& out) noexcept {
  StopReason reason = latched_;
  if (reason == StopReason::None && hb_hold_) reason = StopReason::HeartbeatLost;
  if (reason != StopReason::None) last_stop_ = reason;
  if (reason != StopReason::None && prev_reason_ == StopReason::None) ++stops_;
  prev_reason_ = reason;
  out.stop_reason = reason;
  out.fault_code = latched_ != StopReason::None ? fault_code_ : 0;
  out.last_stop_reason = last_stop_;
  out.stops = stops_;
  out.instructions_done = instructions_done_;
  out.program_idle = !move_active_ && queue_.empty() && program_state_ != ProgramState::Running &&
                     program_state_ != ProgramState::Ready;
  out.program_state = program_state_;
  out.program_counter = static_cast<std::uint32_t>(pc_);
}

void Controller::fill_output(const StepInput& in, StepOutput& out) noexcept {
  out.cycle = cycle_;
  out.controller_time_ns = in.time_ns;
  out.publish_time_ns = in.time_ns;  // the link stamps its own
  out.dof = static_cast<std::uint8_t>(cfg_.dof);
  out.q_cmd_rad = q_cmd_;
  for (std::size_t j = 0; j < kMaxJoints; ++j) {
    out.qd_cmd_rad_s[j] = j < cfg_.dof ? (q_cmd_[j] - q_cmd_prev_[j]) / dt_ : 0.0;
  }
  fill_measured(in, out);
  const Iso3 T = cfg_.arm.tool_pose(motion::arm_part(out.q_meas_rad));
  const Quat r(T.rotation());
  out.tool_p_m = {T.translation().x(), T.translation().y(), T.translation().z()};
  out.tool_quat_wxyz = {r.w(), r.x(), r.y(), r.z()};
  out.mode = mode_;
  out.estop_latched = latched_ != StopReason::None;
  bool moving = false;
  for (std::size_t j = 0; j < cfg_.dof; ++j)
    moving = moving || std::fabs(out.qd_cmd_rad_s[j]) > cfg_.standstill_rad_s;
  out.moving = moving;
  out.monitor_speed_cmd_pct = monitor_cmd_pct_;
  out.monitor_speed_eff_pct = speed_.monitor_pct * speed_.hb_scale;
  out.heartbeat_scale = speed_.hb_scale;
  out.heartbeat_target = speed_.hb_target;
  out.monitor_speed_slewed_pct = speed_.monitor_pct;
  out.heartbeat_age_ns = hb_age_ns_;
  out.supervision = supervision_;
  out.heartbeat_supervision = hb_supervision_;
  out.echo_supervision = echo_supervision_;
  out.echo_age_ns = echo_age_ns_;
  out.echo_unknown = echo_unknown_;
  out.heartbeat_estops = heartbeat_estops_;
  out.estop_from_heartbeat = estop_from_heartbeat_;
  out.degradations = degradations_;
  fill_motion(out.motion, out.current);
  out.jog_mode = jog_.active ? jog_.mode : JogMode::None;
  fill_stop_and_program(out);
  out.jog_blocked = jog_.blocked;
  out.beep_level = beep_level_;
  out.message_code = message_code_;
}

}  // namespace vigil::firmware
