// Test rig for the controller core: reference config, ideal plant, virtual time.
#pragma once

#include <cmath>
#include <cstring>
#include <memory>

#include "vigil/firmware/controller.hpp"

namespace vigil::firmware::test {

inline constexpr std::int64_t kCycleNs = 16'000'000;
inline constexpr Scalar kDt = 0.016;

/// A pose well inside the workspace, away from singularities (q5 != 0).
inline JointArray home_q() { return {0.2, -1.2, 3.1, 0.3, 0.9, 0.1, 0.0, 0.0}; }

inline ControllerConfig reference_config() {
  ControllerConfig c;
  c.dof = 7;
  c.table_q_index = 6;
  c.arm.T_flange_tool = Iso3::Identity();
  c.arm.T_flange_tool.translation() = Vec3(0.0, 0.0, 0.12);  // laser probe
  for (std::size_t j = 0; j < kArmJoints; ++j) {
    c.q_min_rad[j] = c.arm.q_min[j];
    c.q_max_rad[j] = c.arm.q_max[j];
    c.qd_max_rad_s[j] = c.arm.qd_max[j];
    c.qdd_max_rad_s2[j] = 3.0 * c.arm.qd_max[j];
  }
  c.q_min_rad[6] = -kPi;
  c.q_max_rad[6] = kPi;
  c.qd_max_rad_s[6] = 1.5;
  c.qdd_max_rad_s2[6] = 3.0;
  c.initial_q_rad = home_q();
  c.heartbeat.enabled = false;
  return c;
}

/// The reference config with heartbeat and echo supervision on (the defaults of docs/firmware.md).
inline ControllerConfig supervised_config() {
  ControllerConfig c = reference_config();
  c.heartbeat.enabled = true;
  return c;
}

/// A joint target far from home (a long J1 move).
inline JointArray far_q() {
  JointArray q = home_q();
  q[0] -= 2.8;
  return q;
}

/// Controller + ideal plant (q_meas = q_cmd of the previous cycle), virtual time.
struct Rig {
  explicit Rig(const ControllerConfig& cfg = reference_config())
      : ctl(std::make_unique<Controller>(cfg)), out(std::make_unique<StepOutput>()) {
    std::memset(static_cast<void*>(out.get()), 0, sizeof(StepOutput));
    in.plant.q_rad = cfg.initial_q_rad;
    out->q_cmd_rad = cfg.initial_q_rad;
    prev_q = cfg.initial_q_rad;
    in.pendant.mode_switch = Mode::Auto;
  }
  /// One cycle; host messages in `in.host` are consumed.
  const StepOutput& step() {
    in.time_ns = t_ns;
    in.plant.q_rad = out->q_cmd_rad;
    for (std::size_t j = 0; j < kMaxJoints; ++j)
      in.plant.qd_rad_s[j] = (out->q_cmd_rad[j] - prev_q[j]) / kDt;
    prev_q = out->q_cmd_rad;
    ctl->step(in, *out);
    in.host.clear();
    // The link publishes every publish_every cycles, from the first: the next step learns the seq.
    in.published_state_seq = (cycles++ % publish_every == 0) ? ++state_seq : 0;
    t_ns += kCycleNs;
    return *out;
  }
  void run(int n) {
    for (int i = 0; i < n; ++i) step();
  }
  /// Steps until pred(out) or max cycles; returns cycles run.
  template <typename Pred>
  int run_until(Pred pred, int max_cycles) {
    for (int i = 0; i < max_cycles; ++i) {
      step();
      if (pred(*out)) return i + 1;
    }
    return -1;
  }
  void send(const HostMessage& m) { (void)in.host.push_back(m); }
  /// MANUAL with a jog key held at pendant 100 %.
  void hold_jog_key(JogMode mode, std::uint8_t axis) {
    in.pendant.mode_switch = Mode::Manual;
    in.pendant.jog_mode = mode;
    in.pendant.jog_axis = axis;
    in.pendant.jog_direction = 1;
    in.pendant.jog_speed_pct = 100;
  }
  /// A heartbeat that echoes the newest published state (as a watchdog that sees every state).
  void heartbeat() { heartbeat_echoing(state_seq); }
  void heartbeat_echoing(std::uint32_t last_state_seq,
                         const HeartbeatDecision& d = HeartbeatDecision{}) {
    HostMessage m;
    m.kind = HostMessageKind::Heartbeat;
    m.seq = ++hb_seq;
    m.last_state_seq = last_state_seq;
    m.decision = d;
    send(m);
  }

  std::unique_ptr<Controller> ctl;
  std::unique_ptr<StepOutput> out;
  StepInput in{};
  JointArray prev_q{};
  std::int64_t t_ns = 0;
  std::uint32_t hb_seq = 0;
  std::uint32_t publish_every = 2;  ///< cycles per published state
  std::uint32_t state_seq = 0;      ///< newest published state
  std::uint32_t cycles = 0;
};

inline MoveSpec joint_move(const JointArray& q, Scalar speed = 100.0) {
  MoveSpec m;
  m.type = MoveType::Joint;
  m.q_target_rad = q;
  m.speed_pct = speed;
  return m;
}

inline MoveSpec linear_to(const Iso3& T, Scalar table = 0.0, Scalar speed = 100.0) {
  MoveSpec m;
  m.type = MoveType::Linear;
  m.cartesian_target = true;
  m.p_target_m = {T.translation().x(), T.translation().y(), T.translation().z()};
  const Quat r(T.rotation());
  m.quat_target_wxyz = {r.w(), r.x(), r.y(), r.z()};
  m.table_target_rad = table;
  m.speed_pct = speed;
  return m;
}

inline HostMessage motion_msg(const MoveSpec& m, std::uint32_t seq) {
  HostMessage h;
  h.kind = HostMessageKind::Motion;
  h.seq = seq;
  h.move = m;
  return h;
}

inline HostMessage estop_msg(std::uint32_t seq) {
  HostMessage h;
  h.kind = HostMessageKind::EStop;
  h.seq = seq;
  return h;
}

inline HostMessage speed_msg(Scalar pct, std::uint32_t seq) {
  HostMessage h;
  h.kind = HostMessageKind::MonitorSpeed;
  h.seq = seq;
  h.monitor_speed_pct = pct;
  return h;
}

inline Iso3 tool(const ControllerConfig& c, const JointArray& q) {
  ArmJoints a{};
  for (std::size_t j = 0; j < kArmJoints; ++j) a[j] = q[j];
  return c.arm.tool_pose(a);
}

inline Scalar max_abs_diff(const JointArray& a, const JointArray& b, std::size_t n = 7) {
  Scalar m = 0.0;
  for (std::size_t j = 0; j < n; ++j) m = std::max(m, std::fabs(a[j] - b[j]));
  return m;
}

}  // namespace vigil::firmware::test
