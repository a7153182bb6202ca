// Determinism (bit-identical replay), vibration noise, config preconditions (death test).
#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "rig.hpp"

namespace vigil::firmware::test {
namespace {

template <typename T>
bool bits_equal(const T& a, const T& b) {
  static_assert(std::is_trivially_copyable_v<T>);
  return std::memcmp(&a, &b, sizeof(T)) == 0;
}

/// Field-by-field bit comparison (padding bytes are not part of the output).
bool outputs_bit_identical(const StepOutput& a, const StepOutput& b) {
#define SAME(f) \
  if (!bits_equal(a.f, b.f)) return false
  SAME(cycle);
  SAME(controller_time_ns);
  SAME(publish_time_ns);
  SAME(dof);
  SAME(q_cmd_rad);
  SAME(q_meas_rad);
  SAME(qd_meas_rad_s);
  SAME(qd_cmd_rad_s);
  SAME(tool_p_m);
  SAME(tool_quat_wxyz);
  SAME(mode);
  SAME(estop_latched);
  SAME(moving);
  SAME(monitor_speed_cmd_pct);
  SAME(monitor_speed_eff_pct);
  SAME(heartbeat_scale);
  SAME(heartbeat_target);
  SAME(monitor_speed_slewed_pct);
  SAME(heartbeat_age_ns);
  SAME(supervision);
  SAME(heartbeat_supervision);
  SAME(echo_age_ns);
  SAME(echo_supervision);
  SAME(echo_unknown);
  SAME(heartbeat_estops);
  SAME(estop_from_heartbeat);
  SAME(degradations);
  SAME(jog_mode);
  SAME(stop_reason);
  SAME(fault_code);
  SAME(last_stop_reason);
  SAME(stops);
  SAME(program_state);
  SAME(program_counter);
  SAME(jog_blocked);
  SAME(instructions_done);
  SAME(program_idle);
  SAME(beep_level);
  SAME(message_code);
  SAME(motion.q_start_rad);
  SAME(motion.q_dest_rad);
  SAME(motion.path_s);
  SAME(motion.path_sd_per_s);
  SAME(motion.queue_length);
  SAME(motion.stopping);
  SAME(motion.next.type);
  SAME(motion.next.q_target_rad);
  SAME(motion.next.id);
  SAME(motion.next_delay_s);
  SAME(current.active);
  SAME(current.held);
  SAME(motion.spec.type);
  SAME(motion.spec.q_target_rad);
  SAME(motion.spec.id);
  SAME(current.state.kind);
  SAME(current.state.stopping);
  SAME(current.state.done);
  SAME(current.state.q_rad);
  SAME(current.state.q_start_rad);
  SAME(current.state.q_dest_rad);
  SAME(current.state.p_start_m);
  SAME(current.state.p_delta_m);
  SAME(current.state.quat_start_wxyz);
  SAME(current.state.axis);
  SAME(current.state.angle_rad);
  SAME(current.state.v_max);
  SAME(current.state.accel);
  SAME(current.state.decel);
  SAME(current.state.stop_decel);
  SAME(current.state.s);
  SAME(current.state.sd);
  SAME(current.state.cycles);
  SAME(current.speed.monitor_cmd_pct);
  SAME(current.speed.monitor_pct);
  SAME(current.speed.hb_scale);
  SAME(current.speed.hb_target);
  if (a.acks.size() != b.acks.size()) return false;
  for (std::size_t i = 0; i < a.acks.size(); ++i) {
    SAME(acks[i].kind);
    SAME(acks[i].seq);
    SAME(acks[i].code);
  }
#undef SAME
  return true;
}

ControllerConfig busy_config() {
  ControllerConfig c = reference_config();
  c.heartbeat.enabled = true;
  c.noise.enabled = true;
  c.noise.amplitude_rad = 2e-4;
  c.noise.seed = 42;
  return c;
}

std::vector<MoveSpec> busy_program() {
  const ControllerConfig c = reference_config();
  std::vector<MoveSpec> p;
  JointArray q = home_q();
  q[0] += 0.6;
  q[3] -= 0.5;
  p.push_back(joint_move(q, 80));
  Iso3 T = tool(c, q);
  T.translation() += Vec3(0.05, -0.1, 0.04);
  p.push_back(linear_to(T, 0.4, 60));
  MoveSpec d;
  d.type = MoveType::Delay;
  d.delay_s = 0.1;
  p.push_back(d);
  T.linear() = (Eigen::AngleAxis<Scalar>(0.3, Vec3::UnitZ()) * T.rotation()).eval();
  T.translation() += Vec3(-0.1, 0.05, -0.02);
  p.push_back(linear_to(T, -0.2, 100));
  p.push_back(joint_move(home_q(), 100));
  return p;
}

/// A deterministic scripted run: program, heartbeats with a gap, speed changes, an e-stop,
/// reset and restart, then jogging.
std::vector<StepOutput> scripted_run(int cycles) {
  Rig rig(busy_config());
  const auto prog = busy_program();
  EXPECT_TRUE(rig.ctl->load_program(prog.data(), prog.size()));
  std::vector<StepOutput> outs;
  outs.reserve(static_cast<std::size_t>(cycles));
  std::uint32_t seq = 0;
  for (int i = 0; i < cycles; ++i) {
    if (i % 2 == 0 && !(i > 300 && i < 330)) rig.heartbeat();
    if (i % 97 == 0) rig.send(speed_msg(20.0 + (i % 5) * 20.0, ++seq));
    rig.in.pendant.estop_pressed = i > 600 && i < 620;
    rig.in.pendant.reset_pressed = i > 700 && i < 705;
    rig.in.pendant.start_pressed = i > 720 && i < 725;
    if (i > 900) {
      rig.in.pendant.mode_switch = Mode::Manual;
      rig.in.pendant.jog_mode = i < 1000 ? JogMode::World : JogMode::Joint;
      rig.in.pendant.jog_axis = static_cast<std::uint8_t>((i / 50) % 6);
      rig.in.pendant.jog_direction = (i / 25) % 2 ? 1 : -1;
      rig.in.pendant.jog_speed_pct = 60;
    }
    outs.push_back(rig.step());
  }
  return outs;
}

TEST(Core, TwoRunsAreBitIdentical) {
  const auto a = scripted_run(1200);
  const auto b = scripted_run(1200);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i)
    ASSERT_TRUE(outputs_bit_identical(a[i], b[i])) << "cycle " << i;
  // The run did what it was scripted to do (so the comparison covers real behaviour).
  bool moved = false, estop = false, late = false, jogged = false;
  for (const auto& o : a) {
    moved = moved || o.moving;
    estop = estop || o.stop_reason == StopReason::EStopPendant;
    late = late || o.supervision == Supervision::Late;
    jogged = jogged || o.jog_mode != JogMode::None;
  }
  EXPECT_TRUE(moved && estop && late && jogged);
}

// The output's base is the state sample the link publishes: the core fills every field it
// knows (the ones published_state used to derive from the executor included) and leaves the
// link's own (seq, heartbeat echo, cell identity) untouched.
TEST(Core, OutputHoldsThePublishedSample) {
  const auto outs = scripted_run(1200);
  bool stopping_seen = false;
  for (std::size_t i = 0; i < outs.size(); ++i) {
    const StepOutput& o = outs[i];
    const protocol::RobotState& s = o.published();
    ASSERT_EQ(static_cast<const void*>(&s), static_cast<const void*>(&o));
    EXPECT_EQ(s.cycle, i + 1);
    EXPECT_EQ(s.controller_time_ns, static_cast<std::int64_t>(i) * kCycleNs);
    EXPECT_EQ(s.publish_time_ns, s.controller_time_ns);
    EXPECT_EQ(s.dof, 7);
    EXPECT_EQ(s.heartbeat_target, o.current.speed.hb_target);
    EXPECT_EQ(s.monitor_speed_slewed_pct, o.current.speed.monitor_pct);
    EXPECT_EQ(s.motion.stopping, o.current.active && o.current.state.stopping);
    EXPECT_EQ(s.motion.path_sd_per_s, o.current.active ? o.current.state.sd : 0.0);
    stopping_seen = stopping_seen || s.motion.stopping;
    EXPECT_EQ(s.seq, 0u);
    EXPECT_EQ(s.echo_heartbeat_seq, 0u);
    EXPECT_EQ(s.echo_hold_ns, 0);
  }
  EXPECT_TRUE(stopping_seen);  // the e-stop stopped a move: the flag was exercised
}
TEST(Core, VibrationNoiseIsSeededAndBounded) {
  ControllerConfig cfg = reference_config();
  cfg.noise.enabled = true;
  cfg.noise.amplitude_rad = 1e-3;
  cfg.noise.seed = 7;
  Rig a(cfg), b(cfg);
  cfg.noise.seed = 8;
  Rig c(cfg);
  bool differs = false;
  Scalar worst = 0.0;
  for (int i = 0; i < 200; ++i) {
    a.step();
    b.step();
    c.step();
    EXPECT_EQ(a.out->q_meas_rad, b.out->q_meas_rad);
    differs = differs || a.out->q_meas_rad != c.out->q_meas_rad;
    worst = std::max(worst, max_abs_diff(a.out->q_meas_rad, a.out->q_cmd_rad));
  }
  EXPECT_TRUE(differs);
  EXPECT_GT(worst, 5e-4);
  EXPECT_LE(worst, 1.25e-3 + 1e-12);  // sine + white of amplitude / 4
  // Commands are not affected by measurement noise.
  EXPECT_EQ(a.out->q_cmd_rad, home_q());
}

TEST(Core, ToolPoseIsForwardKinematicsOfTheMeasuredJoints) {
  Rig rig;
  rig.step();
  const Iso3 T = tool(reference_config(), rig.out->q_meas_rad);
  EXPECT_EQ(rig.out->tool_p_m[0], T.translation().x());
  EXPECT_EQ(rig.out->tool_p_m[2], T.translation().z());
}

TEST(Core, ConfigErrorsNameTheField) {
  ControllerConfig c = reference_config();
  EXPECT_TRUE(check_config(c).ok());
  c.dof = kMaxJoints + 1;
  auto e = check_config(c);
  ASSERT_FALSE(e.ok());
  EXPECT_EQ(e.error().code, ConfigError::Dof);
  EXPECT_NE(e.error().message.find("dof"), std::string::npos);
  c = reference_config();
  c.heartbeat.lost_ns = c.heartbeat.late_ns;
  e = check_config(c);
  ASSERT_FALSE(e.ok());
  EXPECT_EQ(e.error().code, ConfigError::Heartbeat);
  EXPECT_NE(e.error().message.find("late_ns"), std::string::npos);
  c = reference_config();
  c.initial_q_rad[4] = 3.0;
  e = check_config(c);
  ASSERT_FALSE(e.ok());
  EXPECT_EQ(e.error().code, ConfigError::JointLimits);
  EXPECT_NE(e.error().message.find("initial_q_rad"), std::string::npos);
  c = reference_config();
  c.noise.amplitude_rad = -1.0;
  e = check_config(c);
  ASSERT_FALSE(e.ok());
  EXPECT_EQ(e.error().code, ConfigError::Noise);
  EXPECT_STREQ(to_string(e.error().code), "Noise");
}

TEST(CoreDeathTest, BrokenPreconditionAborts) {
  ControllerConfig c = reference_config();
  c.dof = kMaxJoints + 1;
  EXPECT_DEATH({ Controller ctl(c); }, "invalid config: dof");
}

}  // namespace
}  // namespace vigil::firmware::test
