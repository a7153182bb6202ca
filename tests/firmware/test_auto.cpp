// AUTO motion: eq. 1 joint moves, eq. 2 straight lines, SPEED/DELAY, monitor speed, queue,
// and the watchdog's exact prediction from a published snapshot.
#include <gtest/gtest.h>

#include <vector>

#include "rig.hpp"

namespace vigil::firmware::test {
namespace {

JointArray target_q() { return {0.9, -0.5, 2.0, -0.4, 1.2, 0.8, 0.5, 0.0}; }

TEST(Auto, JointMoveAllJointsStartAndEndTogetherWithConstantWeights) {
  Rig rig;
  const MoveSpec m = joint_move(target_q(), 60.0);
  ASSERT_TRUE(rig.ctl->load_program(&m, 1));
  const JointArray q0 = home_q();
  const JointArray q1 = target_q();
  const ControllerConfig cfg = reference_config();
  JointArray prev = q0;
  Scalar prev_v = 0.0;
  int cycles = 0;
  Scalar accel = 0.0;
  for (; cycles < 2000; ++cycles) {
    const StepOutput& o = rig.step();
    if (o.current.active) accel = o.current.state.accel;
    // eq. 1: (q_j - q0_j) / (q1_j - q0_j) equal for all joints (= s).
    const Scalar s = (o.q_cmd_rad[0] - q0[0]) / (q1[0] - q0[0]);
    for (std::size_t j = 0; j < 7; ++j) {
      EXPECT_NEAR((o.q_cmd_rad[j] - q0[j]) / (q1[j] - q0[j]), s, 1e-12) << "joint " << j;
      const Scalar qd = std::fabs(o.q_cmd_rad[j] - prev[j]) / kDt;
      EXPECT_LE(qd, cfg.qd_max_rad_s[j] * 0.6 * (1 + 1e-9));
    }
    // Path speed changes bounded by accel / decel.
    if (o.current.active) {
      EXPECT_LE(std::fabs(o.motion.path_sd_per_s - prev_v), accel * kDt * (1 + 1e-9) + 1e-12);
    }
    prev_v = o.motion.path_sd_per_s;
    prev = o.q_cmd_rad;
    if (o.program_state == ProgramState::Completed) break;
  }
  ASSERT_LT(cycles, 2000);
  for (std::size_t j = 0; j < 7; ++j) EXPECT_EQ(rig.out->q_cmd_rad[j], q1[j]);
  EXPECT_EQ(rig.out->instructions_done, 1u);
  EXPECT_TRUE(rig.out->program_idle);
  EXPECT_EQ(rig.out->stop_reason, StopReason::None);
}

TEST(Auto, JointMoveReachesTheSlowestJointsSpeedLimitAtSpeed100) {
  Rig rig;
  JointArray q = home_q();
  q[0] += 2.0;  // J1 alone: long enough to cruise
  const MoveSpec m = joint_move(q, 100.0);
  ASSERT_TRUE(rig.ctl->load_program(&m, 1));
  Scalar vmax = 0.0;
  JointArray prev = home_q();
  for (int i = 0; i < 500; ++i) {
    const StepOutput& o = rig.step();
    vmax = std::max(vmax, std::fabs(o.q_cmd_rad[0] - prev[0]) / kDt);
    prev = o.q_cmd_rad;
  }
  EXPECT_NEAR(vmax, reference_config().qd_max_rad_s[0], 1e-9);
}

TEST(Auto, StraightLineKeepsTheToolOnTheLineAndRotatesAboutAConstantAxis) {
  Rig rig;
  const ControllerConfig cfg = reference_config();
  const Iso3 T0 = tool(cfg, home_q());
  Iso3 T1 = T0;
  T1.translation() += Vec3(-0.08, -0.1, 0.05);
  T1.linear() =
      (Eigen::AngleAxis<Scalar>(0.4, Vec3(0.3, 0.5, 0.8).normalized()) * T0.rotation()).eval();
  const MoveSpec m = linear_to(T1, 0.3, 50.0);
  ASSERT_TRUE(rig.ctl->load_program(&m, 1));
  const Vec3 d = T1.translation() - T0.translation();
  const Eigen::AngleAxis<Scalar> rel_total(T1.rotation() * T0.rotation().transpose());
  JointArray prev = home_q();
  int n = 0;
  while (rig.out->program_state != ProgramState::Completed && n < 3000) {
    const StepOutput& o = rig.step();
    ++n;
    const Iso3 T = tool(cfg, o.q_cmd_rad);
    const Vec3 p = T.translation() - T0.translation();
    const Scalar s = p.dot(d) / d.squaredNorm();
    EXPECT_LT((p - s * d).norm(), 1e-7) << "off the line at cycle " << n;
    const Scalar s_pub = o.current.active ? o.motion.path_s : 1.0;  // done: no current move
    EXPECT_NEAR(s, s_pub, 1e-7);
    const Eigen::AngleAxis<Scalar> rel(T.rotation() * T0.rotation().transpose());
    if (rel.angle() > 1e-4) {
      EXPECT_GT(rel.axis().dot(rel_total.axis()), 1.0 - 1e-6);
    }
    EXPECT_NEAR(rel.angle(), s * rel_total.angle(), 1e-6);
    EXPECT_NEAR(o.q_cmd_rad[6], 0.3 * s_pub, 1e-12);  // table with the same s
    for (std::size_t j = 0; j < 7; ++j) {
      EXPECT_LE(std::fabs(o.q_cmd_rad[j] - prev[j]) / kDt, cfg.qd_max_rad_s[j] * (1 + 1e-9));
    }
    // Tool speed within SPEED 50 of the linear limit.
    EXPECT_LE((T.translation() - tool(cfg, prev).translation()).norm() / kDt,
              0.5 * cfg.linear_speed_max_m_s + 1e-9);
    prev = o.q_cmd_rad;
  }
  ASSERT_EQ(rig.out->program_state, ProgramState::Completed);
  const Iso3 Tend = tool(cfg, rig.out->q_cmd_rad);
  EXPECT_LT((Tend.translation() - T1.translation()).norm(), 1e-9);
  EXPECT_LT(Eigen::AngleAxis<Scalar>(Tend.rotation() * T1.rotation().transpose()).angle(), 1e-8);
  EXPECT_EQ(rig.out->q_cmd_rad[6], 0.3);
}

TEST(Auto, StraightLineSlowsForJointSpeedLimits) {
  ControllerConfig cfg = reference_config();
  for (std::size_t j = 0; j < kArmJoints; ++j) cfg.qd_max_rad_s[j] = 0.3;  // slow joints
  Rig rig(cfg);
  Iso3 T1 = tool(cfg, home_q());
  T1.translation() += Vec3(0.0, 0.25, 0.0);
  const MoveSpec m = linear_to(T1);
  ASSERT_TRUE(rig.ctl->load_program(&m, 1));
  JointArray prev = home_q();
  Scalar peak = 0.0;
  for (int i = 0; i < 3000 && rig.out->program_state != ProgramState::Completed; ++i) {
    const StepOutput& o = rig.step();
    for (std::size_t j = 0; j < kArmJoints; ++j) {
      const Scalar v = std::fabs(o.q_cmd_rad[j] - prev[j]) / kDt;
      peak = std::max(peak, v);
      EXPECT_LE(v, 0.3 * (1 + 1e-6) + 1e-9) << "joint " << j << " cycle " << i;
    }
    prev = o.q_cmd_rad;
  }
  EXPECT_EQ(rig.out->program_state, ProgramState::Completed);
  EXPECT_GT(peak, 0.25);  // the limit was what bounded it
}

TEST(Auto, CartesianJointMoveResolvesIkNearestAtStart) {
  Rig rig;
  const ControllerConfig cfg = reference_config();
  const Iso3 T1 = tool(cfg, target_q());
  MoveSpec m = linear_to(T1, 0.5);
  m.type = MoveType::Joint;
  ASSERT_TRUE(rig.ctl->load_program(&m, 1));
  rig.step();
  // The published spec carries the resolved joints.
  const JointArray qd = rig.out->motion.q_dest_rad;
  const Iso3 Tq = tool(cfg, qd);
  EXPECT_LT((Tq.translation() - T1.translation()).norm(), 1e-9);
  EXPECT_EQ(rig.out->motion.spec.q_target_rad[6], 0.5);
  rig.run_until([](const StepOutput& o) { return o.program_state == ProgramState::Completed; },
                3000);
  EXPECT_LT(max_abs_diff(rig.out->q_cmd_rad, target_q()), 1e-6);
}

TEST(Auto, SpeedPercentScalesTheDurationAndDelayWaits) {
  auto run = [](Scalar speed, Scalar& peak) {
    Rig rig;
    JointArray q = home_q();
    q[0] += 2.0;
    const MoveSpec m = joint_move(q, speed);
    EXPECT_TRUE(rig.ctl->load_program(&m, 1));
    peak = 0.0;
    int n = 0;
    for (; n < 5000 && rig.out->program_state != ProgramState::Completed; ++n) {
      rig.step();
      peak = std::max(peak, rig.out->qd_cmd_rad_s[0]);
    }
    return n;
  };
  Scalar peak_fast = 0.0, peak_slow = 0.0;
  const int fast = run(100.0, peak_fast), slow = run(25.0, peak_slow);
  EXPECT_GT(slow, 2 * fast);
  EXPECT_NEAR(peak_slow, 0.25 * peak_fast, 1e-9);

  Rig rig;
  MoveSpec d;
  d.type = MoveType::Delay;
  d.delay_s = 0.5;
  ASSERT_TRUE(rig.ctl->load_program(&d, 1));
  const int n = rig.run_until(
      [](const StepOutput& o) { return o.program_state == ProgramState::Completed; }, 100);
  EXPECT_EQ(n, 32);  // ceil(0.5 / 0.016) = 32 cycles
  EXPECT_EQ(rig.out->q_cmd_rad, home_q());
}

TEST(Auto, ProgramRunsInOrderThenCompletes) {
  Rig rig;
  std::vector<MoveSpec> prog = {joint_move(target_q()), joint_move(home_q(), 50.0),
                                joint_move(target_q(), 80.0)};
  for (std::size_t i = 0; i < prog.size(); ++i) prog[i].id = static_cast<std::uint32_t>(i + 1);
  ASSERT_TRUE(rig.ctl->load_program(prog.data(), prog.size()));
  std::vector<std::uint32_t> ids;
  for (int i = 0; i < 5000 && rig.out->program_state != ProgramState::Completed; ++i) {
    const StepOutput& o = rig.step();
    if (o.current.active && (ids.empty() || ids.back() != o.motion.spec.id))
      ids.push_back(o.motion.spec.id);
  }
  EXPECT_EQ(ids, (std::vector<std::uint32_t>{1, 2, 3}));
  EXPECT_EQ(rig.out->instructions_done, 3u);
  EXPECT_FALSE(rig.ctl->load_program(prog.data(), kMaxProgramLength + 1));
}

TEST(Auto, MonitorSpeedAppliedNextCycleSlewedAndNeverBeyondDecel) {
  Rig rig;
  JointArray q = home_q();
  q[0] += 2.5;
  const MoveSpec m = joint_move(q);
  ASSERT_TRUE(rig.ctl->load_program(&m, 1));
  rig.run(60);  // cruising
  const Scalar decel = rig.out->current.state.decel;
  rig.send(speed_msg(10.0, 1));
  rig.step();
  EXPECT_EQ(rig.out->monitor_speed_cmd_pct, 100.0);  // not yet: applied in the next cycle
  EXPECT_TRUE(rig.out->acks.empty());
  Scalar prev_v = rig.out->motion.path_sd_per_s;
  Scalar prev_m = rig.out->monitor_speed_eff_pct;
  rig.step();
  ASSERT_EQ(rig.out->acks.size(), 1u);
  EXPECT_EQ(rig.out->acks[0].code, AckCode::Accepted);
  EXPECT_EQ(rig.out->monitor_speed_cmd_pct, 10.0);
  const Scalar slew = reference_config().monitor_speed_slew_pct_per_s * kDt;
  EXPECT_NEAR(prev_m - rig.out->monitor_speed_eff_pct, slew, 1e-9);
  prev_v = rig.out->motion.path_sd_per_s;
  prev_m = rig.out->monitor_speed_eff_pct;
  for (int i = 0; i < 150; ++i) {
    const StepOutput& o = rig.step();
    EXPECT_LE(prev_v - o.motion.path_sd_per_s, decel * kDt * (1 + 1e-9));
    EXPECT_LE(prev_m - o.monitor_speed_eff_pct, slew + 1e-9);
    prev_v = o.motion.path_sd_per_s;
    prev_m = o.monitor_speed_eff_pct;
  }
  EXPECT_NEAR(rig.out->monitor_speed_eff_pct, 10.0, 1e-9);
  EXPECT_NEAR(rig.out->motion.path_sd_per_s, 0.1 * rig.out->current.state.v_max, 1e-9);
  rig.send(speed_msg(100.0, 2));
  const int n = rig.run_until(
      [](const StepOutput& o) { return o.program_state == ProgramState::Completed; }, 3000);
  EXPECT_GT(n, 0);
}

TEST(Auto, MonitorSpeedRejectedInManualAndOutOfRange) {
  Rig rig;
  rig.send(speed_msg(150.0, 1));
  rig.step();
  rig.step();
  ASSERT_EQ(rig.out->acks.size(), 1u);
  EXPECT_EQ(rig.out->acks[0].code, AckCode::RejectedOutOfRange);
  rig.in.pendant.mode_switch = Mode::Manual;
  rig.send(speed_msg(50.0, 2));
  rig.step();
  rig.step();
  ASSERT_EQ(rig.out->acks.size(), 1u);
  EXPECT_EQ(rig.out->acks[0].code, AckCode::RejectedManualMode);
  EXPECT_EQ(rig.out->acks[0].kind, HostMessageKind::MonitorSpeed);
  EXPECT_EQ(rig.out->monitor_speed_cmd_pct, 100.0);
}

TEST(Auto, PcMotionQueueAppendsRejectsWhenFullAndStale) {
  Rig rig;
  std::uint32_t seq = 0;
  int accepted = 0, full = 0;
  JointArray q = home_q();
  for (int c = 0; c < 6; ++c) {
    for (int i = 0; i < 16; ++i) {
      q[0] = (seq % 2 == 0) ? 0.5 : 0.2;
      rig.send(motion_msg(joint_move(q), ++seq));
    }
    rig.step();
    for (const Ack& a : rig.out->acks) {
      if (a.code == AckCode::Accepted) ++accepted;
      if (a.code == AckCode::RejectedQueueFull) ++full;
    }
  }
  rig.step();
  for (const Ack& a : rig.out->acks) {
    if (a.code == AckCode::Accepted) ++accepted;
    if (a.code == AckCode::RejectedQueueFull) ++full;
  }
  // 64 in the queue plus the ones that already left it for execution.
  EXPECT_GE(accepted, static_cast<int>(kMotionQueueCapacity));
  EXPECT_LE(accepted, static_cast<int>(kMotionQueueCapacity) + 2);
  EXPECT_EQ(accepted + full, 96);
  EXPECT_GT(rig.out->motion.queue_length, 60u);
  // Stale: a sequence number not newer than the last one.
  rig.send(motion_msg(joint_move(q), 5));
  rig.step();
  rig.step();
  ASSERT_EQ(rig.out->acks.size(), 1u);
  EXPECT_EQ(rig.out->acks[0].code, AckCode::RejectedStale);
  // Invalid instruction.
  MoveSpec bad = joint_move(q);
  bad.speed_pct = 0.0;
  rig.send(motion_msg(bad, ++seq));
  rig.step();
  rig.step();
  ASSERT_EQ(rig.out->acks.size(), 1u);
  EXPECT_EQ(rig.out->acks[0].code, AckCode::RejectedInvalid);
  // In MANUAL no program may move the robot.
  rig.in.pendant.mode_switch = Mode::Manual;
  rig.send(motion_msg(joint_move(q), ++seq));
  rig.step();
  rig.step();
  ASSERT_EQ(rig.out->acks.size(), 1u);
  EXPECT_EQ(rig.out->acks[0].code, AckCode::RejectedManualMode);
}

// PC motions are checked against this controller before they are queued: outside the joint
// limits or the reach sphere they are NACKed with their reason and never executed.
TEST(Auto, PcMotionOutsideJointLimitsOrReachIsNackedWithItsReason) {
  Rig rig;
  MoveSpec j3 = joint_move(target_q());
  j3.q_target_rad[2] = deg2rad(300.0);  // J3 limit: 256 deg
  rig.send(motion_msg(j3, 1));
  rig.step();
  rig.step();
  ASSERT_EQ(rig.out->acks.size(), 1u);
  EXPECT_EQ(rig.out->acks[0].code, AckCode::RejectedJointLimit);
  MoveSpec far;
  far.type = MoveType::Linear;
  far.cartesian_target = true;
  far.p_target_m = {5.0, 0.0, 0.5};  // 5 m: beyond any reach of this arm
  far.table_target_rad = 0.0;
  rig.send(motion_msg(far, 2));
  rig.step();
  rig.step();
  ASSERT_EQ(rig.out->acks.size(), 1u);
  EXPECT_EQ(rig.out->acks[0].code, AckCode::RejectedWorkspace);
  MoveSpec table = far;
  table.p_target_m = rig.out->tool_p_m;
  table.table_target_rad = 1e3;  // the table joint's limits
  rig.send(motion_msg(table, 3));
  rig.step();
  rig.step();
  ASSERT_EQ(rig.out->acks.size(), 1u);
  EXPECT_EQ(rig.out->acks[0].code, AckCode::RejectedJointLimit);
  // The current tool point is inside the reach sphere: accepted.
  MoveSpec here = far;
  here.p_target_m = rig.out->tool_p_m;
  here.quat_target_wxyz = rig.out->tool_quat_wxyz;  // the pose it has: reachable
  here.table_target_rad = rig.out->q_cmd_rad[6];
  rig.send(motion_msg(here, 4));
  rig.step();
  rig.step();
  ASSERT_EQ(rig.out->acks.size(), 1u);
  EXPECT_EQ(rig.out->acks[0].code, AckCode::Accepted);
  EXPECT_EQ(rig.out->stop_reason, StopReason::None);
}

TEST(Auto, PcMotionRunsWithoutAProgram) {
  Rig rig;
  rig.send(motion_msg(joint_move(target_q()), 1));
  const int n = rig.run_until([](const StepOutput& o) { return o.instructions_done == 1; }, 3000);
  ASSERT_GT(n, 0);
  EXPECT_EQ(rig.out->q_cmd_rad, target_q());
  EXPECT_EQ(rig.out->program_state, ProgramState::None);
}

/// The watchdog's use: copy the published state, run motion::predict, compare with the firmware.
void expect_prediction_matches(Rig& rig, int horizon, bool stop_now) {
  const StepOutput snap = *rig.out;
  ASSERT_TRUE(snap.current.active);
  std::vector<motion::PredictedSample> pred(static_cast<std::size_t>(horizon));
  const auto& arm = rig.ctl->config().arm;
  const std::size_t n = stop_now ? motion::predict_stop(snap.current.state, snap.current.speed, arm,
                                                        kDt, pred.data(), pred.size())
                                 : motion::predict(snap.current.state, snap.current.speed, arm, kDt,
                                                   pred.data(), pred.size());
  ASSERT_GT(n, 10u);
  {
    // The same from the fields a state message carries (spec, q_start, s, sd, q_cmd).
    motion::MoveState rebuilt;
    ASSERT_TRUE(rebuild_move_state(rig.ctl->config(), snap.motion.spec, snap.motion.q_start_rad,
                                   snap.motion.path_s, snap.motion.path_sd_per_s, snap.q_cmd_rad,
                                   snap.current.state.stopping, rebuilt));
    std::vector<motion::PredictedSample> pred2(pred.size());
    const std::size_t n2 =
        motion::predict(rebuilt, snap.current.speed, arm, kDt, pred2.data(), pred2.size());
    if (!stop_now) {
      ASSERT_EQ(n2, n);
      for (std::size_t i = 0; i < n; ++i)
        ASSERT_EQ(pred2[i].q_rad, pred[i].q_rad) << "rebuilt, cycle " << i;
    }
  }
  if (stop_now) {
    HostMessage e;
    e.kind = HostMessageKind::EStop;
    e.seq = 77;
    rig.send(e);
    rig.step();  // the request is applied in the next cycle: the stop starts there
    // Re-take the snapshot from this cycle (the one in which the firmware still moved normally).
    const StepOutput snap2 = *rig.out;
    const std::size_t n2 = motion::predict_stop(snap2.current.state, snap2.current.speed, arm, kDt,
                                                pred.data(), pred.size());
    ASSERT_GT(n2, 1u);
    for (std::size_t i = 0; i < n2; ++i) {
      const StepOutput& o = rig.step();
      for (std::size_t j = 0; j < 7; ++j)
        ASSERT_EQ(o.q_cmd_rad[j], pred[i].q_rad[j]) << "cycle " << i << " joint " << j;
      ASSERT_EQ(o.current.active ? o.motion.path_s : pred[i].s, pred[i].s);
    }
    EXPECT_EQ(pred[n2 - 1].sd, 0.0);
    return;
  }
  for (std::size_t i = 0; i < n; ++i) {
    const StepOutput& o = rig.step();
    for (std::size_t j = 0; j < 7; ++j)
      ASSERT_EQ(o.q_cmd_rad[j], pred[i].q_rad[j]) << "cycle " << i << " joint " << j;
  }
  EXPECT_EQ(pred[n - 1].status, motion::StepStatus::Done);
}

TEST(Auto, PredictionFromMidMoveSnapshotEqualsFirmwareJointMove) {
  Rig rig;
  const MoveSpec m = joint_move(target_q(), 70.0);
  ASSERT_TRUE(rig.ctl->load_program(&m, 1));
  rig.run(10);
  rig.send(speed_msg(35.0, 1));  // a slew in progress at the snapshot
  rig.run(3);
  expect_prediction_matches(rig, 2000, false);
}

TEST(Auto, PredictionFromMidMoveSnapshotEqualsFirmwareStraightLine) {
  Rig rig;
  const ControllerConfig cfg = reference_config();
  Iso3 T1 = tool(cfg, home_q());
  T1.translation() += Vec3(-0.12, 0.2, -0.05);
  T1.linear() = (Eigen::AngleAxis<Scalar>(-0.3, Vec3::UnitY()) * T1.rotation()).eval();
  const MoveSpec m = linear_to(T1, -0.4, 80.0);
  ASSERT_TRUE(rig.ctl->load_program(&m, 1));
  rig.run(12);
  rig.send(speed_msg(60.0, 1));
  rig.run(4);
  expect_prediction_matches(rig, 2000, false);
}

TEST(Auto, StopPredictionEqualsFirmwareControlledStop) {
  Rig rig;
  const ControllerConfig cfg = reference_config();
  Iso3 T1 = tool(cfg, home_q());
  T1.translation() += Vec3(-0.15, 0.15, 0.0);
  const MoveSpec m = linear_to(T1, 0.0, 30.0);
  ASSERT_TRUE(rig.ctl->load_program(&m, 1));
  rig.run(20);
  expect_prediction_matches(rig, 500, true);
  EXPECT_EQ(rig.out->stop_reason, StopReason::EStopHost);
}

}  // namespace
}  // namespace vigil::firmware::test
