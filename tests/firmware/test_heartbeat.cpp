// Heartbeat supervision: states, the documented curve, the ramp, Lost stop and recovery.
#include <gtest/gtest.h>

#include <cmath>

#include "rig.hpp"

namespace vigil::firmware::test {
namespace {

ControllerConfig hb_config() { return supervised_config(); }

/// The curve of docs/firmware.md.
Scalar curve(std::int64_t age_ns, const HeartbeatConfig& h) {
  if (age_ns <= h.late_ns) return 1.0;
  if (age_ns >= h.lost_ns) return 0.0;
  return std::pow(
      static_cast<Scalar>(h.lost_ns - age_ns) / static_cast<Scalar>(h.lost_ns - h.late_ns),
      h.curve_exponent);
}

TEST(Heartbeat, WaitingHoldsMotionUntilTheFirstHeartbeat) {
  Rig rig(hb_config());
  const MoveSpec m = joint_move(far_q());
  ASSERT_TRUE(rig.ctl->load_program(&m, 1));
  rig.run(20);
  EXPECT_EQ(rig.out->supervision, Supervision::Waiting);
  EXPECT_FALSE(rig.out->moving);
  EXPECT_EQ(rig.out->heartbeat_scale, 0.0);
  EXPECT_EQ(rig.out->program_state, ProgramState::Ready);
  rig.heartbeat();
  rig.step();
  rig.step();
  EXPECT_EQ(rig.out->supervision, Supervision::Ok);
  EXPECT_EQ(rig.out->heartbeat_age_ns, kCycleNs);  // arrival stamp: the cycle it came in
  EXPECT_TRUE(rig.out->moving);
  // Nothing moved while waiting, so the first heartbeat sets the scale at once: the program
  // starts at full speed (its own acceleration limit governs the start), not under a ramp.
  EXPECT_EQ(rig.out->heartbeat_scale, 1.0);
}

TEST(Heartbeat, CurveTraceMatchesTheFormulaAndTheRamp) {
  for (Scalar exponent : {1.0, 2.0}) {
    ControllerConfig cfg = hb_config();
    cfg.heartbeat.curve_exponent = exponent;
    cfg.heartbeat.ramp_down_per_s = 20.0;  // fast enough to follow the curve
    Rig rig(cfg);
    // Heartbeats every 32 ms for a while: scale ramps to 1.
    for (int i = 0; i < 200; ++i) {
      if (i % 2 == 0) rig.heartbeat();
      rig.step();
    }
    EXPECT_EQ(rig.out->supervision, Supervision::Ok);
    EXPECT_DOUBLE_EQ(rig.out->heartbeat_scale, 1.0);
    const std::uint32_t deg0 = rig.out->degradations;
    Scalar scale = rig.out->heartbeat_scale;
    bool saw_late = false;
    for (int i = 0; i < 30; ++i) {  // heartbeats stop
      rig.step();
      const HeartbeatConfig& h = cfg.heartbeat;
      const std::int64_t age = rig.out->heartbeat_age_ns;
      const Scalar target = curve(age, h);
      // The ramp: move towards the target by at most ramp_down * dt.
      const Scalar expect = std::max(target, scale - h.ramp_down_per_s * kDt);
      EXPECT_NEAR(rig.out->heartbeat_scale, std::min(expect, scale), 1e-12) << "age " << age;
      scale = rig.out->heartbeat_scale;
      if (age <= h.late_ns) {
        EXPECT_EQ(rig.out->supervision, Supervision::Ok);
      } else if (age < h.lost_ns) {
        EXPECT_EQ(rig.out->supervision, Supervision::Late);
        saw_late = true;
      } else {
        EXPECT_EQ(rig.out->supervision, Supervision::Lost);
      }
      EXPECT_NEAR(rig.out->monitor_speed_eff_pct, 100.0 * rig.out->heartbeat_scale, 1e-12);
    }
    EXPECT_TRUE(saw_late);
    EXPECT_EQ(rig.out->degradations, deg0 + 2);  // Ok -> Late, Late -> Lost
    EXPECT_EQ(rig.out->stop_reason, StopReason::HeartbeatLost);
  }
}

TEST(Heartbeat, LateSlowsLostStopsAndOnTimeRampsBackUp) {
  const ControllerConfig cfg = hb_config();
  Rig rig(cfg);
  const MoveSpec m = joint_move(far_q(), 10.0);
  ASSERT_TRUE(rig.ctl->load_program(&m, 1));
  for (int i = 0; i < 100; ++i) {
    if (i % 2 == 0) rig.heartbeat();
    rig.step();
  }
  ASSERT_TRUE(rig.out->moving);
  const Scalar decel = rig.out->current.state.stop_decel;
  const Scalar v_cruise = rig.out->motion.path_sd_per_s;
  // Heartbeats stop: slow-down along the curve, then a controlled stop.
  Scalar prev = rig.out->motion.path_sd_per_s;
  for (int i = 0; i < 60; ++i) {
    rig.step();
    EXPECT_LE(prev - rig.out->motion.path_sd_per_s, decel * kDt * (1 + 1e-9));
    prev = rig.out->motion.path_sd_per_s;
  }
  EXPECT_FALSE(rig.out->moving);
  EXPECT_EQ(rig.out->stop_reason, StopReason::HeartbeatLost);
  EXPECT_TRUE(rig.out->current.held);
  EXPECT_FALSE(rig.out->estop_latched);  // not a latch
  // Back on time: after recover_ok_cycles Ok cycles the move ramps back up and finishes.
  for (int i = 0; i < 200; ++i) {
    if (i % 2 == 0) rig.heartbeat();
    rig.step();
    if (i == 2) {
      EXPECT_EQ(rig.out->stop_reason, StopReason::HeartbeatLost);  // recovery not yet complete
    }
  }
  EXPECT_EQ(rig.out->stop_reason, StopReason::None);
  EXPECT_EQ(rig.out->last_stop_reason, StopReason::HeartbeatLost);
  EXPECT_NEAR(rig.out->heartbeat_scale, 1.0, 1e-12);
  EXPECT_NEAR(rig.out->motion.path_sd_per_s, v_cruise, 1e-9);
  for (int i = 0; i < 2000 && rig.out->program_state != ProgramState::Completed; ++i) {
    if (i % 2 == 0) rig.heartbeat();
    rig.step();
  }
  EXPECT_EQ(rig.out->program_state, ProgramState::Completed);
  EXPECT_EQ(rig.out->q_cmd_rad, far_q());
}

TEST(Heartbeat, StaleHeartbeatsAreIgnored) {
  Rig rig(hb_config());
  rig.heartbeat();  // seq 1
  rig.run(2);
  HostMessage old;
  old.kind = HostMessageKind::Heartbeat;
  old.seq = 1;  // duplicate
  for (int i = 0; i < 10; ++i) {
    rig.send(old);
    rig.step();
  }
  EXPECT_EQ(rig.out->acks.size(), 1u);
  EXPECT_EQ(rig.out->acks[0].code, AckCode::RejectedStale);
  EXPECT_EQ(rig.out->heartbeat_age_ns, 11 * kCycleNs);  // not refreshed by duplicates
}

TEST(Heartbeat, ManualJogIsScaledAndStoppedToo) {
  Rig rig(hb_config());
  rig.in.pendant.mode_switch = Mode::Manual;
  rig.in.pendant.jog_mode = JogMode::Joint;
  rig.in.pendant.jog_axis = 0;
  rig.in.pendant.jog_direction = 1;
  rig.in.pendant.jog_speed_pct = 100;
  rig.run(5);
  EXPECT_FALSE(rig.out->moving);  // Waiting: no jog
  for (int i = 0; i < 100; ++i) {
    if (i % 2 == 0) rig.heartbeat();
    rig.step();
  }
  EXPECT_TRUE(rig.out->moving);
  const Scalar v = rig.out->qd_cmd_rad_s[0];
  rig.run(12);  // 12 cycles without heartbeat: age 192 ms, Late
  EXPECT_EQ(rig.out->supervision, Supervision::Late);
  EXPECT_LT(rig.out->qd_cmd_rad_s[0], v);
  rig.run(40);
  EXPECT_EQ(rig.out->stop_reason, StopReason::HeartbeatLost);
  EXPECT_FALSE(rig.out->moving);
}

TEST(Heartbeat, OffWhenDisabled) {
  Rig rig;  // reference_config: disabled
  rig.step();
  EXPECT_EQ(rig.out->supervision, Supervision::Off);
  EXPECT_EQ(rig.out->heartbeat_scale, 1.0);
}

}  // namespace
}  // namespace vigil::firmware::test
