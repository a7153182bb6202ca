// Echo-age supervision (the PC must have seen a recent state) and the decision every heartbeat
// carries.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "rig.hpp"

namespace vigil::firmware::test {
namespace {

ControllerConfig hb_config() { return supervised_config(); }

/// The curve of docs/firmware.md on the echo thresholds.
Scalar echo_curve(std::int64_t age_ns, const HeartbeatConfig& h) {
  if (age_ns <= h.echo_late_ns) return 1.0;
  if (age_ns >= h.echo_lost_ns) return 0.0;
  return std::pow(static_cast<Scalar>(h.echo_lost_ns - age_ns) /
                      static_cast<Scalar>(h.echo_lost_ns - h.echo_late_ns),
                  h.curve_exponent);
}

/// A watchdog that sees every state: heartbeats every 32 ms echoing the newest one.
void run_seeing(Rig& rig, int cycles) {
  for (int i = 0; i < cycles; ++i) {
    if (rig.cycles % 2 == 0) rig.heartbeat();
    rig.step();
  }
}

/// A blind watchdog: heartbeats every 32 ms, all echoing the same old state.
void run_blind(Rig& rig, int cycles, std::uint32_t echoed) {
  for (int i = 0; i < cycles; ++i) {
    if (rig.cycles % 2 == 0) rig.heartbeat_echoing(echoed);
    rig.step();
  }
}

Rig moving_rig(const ControllerConfig& cfg, Scalar speed_pct) {
  Rig rig(cfg);
  static MoveSpec m;
  m = joint_move(far_q(), speed_pct);
  EXPECT_TRUE(rig.ctl->load_program(&m, 1));
  return rig;
}

TEST(Echo, AgeCountsFromTheCycleOfTheEchoedState) {
  Rig rig(hb_config());
  run_seeing(rig, 100);
  std::int64_t lo = INT64_MAX, hi = 0;
  for (int i = 0; i < 40; ++i) {
    run_seeing(rig, 1);
    lo = std::min(lo, rig.out->echo_age_ns);
    hi = std::max(hi, rig.out->echo_age_ns);
    EXPECT_EQ(rig.out->echo_supervision, Supervision::Ok);
    EXPECT_EQ(rig.out->supervision, Supervision::Ok);
  }
  // The state of cycle k is echoed by the heartbeat sent one cycle later (the PC's hold), which
  // arrives in cycle k+2 and is applied in k+3: 48 ms, then one more cycle until the next echo.
  EXPECT_EQ(lo, 3 * kCycleNs);
  EXPECT_EQ(hi, 4 * kCycleNs);
  // A lagging PC (echoing the state of 4 publishes ago) shows an age 4 state periods older.
  const std::uint32_t lag = 4;
  for (int i = 0; i < 10; ++i) {
    if (rig.cycles % 2 == 0) rig.heartbeat_echoing(rig.state_seq - lag);
    rig.step();
  }
  EXPECT_GE(rig.out->echo_age_ns, 3 * kCycleNs + static_cast<std::int64_t>(lag) * 2 * kCycleNs);
  EXPECT_LE(rig.out->echo_age_ns, 4 * kCycleNs + static_cast<std::int64_t>(lag) * 2 * kCycleNs);
  EXPECT_LE(rig.out->heartbeat_age_ns, 2 * kCycleNs);  // heartbeats on time all along
  EXPECT_EQ(rig.out->echo_supervision, Supervision::Ok);
}

TEST(Echo, BlindButHeartbeatingFollowsTheEchoCurveAndStops) {
  const ControllerConfig cfg = hb_config();
  Rig rig = moving_rig(cfg, 10.0);
  run_seeing(rig, 100);
  ASSERT_TRUE(rig.out->moving);
  const std::uint32_t frozen = rig.state_seq;
  const std::uint32_t deg0 = rig.out->degradations;
  const HeartbeatConfig& h = cfg.heartbeat;
  Scalar scale = rig.out->heartbeat_scale;
  bool saw_late = false;
  int cycles = 0;
  std::int64_t standstill_age = -1;
  while (cycles < 200) {
    run_blind(rig, 1, frozen);
    ++cycles;
    const StepOutput& o = *rig.out;
    EXPECT_EQ(o.heartbeat_supervision, Supervision::Ok) << "heartbeats keep flowing";
    const Scalar target = echo_curve(o.echo_age_ns, h);
    EXPECT_NEAR(o.heartbeat_scale,
                std::max(std::min(target, scale), scale - h.ramp_down_per_s * kDt), 1e-12)
        << "echo age " << o.echo_age_ns;
    scale = o.heartbeat_scale;
    if (o.echo_age_ns <= h.echo_late_ns) {
      EXPECT_EQ(o.supervision, Supervision::Ok);
    } else if (o.echo_age_ns < h.echo_lost_ns) {
      EXPECT_EQ(o.supervision, Supervision::Late);
      EXPECT_EQ(o.echo_supervision, Supervision::Late);
      saw_late = true;
    } else {
      EXPECT_EQ(o.supervision, Supervision::Lost);
      EXPECT_EQ(o.stop_reason, StopReason::HeartbeatLost);
      if (!o.moving && standstill_age < 0) standstill_age = o.echo_age_ns;
    }
  }
  EXPECT_TRUE(saw_late);
  EXPECT_EQ(rig.out->degradations, deg0 + 2);
  EXPECT_FALSE(rig.out->moving);
  EXPECT_TRUE(rig.out->current.held);
  EXPECT_FALSE(rig.out->estop_latched);
  // The documented bound: echo_late + 1/ramp_down + 100 ms (docs/firmware.md).
  ASSERT_GT(standstill_age, 0);
  EXPECT_LE(standstill_age,
            h.echo_late_ns + static_cast<std::int64_t>(1e9 / h.ramp_down_per_s) + 100'000'000);
}

TEST(Echo, FreshEchoesAgainRecoverAndTheMoveFinishes) {
  Rig rig = moving_rig(hb_config(), 10.0);
  run_seeing(rig, 100);
  const Scalar v_cruise = rig.out->motion.path_sd_per_s;
  run_blind(rig, 60, rig.state_seq);
  ASSERT_EQ(rig.out->stop_reason, StopReason::HeartbeatLost);
  ASSERT_FALSE(rig.out->moving);
  run_seeing(rig, 3);
  EXPECT_EQ(rig.out->stop_reason, StopReason::HeartbeatLost);  // recover_ok_cycles not yet
  run_seeing(rig, 200);
  EXPECT_EQ(rig.out->stop_reason, StopReason::None);
  EXPECT_EQ(rig.out->supervision, Supervision::Ok);
  EXPECT_NEAR(rig.out->heartbeat_scale, 1.0, 1e-12);
  EXPECT_NEAR(rig.out->motion.path_sd_per_s, v_cruise, 1e-9);
  for (int i = 0; i < 3000 && rig.out->program_state != ProgramState::Completed; ++i)
    run_seeing(rig, 1);
  EXPECT_EQ(rig.out->program_state, ProgramState::Completed);
}

TEST(Echo, UnknownOrTooOldSeqCountsAsNoEcho) {
  const ControllerConfig cfg = hb_config();
  Rig rig(cfg);
  run_seeing(rig, 200);  // 100 states published: the ring holds the last kEchoRingCapacity
  const std::int64_t age0 = rig.out->echo_age_ns;
  const std::uint32_t unknown0 = rig.out->echo_unknown;
  const std::uint32_t too_old = rig.state_seq - static_cast<std::uint32_t>(kEchoRingCapacity);
  const std::uint32_t future = rig.state_seq + 500;  // never published (a forged echo)
  for (int i = 0; i < 10; ++i) {
    if (rig.cycles % 2 == 0) rig.heartbeat_echoing(i % 4 == 0 ? too_old : future);
    rig.step();
  }
  EXPECT_EQ(rig.out->echo_unknown, unknown0 + 5);
  EXPECT_EQ(rig.out->heartbeat_supervision, Supervision::Ok);
  // No echo refreshed the age: it counts on from the last good echo.
  EXPECT_EQ(rig.out->echo_age_ns, age0 + 10 * kCycleNs);
  run_blind(rig, 40, future);
  EXPECT_EQ(rig.out->supervision, Supervision::Lost);
}

TEST(Echo, ABlindWatchdogFromTheStartNeverLetsTheRobotMove) {
  Rig rig = moving_rig(hb_config(), 100.0);
  run_blind(rig, 200, 0);  // heartbeats, but the PC has never seen a state
  EXPECT_EQ(rig.out->heartbeat_supervision, Supervision::Ok);
  EXPECT_EQ(rig.out->echo_supervision, Supervision::Waiting);
  EXPECT_EQ(rig.out->supervision, Supervision::Waiting);
  EXPECT_FALSE(rig.out->moving);
  EXPECT_EQ(rig.out->program_state, ProgramState::Ready);
  run_seeing(rig, 4);
  EXPECT_TRUE(rig.out->moving);
}

/// Cycles from the last good heartbeat/echo to standstill, AUTO at full speed and in a jog.
struct ToStandstill {
  std::int64_t auto_hb_ms = -1, auto_echo_ms = -1, jog_hb_ms = -1, jog_echo_ms = -1;
};

std::int64_t run_to_standstill(Rig& rig, bool blind) {
  const std::uint32_t frozen = rig.state_seq;
  for (int i = 1; i < 200; ++i) {
    if (blind && rig.cycles % 2 == 0) rig.heartbeat_echoing(frozen);
    rig.step();
    if (!rig.out->moving && rig.out->stop_reason == StopReason::HeartbeatLost) {
      return blind ? rig.out->echo_age_ns / 1'000'000 : rig.out->heartbeat_age_ns / 1'000'000;
    }
  }
  return -1;
}

TEST(Echo, LossToStandstillFiguresInAutoAndManualAreWithinTheBounds) {
  const ControllerConfig cfg = hb_config();
  const HeartbeatConfig& h = cfg.heartbeat;
  const std::int64_t ramp_ms = static_cast<std::int64_t>(1e3 / h.ramp_down_per_s);
  ToStandstill f;
  for (int blind = 0; blind < 2; ++blind) {
    Rig a = moving_rig(cfg, 100.0);
    run_seeing(a, 40);
    ASSERT_TRUE(a.out->moving);
    (blind ? f.auto_echo_ms : f.auto_hb_ms) = run_to_standstill(a, blind != 0);
    Rig j(cfg);
    j.hold_jog_key(JogMode::World, 0);
    run_seeing(j, 40);
    ASSERT_TRUE(j.out->moving);
    (blind ? f.jog_echo_ms : f.jog_hb_ms) = run_to_standstill(j, blind != 0);
  }
  std::printf(
      "loss to standstill (ms): auto heartbeat %lld echo %lld; jog heartbeat %lld echo %lld\n",
      static_cast<long long>(f.auto_hb_ms), static_cast<long long>(f.auto_echo_ms),
      static_cast<long long>(f.jog_hb_ms), static_cast<long long>(f.jog_echo_ms));
  const std::int64_t hb_bound = h.late_ns / 1'000'000 + ramp_ms + 100;
  const std::int64_t echo_bound = h.echo_late_ns / 1'000'000 + ramp_ms + 100;
  for (std::int64_t v : {f.auto_hb_ms, f.jog_hb_ms}) {
    EXPECT_GT(v, h.late_ns / 1'000'000);
    EXPECT_LE(v, hb_bound);
  }
  for (std::int64_t v : {f.auto_echo_ms, f.jog_echo_ms}) {
    EXPECT_GT(v, h.echo_late_ns / 1'000'000);
    EXPECT_LE(v, echo_bound);
  }
}

TEST(Echo, ManualJogFollowsTheEchoCurve) {
  const ControllerConfig cfg = hb_config();
  Rig rig(cfg);
  rig.hold_jog_key(JogMode::Joint, 0);
  run_seeing(rig, 100);
  const Scalar v = rig.out->qd_cmd_rad_s[0];
  ASSERT_GT(v, 0.0);
  const std::uint32_t frozen = rig.state_seq;
  bool slowed_while_late = false;
  for (int i = 0; i < 60; ++i) {
    run_blind(rig, 1, frozen);
    if (rig.out->echo_supervision == Supervision::Late && rig.out->qd_cmd_rad_s[0] < v * 0.99) {
      slowed_while_late = true;
      EXPECT_NEAR(rig.out->qd_cmd_rad_s[0], v * rig.out->heartbeat_scale, v * 0.02);
    }
  }
  EXPECT_TRUE(slowed_while_late);
  EXPECT_EQ(rig.out->stop_reason, StopReason::HeartbeatLost);
  EXPECT_FALSE(rig.out->moving);
}

// ---- the decision in every heartbeat ----

HeartbeatDecision estop_decision(std::uint32_t seq) {
  HeartbeatDecision d;
  d.estop_wanted = true;
  d.estop_seq = seq;
  return d;
}

HeartbeatDecision speed_decision(Scalar pct, std::uint32_t seq) {
  HeartbeatDecision d;
  d.monitor_speed_pct = pct;
  d.monitor_speed_seq = seq;
  return d;
}

TEST(Decision, EStopInAHeartbeatLatchesTheFirstCycleItIsSeen) {
  Rig rig = moving_rig(hb_config(), 100.0);
  run_seeing(rig, 40);
  ASSERT_TRUE(rig.out->moving);
  rig.heartbeat_echoing(rig.state_seq, estop_decision(1));
  rig.step();  // arrives
  EXPECT_FALSE(rig.out->estop_latched);
  rig.step();  // applied, as a request would be
  EXPECT_TRUE(rig.out->estop_latched);
  EXPECT_EQ(rig.out->stop_reason, StopReason::EStopHost);
  EXPECT_EQ(rig.out->acks.size(), 1u);  // the heartbeat's own ack only
  EXPECT_TRUE(rig.out->estop_from_heartbeat);
  EXPECT_EQ(rig.out->heartbeat_estops, 1u);
  // The request itself, arriving later, is acknowledged as applied; nothing else changes.
  const HostMessage r = estop_msg(1);
  rig.send(r);
  rig.step();
  rig.step();
  ASSERT_EQ(rig.out->acks.size(), 1u);
  EXPECT_EQ(rig.out->acks[0].kind, HostMessageKind::EStop);
  EXPECT_EQ(rig.out->acks[0].code, AckCode::Accepted);
  rig.send(r);  // a duplicate of it is stale
  rig.step();
  rig.step();
  ASSERT_EQ(rig.out->acks.size(), 1u);
  EXPECT_EQ(rig.out->acks[0].code, AckCode::RejectedStale);
}

TEST(Decision, AnOldDecisionNeverUndoesANewerRequest) {
  Rig rig = moving_rig(hb_config(), 100.0);
  run_seeing(rig, 20);
  rig.send(speed_msg(30.0, 2));
  run_seeing(rig, 2);
  EXPECT_EQ(rig.out->monitor_speed_cmd_pct, 30.0);
  // A delayed heartbeat still carrying the decision of request 1 (100 %): ignored.
  rig.heartbeat_echoing(rig.state_seq, speed_decision(100.0, 1));
  rig.run(2);
  EXPECT_EQ(rig.out->monitor_speed_cmd_pct, 30.0);
  // A heartbeat with the newer decision 3 applies it before its request arrives...
  rig.heartbeat_echoing(rig.state_seq, speed_decision(50.0, 3));
  rig.run(2);
  EXPECT_EQ(rig.out->monitor_speed_cmd_pct, 50.0);
  // ... and the late request 2 (30 %) is stale; request 3 is acknowledged as applied.
  rig.send(speed_msg(30.0, 2));
  rig.run(2);
  EXPECT_EQ(rig.out->monitor_speed_cmd_pct, 50.0);
  ASSERT_EQ(rig.out->acks.size(), 1u);
  EXPECT_EQ(rig.out->acks[0].code, AckCode::RejectedStale);
  rig.send(speed_msg(50.0, 3));
  rig.run(2);
  ASSERT_EQ(rig.out->acks.size(), 1u);
  EXPECT_EQ(rig.out->acks[0].code, AckCode::Accepted);
  EXPECT_EQ(rig.out->monitor_speed_cmd_pct, 50.0);
}

TEST(Decision, SameBehaviourWhicheverCopyArrivesFirst) {
  // Rig A gets each request before the heartbeat carrying it, rig B after; outputs must match.
  const ControllerConfig cfg = hb_config();
  Rig a = moving_rig(cfg, 100.0);
  Rig b = moving_rig(cfg, 100.0);
  HeartbeatDecision d;
  auto request = [](HostMessageKind k, std::uint32_t seq, const HeartbeatDecision& dd) {
    HostMessage m;
    m.kind = k;
    m.seq = seq;
    m.monitor_speed_pct = dd.monitor_speed_pct;
    m.beep_level = dd.beep_level;
    m.message_code = dd.message_code;
    return m;
  };
  for (int i = 0; i < 400; ++i) {
    HostMessage req;
    bool have_req = false;
    if (i == 60) {
      d.monitor_speed_pct = 40.0;
      d.monitor_speed_seq = 1;
      req = request(HostMessageKind::MonitorSpeed, 1, d);
      have_req = true;
    } else if (i == 90) {
      d.beep_level = 5;
      d.message_code = 12;
      d.feedback_seq = 1;
      req = request(HostMessageKind::PendantFeedback, 1, d);
      have_req = true;
    } else if (i == 150) {
      d.estop_wanted = true;
      d.estop_seq = 1;
      req = request(HostMessageKind::EStop, 1, d);
      have_req = true;
    }
    if (have_req) a.send(req);
    if (a.cycles % 2 == 0) {
      a.heartbeat_echoing(a.state_seq, d);
      b.heartbeat_echoing(b.state_seq, d);
    }
    if (have_req) b.send(req);  // after the heartbeat that already carries it
    a.step();
    b.step();
    ASSERT_EQ(a.out->q_cmd_rad, b.out->q_cmd_rad) << "cycle " << i;
    ASSERT_EQ(a.out->monitor_speed_cmd_pct, b.out->monitor_speed_cmd_pct) << "cycle " << i;
    ASSERT_EQ(a.out->estop_latched, b.out->estop_latched) << "cycle " << i;
    ASSERT_EQ(a.out->beep_level, b.out->beep_level) << "cycle " << i;
    ASSERT_EQ(a.out->message_code, b.out->message_code) << "cycle " << i;
    for (const Ack& x : a.out->acks) {
      if (x.kind == HostMessageKind::Heartbeat) continue;
      bool found = false;
      for (const Ack& y : b.out->acks)
        found = found || (y.kind == x.kind && y.seq == x.seq && y.code == x.code);
      EXPECT_TRUE(found) << "cycle " << i;
    }
  }
  EXPECT_TRUE(a.out->estop_latched);
  EXPECT_EQ(a.out->monitor_speed_cmd_pct, 40.0);
  EXPECT_EQ(b.out->beep_level, 5);
}

TEST(Decision, AnEStopDecisionAlreadyAppliedDoesNotRelatchAfterAReset) {
  Rig rig = moving_rig(hb_config(), 100.0);
  run_seeing(rig, 40);
  const HeartbeatDecision d = estop_decision(1);
  for (int i = 0; i < 100; ++i) {
    if (rig.cycles % 2 == 0) rig.heartbeat_echoing(rig.state_seq, d);
    rig.step();
  }
  ASSERT_TRUE(rig.out->estop_latched);
  ASSERT_FALSE(rig.out->moving);
  rig.in.pendant.reset_pressed = true;
  rig.heartbeat_echoing(rig.state_seq, d);
  rig.step();
  rig.in.pendant.reset_pressed = false;
  for (int i = 0; i < 20; ++i) {
    if (rig.cycles % 2 == 0) rig.heartbeat_echoing(rig.state_seq, d);  // heartbeats still in flight
    rig.step();
  }
  EXPECT_FALSE(rig.out->estop_latched);
  // A new e-stop decision (the watchdog's next request) latches again.
  rig.heartbeat_echoing(rig.state_seq, estop_decision(2));
  rig.run(2);
  EXPECT_TRUE(rig.out->estop_latched);
}

TEST(Decision, SpeedTargetInManualIsRefusedLikeTheRequest) {
  Rig rig(hb_config());
  rig.in.pendant.mode_switch = Mode::Manual;
  run_seeing(rig, 10);
  rig.heartbeat_echoing(rig.state_seq, speed_decision(20.0, 1));
  rig.run(2);
  EXPECT_EQ(rig.out->monitor_speed_cmd_pct, 100.0);
  rig.send(speed_msg(20.0, 1));
  rig.run(2);
  ASSERT_EQ(rig.out->acks.size(), 1u);
  EXPECT_EQ(rig.out->acks[0].code, AckCode::RejectedManualMode);
}

}  // namespace
}  // namespace vigil::firmware::test
