// Online profile properties over seeded random cases, exact stop at the end, stop estimate,
// joint/line interpolation and prediction == stepping.
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "vigil/motion/move.hpp"
#include "vigil/motion/move_planning.hpp"
#include "vigil/motion/prediction_memo.hpp"
#include "vigil/motion/profile.hpp"

namespace vigil::motion {
namespace {

TEST(Profile, RandomTargetsRespectAccelDecelAndLandExactly) {
  std::mt19937_64 rng(1234);
  std::uniform_real_distribution<Scalar> U(0.0, 1.0);
  for (int c = 0; c < 2000; ++c) {
    const Scalar dt = 0.004 + 0.02 * U(rng);
    const Scalar accel = 0.1 + 20.0 * U(rng);
    const Scalar decel = 0.1 + 20.0 * U(rng);
    const Scalar vmax = 0.05 + 3.0 * U(rng);
    const Scalar end = 0.1 + 2.0 * U(rng);
    PathState st;
    Scalar target = vmax;
    bool landed = false;
    for (int i = 0; i < 200000 && !landed; ++i) {
      if (i % 7 == 0) target = vmax * U(rng);          // monitor speed changes all the time
      if (target < 0.05 * vmax) target = 0.05 * vmax;  // keep it moving towards the end
      const PathState before = st;
      landed = profile_step(st, target, accel, decel, dt, end);
      ASSERT_LE(st.sd - before.sd, accel * dt * (1 + 1e-9) + 1e-15) << "case " << c;
      // The speed of the step just taken vs the previous one; at landing sd = 0 is the next
      // cycle's.
      const Scalar v_step = landed ? (st.s - before.s) / dt : st.sd;
      ASSERT_LE(before.sd - v_step, decel * dt * (1 + 1e-6) + 1e-12)
          << "case " << c << " step " << i;
      if (landed) {
        ASSERT_LE(v_step, decel * dt * (1 + 1e-6) + 1e-12);
      }
      ASSERT_LE(st.s, end);
      ASSERT_GE(st.s, before.s);
    }
    ASSERT_TRUE(landed) << "case " << c;
    EXPECT_EQ(st.s, end);
    EXPECT_EQ(st.sd, 0.0);
  }
}

TEST(Profile, TargetZeroStopsWithinTheEstimate) {
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<Scalar> U(0.0, 1.0);
  for (int c = 0; c < 500; ++c) {
    const Scalar dt = 0.016, decel = 0.5 + 10.0 * U(rng);
    PathState st{0.0, 0.1 + 2.0 * U(rng)};
    const StopEstimate e = stop_estimate(st.sd, decel, dt);
    std::uint32_t n = 0;
    while (st.sd > 0.0 && n < 100000) {
      (void)profile_step(st, 0.0, 1.0, decel, dt, kNoEnd);
      ++n;
    }
    EXPECT_EQ(n, e.cycles);
    EXPECT_NEAR(st.s, e.distance, 1e-12);
    EXPECT_DOUBLE_EQ(e.time_s, e.cycles * dt);
  }
}

TEST(Profile, BrakeSpeedInvertsTheStoppingDistance) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<Scalar> U(0.0, 1.0);
  for (int c = 0; c < 5000; ++c) {
    const Scalar dt = 0.016, decel = 0.1 + 10.0 * U(rng), r = 3.0 * U(rng) + 1e-9;
    const Scalar v = brake_speed(r, decel, dt);
    // Step at v, then stop: total distance = r.
    const StopEstimate e = stop_estimate(v, decel, dt);
    EXPECT_NEAR(v * dt + e.distance, r, 1e-10 * (1 + r));
  }
  EXPECT_EQ(brake_speed(0.0, 1.0, 0.016), 0.0);
  EXPECT_EQ(brake_speed(-1.0, 1.0, 0.016), 0.0);
  EXPECT_TRUE(std::isinf(brake_speed(kNoEnd, 1.0, 0.016)));
}

TEST(Profile, NonFiniteInputsNeverProduceNaN) {
  PathState st{0.2, 0.5};
  (void)profile_step(st, std::nan(""), 1.0, 1.0, 0.016, 1.0);
  EXPECT_TRUE(std::isfinite(st.s) && std::isfinite(st.sd));
  (void)profile_step(st, 1.0, std::nan(""), std::nan(""), 0.016, 1.0);
  EXPECT_TRUE(std::isfinite(st.s) && std::isfinite(st.sd));
}

kinematics::ArmKinematics arm() {
  kinematics::ArmKinematics a;
  a.T_flange_tool.translation() = Vec3(0, 0, 0.12);
  return a;
}

MotionLimits limits() {
  MotionLimits l;
  const kinematics::ArmKinematics a = arm();
  for (std::size_t j = 0; j < 6; ++j) {
    l.qd_max_rad_s[j] = a.qd_max[j];
    l.qdd_max_rad_s2[j] = 3.0 * a.qd_max[j];
  }
  l.qd_max_rad_s[6] = 1.5;
  l.qdd_max_rad_s2[6] = 3.0;
  return l;
}

const JointArray kQ0{0.2, -1.2, 3.1, 0.3, 0.9, 0.1, 0.0, 0.0};

Iso3 tool_pose_at_q0() {
  ArmJoints a{};
  for (std::size_t j = 0; j < 6; ++j) a[j] = kQ0[j];
  return arm().tool_pose(a);
}

TEST(Move, JointMoveFollowsEquationOneAndEndsExactly) {
  MoveRequest r;
  r.kind = MoveKind::Joint;
  r.q_dest_rad = {0.9, -0.5, 2.0, -0.4, 1.2, 0.8, 0.5, 0.0};
  MoveState st;
  ASSERT_EQ(plan(r, kQ0, arm(), limits(), st), PlanStatus::Ok);
  int n = 0;
  while (step(st, arm(), 1.0, 0.016) == StepStatus::Moving && n < 10000) {
    for (std::size_t j = 0; j < 7; ++j) {
      EXPECT_NEAR(st.q_rad[j], kQ0[j] + st.s * (r.q_dest_rad[j] - kQ0[j]), 1e-15);
    }
    ++n;
  }
  EXPECT_TRUE(st.done);
  EXPECT_EQ(st.q_rad, r.q_dest_rad);
  EXPECT_EQ(st.sd, 0.0);
}

TEST(Move, PlanRejectsInvalidRequests) {
  MoveRequest r;
  MoveState st;
  EXPECT_EQ(plan(r, kQ0, arm(), limits(), st), PlanStatus::Invalid);
  r.kind = MoveKind::Joint;
  r.q_dest_rad = kQ0;
  r.speed_pct = 0.0;
  EXPECT_EQ(plan(r, kQ0, arm(), limits(), st), PlanStatus::Invalid);
  r.speed_pct = 50.0;
  r.q_dest_rad[2] = std::nan("");
  EXPECT_EQ(plan(r, kQ0, arm(), limits(), st), PlanStatus::Invalid);
  EXPECT_STREQ(to_string(PlanStatus::Unreachable), "unreachable");
}

TEST(Move, ZeroLengthMoveIsDoneAtOnce) {
  MoveRequest r;
  r.kind = MoveKind::Linear;
  r.q_dest_rad = kQ0;
  r.T_world_tool_dest = tool_pose_at_q0();
  MoveState st;
  ASSERT_EQ(plan(r, kQ0, arm(), limits(), st), PlanStatus::Ok);
  EXPECT_TRUE(st.done);
  EXPECT_EQ(step(st, arm(), 1.0, 0.016), StepStatus::Done);
}

TEST(Move, PredictEqualsSteppingAndPredictStopStops) {
  std::mt19937_64 rng(77);
  std::uniform_real_distribution<Scalar> U(-1.0, 1.0);
  const Iso3 T0 = tool_pose_at_q0();
  for (int c = 0; c < 20; ++c) {
    MoveRequest r;
    r.kind = MoveKind::Linear;
    r.q_dest_rad = kQ0;
    r.q_dest_rad[6] = U(rng);
    r.T_world_tool_dest = T0;
    r.T_world_tool_dest.translation() += 0.12 * Vec3(U(rng), U(rng), U(rng));
    r.speed_pct = 30 + 70 * std::fabs(U(rng));
    MoveState st;
    ASSERT_EQ(plan(r, kQ0, arm(), limits(), st), PlanStatus::Ok) << c;
    SpeedState sp;
    sp.monitor_cmd_pct = 40.0;  // slewing down during the prediction
    for (int i = 0; i < 8; ++i) (void)step(st, arm(), sp.scale(), 0.016);
    std::vector<PredictedSample> pred(3000);
    const std::size_t n = predict(st, sp, arm(), 0.016, pred.data(), pred.size());
    ASSERT_GT(n, 0u);
    EXPECT_EQ(pred[n - 1].status, StepStatus::Done);
    for (std::size_t i = 0; i < n; ++i) {
      sp.step(0.016);
      const StepStatus s = step(st, arm(), sp.scale(), 0.016);
      ASSERT_EQ(s, pred[i].status);
      ASSERT_EQ(st.q_rad, pred[i].q_rad);
    }
  }
  // predict_stop: comes to rest within the stop estimate.
  MoveRequest r;
  r.kind = MoveKind::Joint;
  r.q_dest_rad = {2.9, -0.5, 2.0, -0.4, 1.2, 0.8, 0.5, 0.0};
  MoveState st;
  ASSERT_EQ(plan(r, kQ0, arm(), limits(), st), PlanStatus::Ok);
  for (int i = 0; i < 15; ++i) (void)step(st, arm(), 1.0, 0.016);
  const StopEstimate e = stopping(st, 0.016);
  std::vector<PredictedSample> pred(200);
  const std::size_t n = predict_stop(st, SpeedState{}, arm(), 0.016, pred.data(), pred.size());
  ASSERT_EQ(n, pred.size());  // held at standstill: still "moving" (not done)
  std::size_t k = 0;
  while (k < n && pred[k].sd > 0.0) ++k;
  EXPECT_EQ(k + 1, e.cycles);
  EXPECT_NEAR(pred[k].s - st.s, e.distance, 1e-12);
}

TEST(Move, LineOutOfReachIsRefusedByPlanAndStoppedByStep) {
  const Iso3 T0 = tool_pose_at_q0();
  MoveRequest r;
  r.kind = MoveKind::Linear;
  r.q_dest_rad = kQ0;
  r.T_world_tool_dest = T0;
  r.T_world_tool_dest.translation() += Vec3(0.8, 0.0, 0.0);  // beyond the reach
  MoveState st;
  EXPECT_EQ(plan(r, kQ0, arm(), limits(), st), PlanStatus::Unreachable);
  // A state whose line leaves the workspace mid-way (as if the plan had not checked it):
  // step() stops on the boundary with sd = 0 and keeps the last good joints.
  r.T_world_tool_dest.translation() = T0.translation() + Vec3(0.02, 0.0, 0.0);
  ASSERT_EQ(plan(r, kQ0, arm(), limits(), st), PlanStatus::Ok);
  st.p_delta_m = {0.8, 0.0, 0.0};
  st.v_max = 1.0 / 0.8;
  st.accel = st.decel = st.stop_decel = 4.0 / 0.8;
  StepStatus s = StepStatus::Moving;
  JointArray last = st.q_rad;
  int n = 0;
  for (; n < 1000 && s == StepStatus::Moving; ++n) {
    last = st.q_rad;
    s = step(st, arm(), 1.0, 0.016);
  }
  EXPECT_EQ(s, StepStatus::Unreachable);
  EXPECT_EQ(st.sd, 0.0);
  EXPECT_EQ(st.q_rad, last);
  EXPECT_GT(st.s, 0.0);
  EXPECT_LT(st.s, 1.0);
}

// PredictionMemo returns exactly what predict() returns, for the watchdog's pattern (each call
// from the state two cycles after the last call's start) and for states it has not seen (a
// speed change, a stop, a jump, another move), with horizons longer than its capacity too.
TEST(Move, PredictionMemoEqualsPredict) {
  std::mt19937_64 rng(91);
  std::uniform_real_distribution<Scalar> U(-1.0, 1.0);
  const Iso3 T0 = tool_pose_at_q0();
  const kinematics::ArmKinematics k = arm();
  PredictionMemo<40> memo;
  std::vector<PredictedSample> want(64), got(64);
  for (int c = 0; c < 12; ++c) {
    MoveRequest r;
    r.kind = c % 3 == 0 ? MoveKind::Joint : MoveKind::Linear;
    r.q_dest_rad = kQ0;
    for (std::size_t j = 0; j < 7; ++j) r.q_dest_rad[j] += c % 3 == 0 ? U(rng) : 0.0;
    r.T_world_tool_dest = T0;
    r.T_world_tool_dest.translation() += 0.12 * Vec3(U(rng), U(rng), U(rng));
    MoveState st;
    ASSERT_EQ(plan(r, kQ0, k, limits(), st), PlanStatus::Ok) << c;
    SpeedState sp;
    for (int sample = 0; sample < 60 && !st.done; ++sample) {
      if (sample == 20) sp.monitor_cmd_pct = 50.0;  // a speed request
      if (sample == 35) st.stopping = true;         // a controlled stop
      // Mostly one horizon; now and then another (longer than the memo: 40 cycles).
      const std::size_t n =
          sample % 7 == 3 ? 1 + static_cast<std::size_t>(std::fabs(U(rng)) * 63) : 30;
      const std::size_t nw = predict(st, sp, k, 0.016, want.data(), n);
      const std::size_t ng = memo.predict(st, sp, k, 0.016, got.data(), n);
      ASSERT_EQ(nw, ng) << c << " " << sample;
      for (std::size_t i = 0; i < nw; ++i) {
        ASSERT_EQ(want[i].q_rad, got[i].q_rad) << c << " " << sample << " " << i;
        ASSERT_EQ(want[i].s, got[i].s);
        ASSERT_EQ(want[i].sd, got[i].sd);
        ASSERT_EQ(want[i].status, got[i].status);
      }
      for (int i = 0; i < 2; ++i) {  // the firmware's two cycles until the next sample
        sp.step(0.016);
        (void)step(st, k, sp.scale(), 0.016);
      }
      st.cycles = 0;  // the watchdog's reconstructed state does not carry the counter
    }
  }
  EXPECT_GT(memo.reused(), 5 * memo.stepped()) << "consecutive predictions should overlap";
}

TEST(Speed, MonitorSlewAndHeartbeatRamp) {
  SpeedState s;
  s.monitor_cmd_pct = 50.0;
  s.slew_pct_per_s = 100.0;
  s.step(0.016);
  EXPECT_NEAR(s.monitor_pct, 98.4, 1e-12);
  s.hb_target = 0.0;
  s.step(0.016);
  EXPECT_NEAR(s.hb_scale, 1.0 - 4.0 * 0.016, 1e-12);
  EXPECT_NEAR(s.scale(), s.monitor_pct / 100.0 * s.hb_scale, 1e-15);
  for (int i = 0; i < 1000; ++i) s.step(0.016);
  EXPECT_EQ(s.monitor_pct, 50.0);
  EXPECT_EQ(s.hb_scale, 0.0);
}

// move_planning.hpp: what the firmware does when a move starts, and the watchdog to predict it.
protocol::Move cartesian_move_to(const Iso3& T) {
  protocol::Move m;
  m.type = MoveKind::Linear;
  m.cartesian_target = true;
  const Quat q(T.linear());
  m.quat_target_wxyz = {q.w(), q.x(), q.y(), q.z()};
  m.p_target_m = {T.translation().x(), T.translation().y(), T.translation().z()};
  return m;
}

TEST(MovePlanning, JointTargetRequestAimsAtTheToolPoseOfItsJoints) {
  protocol::Move m;
  m.type = MoveKind::Joint;
  m.q_target_rad = {0.9, -0.5, 2.0, -0.4, 1.2, 0.8, 0.5, 0.0};
  m.speed_pct = 40;
  m.accel_pct = 30;
  m.decel_pct = 20;
  const MoveRequest r = move_request(m, arm());
  EXPECT_EQ(r.kind, MoveKind::Joint);
  EXPECT_EQ(r.q_dest_rad, m.q_target_rad);
  EXPECT_EQ(r.speed_pct, 40);
  EXPECT_EQ(r.accel_pct, 30);
  EXPECT_EQ(r.decel_pct, 20);
  EXPECT_TRUE(r.T_world_tool_dest.isApprox(arm().tool_pose(arm_part(m.q_target_rad)), 1e-12));
}

TEST(MovePlanning, CartesianTargetResolvesNearestWithTheTableAndReachesThePose) {
  const JointArray q_goal{0.5, -0.9, 2.5, 0.2, 1.0, 0.4, 0.0, 0.0};
  const Iso3 T = arm().tool_pose(arm_part(q_goal));
  protocol::Move m = cartesian_move_to(T);
  m.table_target_rad = 0.4;
  JointArray q_from = q_goal;
  for (std::size_t j = 0; j < 6; ++j) q_from[j] += 0.05;  // near the goal's branch
  q_from[7] = 5.0;                                        // beyond dof = 7: cleared
  JointArray q_dest{};
  kinematics::IkStatus ik = kinematics::IkStatus::Unreachable;
  ASSERT_TRUE(resolve_target(m, q_from, arm(), limits(), q_dest, &ik));
  EXPECT_EQ(ik, kinematics::IkStatus::Ok);
  for (std::size_t j = 0; j < 6; ++j) EXPECT_NEAR(q_dest[j], q_goal[j], 1e-6) << "joint " << j;
  EXPECT_EQ(q_dest[6], 0.4);
  EXPECT_EQ(q_dest[7], 0.0);
  Scalar pos_m = 1, rot_rad = 1;
  kinematics::ArmKinematics::pose_error(arm().tool_pose(arm_part(q_dest)), T, pos_m, rot_rad);
  EXPECT_LT(pos_m, 1e-9);
  EXPECT_LT(rot_rad, 1e-8);
  // The request of the resolved move aims at the given pose, not at FK of the joints.
  protocol::Move resolved = m;
  resolved.q_target_rad = q_dest;
  const MoveRequest r = move_request(resolved, arm());
  EXPECT_EQ(r.kind, MoveKind::Linear);
  EXPECT_TRUE(r.T_world_tool_dest.isApprox(target_pose(m), 0.0));
  EXPECT_TRUE(target_pose(m).isApprox(T, 1e-12));
  // Resolving in place (the firmware writes into the move's own joint target) is the same.
  protocol::Move in_place = m;
  ASSERT_TRUE(resolve_target(in_place, q_from, arm(), limits(), in_place.q_target_rad));
  EXPECT_EQ(in_place.q_target_rad, q_dest);
}

TEST(MovePlanning, UnreachableTargetIsRefusedAndLeavesTheDestination) {
  Iso3 T = Iso3::Identity();
  T.translation() = Vec3(5.0, 0.0, 0.5);  // far outside the reach
  const protocol::Move m = cartesian_move_to(T);
  JointArray q_dest{};
  q_dest.fill(7.0);
  kinematics::IkStatus ik = kinematics::IkStatus::Ok;
  EXPECT_FALSE(resolve_target(m, kQ0, arm(), limits(), q_dest, &ik));
  EXPECT_EQ(ik, kinematics::IkStatus::Unreachable);
  for (const Scalar q : q_dest) EXPECT_EQ(q, 7.0);
}

}  // namespace
}  // namespace vigil::motion
