// Stops and reason codes: e-stop latch and reset, mode switch hold, native check, limits,
// unreachable lines, program errors, pendant feedback; one test per StopReason / AckCode.
#include <gtest/gtest.h>

#include "rig.hpp"

namespace vigil::firmware::test {
namespace {

JointArray far_q() {
  JointArray q = home_q();
  q[0] += 2.5;
  q[1] += 0.4;
  return q;
}

/// Largest joint deceleration over the next n cycles, as a fraction of each joint's
/// acceleration limit (commanded joint speeds, so the landing step is measured too).
Scalar run_and_max_decel(Rig& rig, int n) {
  const ControllerConfig cfg = reference_config();
  Scalar worst = 0.0;
  JointArray prev = rig.out->qd_cmd_rad_s;
  for (int i = 0; i < n; ++i) {
    rig.step();
    for (std::size_t j = 0; j < 7; ++j) {
      worst = std::max(worst,
                       std::fabs(rig.out->qd_cmd_rad_s[j] - prev[j]) / kDt / cfg.qdd_max_rad_s2[j]);
    }
    prev = rig.out->qd_cmd_rad_s;
  }
  return worst;
}

TEST(Stops, PendantEstopLatchesStopsWithBoundedDecelAndFlushes) {
  Rig rig;
  const MoveSpec prog[2] = {joint_move(far_q(), 30.0), joint_move(home_q())};
  ASSERT_TRUE(rig.ctl->load_program(prog, 2));
  rig.run(40);
  ASSERT_GT(rig.out->motion.path_sd_per_s, 0.0);
  const JointArray q_before = rig.out->q_cmd_rad;
  rig.in.pendant.estop_pressed = true;
  rig.step();
  EXPECT_TRUE(rig.out->estop_latched);
  EXPECT_EQ(rig.out->stop_reason, StopReason::EStopPendant);
  EXPECT_LT(max_abs_diff(rig.out->q_cmd_rad, q_before), 0.2);  // no jump
  const Scalar worst = run_and_max_decel(rig, 200);
  EXPECT_LE(worst, reference_config().estop_decel_pct / 100.0 * (1 + 1e-9));
  EXPECT_GT(worst, 0.5);
  EXPECT_FALSE(rig.out->moving);
  EXPECT_EQ(rig.out->program_state, ProgramState::Aborted);
  EXPECT_FALSE(rig.out->current.active);
  EXPECT_EQ(rig.out->motion.queue_length, 0u);
  // Reset while the button is still pressed: no effect.
  rig.in.pendant.reset_pressed = true;
  rig.step();
  EXPECT_TRUE(rig.out->estop_latched);
  rig.in.pendant.reset_pressed = false;
  rig.in.pendant.estop_pressed = false;
  rig.step();
  EXPECT_TRUE(rig.out->estop_latched);  // released button alone does not clear
  rig.in.pendant.reset_pressed = true;
  rig.step();
  EXPECT_FALSE(rig.out->estop_latched);
  EXPECT_EQ(rig.out->stop_reason, StopReason::None);
  EXPECT_EQ(rig.out->last_stop_reason, StopReason::EStopPendant);
  rig.run(20);
  EXPECT_FALSE(rig.out->moving);  // a reset never starts motion
  // Program start (edge) restarts the program from its first instruction.
  rig.in.pendant.reset_pressed = false;
  rig.in.pendant.start_pressed = true;
  rig.step();
  rig.step();
  EXPECT_EQ(rig.out->program_state, ProgramState::Running);
  EXPECT_TRUE(rig.out->moving);
  EXPECT_EQ(rig.out->program_counter, 1u);
}

TEST(Stops, ResetOnlyAtStandstill) {
  Rig rig;
  const MoveSpec m = joint_move(far_q(), 30.0);
  ASSERT_TRUE(rig.ctl->load_program(&m, 1));
  rig.run(40);
  rig.send(estop_msg(1));
  rig.step();
  rig.step();
  ASSERT_EQ(rig.out->acks.size(), 1u);
  EXPECT_EQ(rig.out->acks[0].code, AckCode::Accepted);
  EXPECT_EQ(rig.out->stop_reason, StopReason::EStopHost);
  ASSERT_TRUE(rig.out->moving);
  rig.in.pendant.reset_pressed = true;  // edge while still decelerating
  rig.step();
  EXPECT_TRUE(rig.out->estop_latched);
  rig.run_until([](const StepOutput& o) { return !o.moving; }, 500);
  rig.run(2);
  EXPECT_TRUE(rig.out->estop_latched);  // held key is not an edge
  rig.in.pendant.reset_pressed = false;
  rig.step();
  rig.in.pendant.reset_pressed = true;
  rig.step();
  EXPECT_FALSE(rig.out->estop_latched);
}

TEST(Stops, MotionRejectedWhileEstopLatched) {
  Rig rig;
  rig.in.pendant.estop_pressed = true;
  rig.step();
  rig.send(motion_msg(joint_move(far_q()), 1));
  rig.step();
  rig.step();
  ASSERT_EQ(rig.out->acks.size(), 1u);
  EXPECT_EQ(rig.out->acks[0].code, AckCode::RejectedEStopLatched);
}

TEST(Stops, ModeSwitchHoldsTheMoveAndAutoResumesIt) {
  Rig rig;
  const MoveSpec m = joint_move(far_q(), 30.0);
  ASSERT_TRUE(rig.ctl->load_program(&m, 1));
  rig.run(40);
  rig.in.pendant.mode_switch = Mode::Manual;
  const Scalar worst = run_and_max_decel(rig, 150);
  EXPECT_LE(worst, reference_config().estop_decel_pct / 100.0 * (1 + 1e-9));
  EXPECT_FALSE(rig.out->moving);
  EXPECT_TRUE(rig.out->current.held);
  EXPECT_EQ(rig.out->stop_reason, StopReason::None);
  EXPECT_EQ(rig.out->program_state, ProgramState::Running);
  rig.in.pendant.mode_switch = Mode::Auto;
  const int n = rig.run_until(
      [](const StepOutput& o) { return o.program_state == ProgramState::Completed; }, 3000);
  ASSERT_GT(n, 0);
  EXPECT_EQ(rig.out->q_cmd_rad, far_q());
}

TEST(Stops, HeldMoveReplannedAfterJogging) {
  Rig rig;
  const MoveSpec m = joint_move(far_q(), 30.0);
  ASSERT_TRUE(rig.ctl->load_program(&m, 1));
  rig.run(30);
  rig.in.pendant.mode_switch = Mode::Manual;
  rig.run(120);
  rig.in.pendant.jog_mode = JogMode::Joint;
  rig.in.pendant.jog_axis = 2;
  rig.in.pendant.jog_direction = -1;
  rig.in.pendant.jog_speed_pct = 50;
  rig.run(40);
  rig.in.pendant.jog_direction = 0;
  rig.run(60);
  rig.in.pendant.mode_switch = Mode::Auto;
  const int n = rig.run_until(
      [](const StepOutput& o) { return o.program_state == ProgramState::Completed; }, 3000);
  ASSERT_GT(n, 0);
  EXPECT_EQ(rig.out->q_cmd_rad, far_q());
}

NativeObstacle obstacle_at(NativeObstacleKind kind, const Vec3& c) {
  NativeObstacle o;
  o.kind = kind;
  o.center_m = {c.x(), c.y(), c.z()};
  o.half_extents_m = {0.03, 0.03, 0.03};
  o.radius_m = 0.03;
  o.radius_top_m = 0.01;
  o.height_m = 0.06;
  return o;
}

TEST(Stops, NativeObstacleEachKindStopsWithItsIndex) {
  const ControllerConfig base = reference_config();
  const Iso3 T0 = tool(base, home_q());
  const Vec3 dir(0.0, 0.2, 0.0);
  const Vec3 mid = T0.translation() + 0.5 * dir;
  for (int kind = 0; kind < 4; ++kind) {
    ControllerConfig cfg = base;
    // A harmless obstacle first, so the index is not always 0.
    ASSERT_TRUE(
        cfg.native_obstacles.push_back(obstacle_at(NativeObstacleKind::Sphere, Vec3(5, 5, 5))));
    Vec3 c = mid;
    if (kind == 1 || kind == 3) c.z() -= 0.03;  // cylinder / frustum: base centre below the line
    ASSERT_TRUE(
        cfg.native_obstacles.push_back(obstacle_at(static_cast<NativeObstacleKind>(kind), c)));
    Rig rig(cfg);
    Iso3 T1 = T0;
    T1.translation() += dir;
    const MoveSpec m = linear_to(T1, 0.0, 30.0);
    ASSERT_TRUE(rig.ctl->load_program(&m, 1));
    rig.run_until([](const StepOutput& o) { return o.stop_reason != StopReason::None; }, 2000);
    EXPECT_EQ(rig.out->stop_reason, StopReason::NativeObstacle) << "kind " << kind;
    EXPECT_EQ(rig.out->fault_code, 1) << "kind " << kind;
    const Vec3 p = tool(cfg, rig.out->q_cmd_rad).translation();
    EXPECT_LT((p - mid).norm(), 0.05);  // stopped at the obstacle, not at the end
    rig.run(100);
    EXPECT_FALSE(rig.out->moving);
    EXPECT_EQ(rig.out->program_state, ProgramState::Aborted);
  }
}

TEST(Stops, JointTargetOutsideLimitsIsAProgramError) {
  Rig rig;
  JointArray q = home_q();
  q[4] = deg2rad(130.0);  // J5 limit is 120 deg
  MoveSpec prog[2] = {joint_move(far_q()), joint_move(q)};
  ASSERT_TRUE(rig.ctl->load_program(prog, 2));
  rig.run_until([](const StepOutput& o) { return o.stop_reason != StopReason::None; }, 3000);
  EXPECT_EQ(rig.out->stop_reason, StopReason::ProgramError);
  EXPECT_EQ(rig.out->fault_code, 4);
  EXPECT_EQ(rig.out->instructions_done, 1u);  // the first move was done
  EXPECT_EQ(rig.out->q_cmd_rad, far_q());
}

TEST(Stops, InvalidProgramInstructionIsAProgramError) {
  Rig rig;
  MoveSpec m = joint_move(far_q());
  m.speed_pct = 250.0;
  ASSERT_TRUE(rig.ctl->load_program(&m, 1));
  rig.run(3);
  EXPECT_EQ(rig.out->stop_reason, StopReason::ProgramError);
}

TEST(Stops, UnreachableCartesianTarget) {
  Rig rig;
  Iso3 T = tool(reference_config(), home_q());
  T.translation() = Vec3(1.5, 0.0, 0.4);  // beyond the 0.65 m reach
  const MoveSpec m = linear_to(T);
  ASSERT_TRUE(rig.ctl->load_program(&m, 1));
  rig.run(3);
  EXPECT_EQ(rig.out->stop_reason, StopReason::Unreachable);
  EXPECT_FALSE(rig.out->moving);
}

TEST(Stops, StraightLineLeavingJointLimitsIsAJointLimitStop) {
  // From J1 = 160 deg to J1 = -160 deg along a straight line: the chord passes behind the
  // robot, where J1 would have to exceed its +-170 deg limits.
  Rig rig;
  const ControllerConfig cfg = reference_config();
  JointArray qa = home_q();
  qa[0] = deg2rad(160.0);
  JointArray qb = qa;
  qb[0] = deg2rad(-160.0);
  const Iso3 Tb = tool(cfg, qb);
  MoveSpec prog[2] = {joint_move(qa), linear_to(Tb)};
  ASSERT_TRUE(rig.ctl->load_program(prog, 2));
  rig.run_until([](const StepOutput& o) { return o.stop_reason != StopReason::None; }, 3000);
  EXPECT_EQ(rig.out->stop_reason, StopReason::JointLimit);
  EXPECT_EQ(rig.out->fault_code, 0);
  for (std::size_t j = 0; j < 7; ++j) {
    EXPECT_LE(rig.out->q_cmd_rad[j], cfg.q_max_rad[j]);
    EXPECT_GE(rig.out->q_cmd_rad[j], cfg.q_min_rad[j]);
  }
}

TEST(Stops, PendantFeedbackShownAndRangeChecked) {
  Rig rig;
  HostMessage f;
  f.kind = HostMessageKind::PendantFeedback;
  f.seq = 1;
  f.beep_level = 7;
  f.message_code = 1234;
  rig.send(f);
  rig.step();
  rig.step();
  ASSERT_EQ(rig.out->acks.size(), 1u);
  EXPECT_EQ(rig.out->acks[0].code, AckCode::Accepted);
  EXPECT_EQ(rig.out->beep_level, 7);
  EXPECT_EQ(rig.out->message_code, 1234);
  f.seq = 2;
  f.beep_level = 11;
  rig.send(f);
  rig.step();
  rig.step();
  EXPECT_EQ(rig.out->acks[0].code, AckCode::RejectedOutOfRange);
  EXPECT_EQ(rig.out->beep_level, 7);
  // Feedback is allowed in MANUAL too.
  rig.in.pendant.mode_switch = Mode::Manual;
  f.seq = 3;
  f.beep_level = 2;
  rig.send(f);
  rig.step();
  rig.step();
  EXPECT_EQ(rig.out->acks[0].code, AckCode::Accepted);
  EXPECT_EQ(rig.out->beep_level, 2);
}

TEST(Stops, EveryReasonAndAckHasAName) {
  for (int i = 0; i <= 7; ++i) EXPECT_STRNE(to_string(static_cast<StopReason>(i)), "unknown");
  for (int i = 0; i <= 6; ++i) EXPECT_STRNE(to_string(static_cast<AckCode>(i)), "unknown");
  EXPECT_STREQ(to_string(StopReason::HeartbeatLost), "heartbeat_lost");
  EXPECT_STREQ(to_string(AckCode::RejectedManualMode), "rejected_manual_mode");
}

}  // namespace
}  // namespace vigil::firmware::test
