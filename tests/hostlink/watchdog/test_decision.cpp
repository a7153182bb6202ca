// Decision: eq. 5, heading-closer logic, hysteresis, speed law, e-stop, fail safe.
#include <gtest/gtest.h>

#include <vector>

#include "test_oracles.hpp"
#include "vigil/watchdog/decision.hpp"
#include "vigil/watchdog/horizon.hpp"
#include "vigil/watchdog/swept_check.hpp"

namespace vigil::watchdog {
namespace {

TEST(ConstraintFc, MatchesHandComputedValues) {
  // Probe vs rotary table, d_low 20 mm, d_high 50 mm (paper).
  EXPECT_EQ(constraint_fc(0.010, 0.020, 0.050, 1.0), 0.0);
  EXPECT_EQ(constraint_fc(0.0199, 0.020, 0.050, 1.0), 0.0);
  EXPECT_NEAR(constraint_fc(0.020, 0.020, 0.050, 1.0), 0.0, 1e-12);
  EXPECT_NEAR(constraint_fc(0.0275, 0.020, 0.050, 1.0), 0.3826834323650898, 1e-12);  // sin(pi/8)
  EXPECT_NEAR(constraint_fc(0.035, 0.020, 0.050, 1.0), 0.7071067811865476, 1e-12);   // sin(pi/4)
  EXPECT_NEAR(constraint_fc(0.035, 0.020, 0.050, 2.0), 0.5, 1e-12);
  EXPECT_NEAR(constraint_fc(0.035, 0.020, 0.050, 0.5), 0.8408964152537145, 1e-12);
  EXPECT_EQ(constraint_fc(0.050, 0.020, 0.050, 1.0), 1.0);
  EXPECT_EQ(constraint_fc(0.2, 0.020, 0.050, 3.0), 1.0);
  EXPECT_EQ(constraint_fc(std::nan(""), 0.020, 0.050, 1.0), 0.0);  // never NaN, fail safe
  EXPECT_EQ(beep_level_for(0.035, 0.020, 0.050, 1.0), 3);          // ceil(10 * 0.29289)
  EXPECT_EQ(beep_level_for(0.060, 0.020, 0.050, 1.0), 0);
  EXPECT_EQ(beep_level_for(0.019, 0.020, 0.050, 1.0), 10);
}

TEST(StoppingModel, StoppableSpeedInvertsTheStoppingDistance) {
  for (Scalar D : {0.01, 0.1, 0.5, 2.0}) {
    for (Scalar t : {0.0, 0.05, 0.2}) {
      const Scalar v = stoppable_speed(D, t, 3.0);
      EXPECT_NEAR(stopping_distance(v, t, 3.0), D, 1e-9);
    }
  }
  EXPECT_EQ(stoppable_speed(-0.1, 0.1, 3.0), 0.0);
  EXPECT_EQ(stoppable_speed(0.1, 0.1, 0.0), 0.0);
}

TEST(Horizon, SumsLatencyPeriodCycleBrakingAndMargin) {
  HorizonConfig c;
  c.margin_s = 0.02;
  c.warn_lookahead_s = 0.5;
  c.retry_periods = 0;
  LinkTiming l;
  l.rtt_last_ns = 40'000'000;
  l.rtt_tail_ns = 60'000'000;
  l.state_interval_ns = 32'000'000;
  l.state_age_ns = 1'000'000;
  const Horizon h = compute_horizon(c, l, 0.25);
  EXPECT_NEAR(h.reaction_s, 0.060 + 0.001 + 0.032 + 0.016 + 0.02, 1e-12);
  EXPECT_NEAR(h.stop_s, h.reaction_s + 0.25, 1e-12);
  EXPECT_NEAR(h.warn_s, h.stop_s + 0.5, 1e-12);
  l.rtt_last_ns = -1;  // not measured yet: the default
  EXPECT_NEAR(compute_horizon(c, l, 0.0).reaction_s, 0.050 + 0.001 + 0.032 + 0.016 + 0.02, 1e-12);
  EXPECT_TRUE(std::isfinite(compute_horizon(c, l, std::nan("")).stop_s));
  c.retry_periods = 1;  // one more period: a lost e-stop request is re-sent with the next sample
  EXPECT_NEAR(compute_horizon(c, l, 0.0).reaction_s, 0.050 + 0.001 + 0.064 + 0.016 + 0.02, 1e-12);
}

// assess_sweep: the first of the decision's three steps, on hand-made swept results.
SweptResult two_pairs(Scalar now0, Scalar min0, Scalar now1, Scalar min1) {
  SweptResult s;
  s.pair_count = 2;
  s.pairs[0].now_m = now0;
  s.pairs[0].min_sample_m = min0;
  s.pairs[1].now_m = now1;
  s.pairs[1].min_sample_m = min1;
  return s;
}

TEST(AssessSweep, ClosingPairsGiveTheRawBeepAwayPairsNothing) {
  testing::WallOracle o;  // d_low 20 mm, d_high 50 mm on both pairs
  const DecisionConfig cfg;
  const MotionContext ctx;
  const SweepAssessment a = assess_sweep(two_pairs(0.045, 0.030, 0.040, 0.040), o, ctx, cfg);
  EXPECT_FALSE(a.estop);
  EXPECT_TRUE(a.detail.heading_closer);
  EXPECT_EQ(a.detail.raw_beep, beep_level_for(0.030, 0.020, 0.050, cfg.gamma_c));
  EXPECT_EQ(a.detail.worst_pair, 0);
  EXPECT_EQ(a.detail.predicted_clearance_m, 0.030);
  EXPECT_EQ(a.detail.cause, Cause::None);
  // Closing by less than closer_epsilon_m is noise: silent.
  const SweepAssessment n = assess_sweep(two_pairs(0.045, 0.0445, 0.04, 0.04), o, ctx, cfg);
  EXPECT_FALSE(n.detail.heading_closer);
  EXPECT_EQ(n.detail.raw_beep, 0);
  EXPECT_EQ(n.detail.worst_pair, -1);
}

TEST(AssessSweep, StopsWhenTheViolationAheadIsWithinTheStoppingDistance) {
  testing::WallOracle o;
  SweptResult s = two_pairs(0.04, 0.04, 0.045, 0.01);
  s.pairs[1].sigma_violation = 0.05;
  s.first_violation_pair = 1;
  s.first_violation_sigma = 0.05;
  MotionContext ctx;
  ctx.sigma_origin = 0.01;
  ctx.stop_distance = 0.03;
  ctx.margin = 0.005;  // violation 40 mm ahead, 35 mm needed: no stop yet
  SweepAssessment a = assess_sweep(s, o, ctx, DecisionConfig{});
  EXPECT_FALSE(a.estop);
  EXPECT_TRUE(a.detail.violation_ahead);
  EXPECT_DOUBLE_EQ(a.detail.distance_to_violation, 0.04);
  EXPECT_EQ(a.detail.cause, Cause::PredictedViolation);
  EXPECT_EQ(a.detail.cause_pair, 1);
  EXPECT_EQ(a.detail.raw_beep, 10);  // a violation counts as below d_low
  ctx.stop_distance = 0.036;
  EXPECT_TRUE(assess_sweep(s, o, ctx, DecisionConfig{}).estop);
  // An earlier unproven segment is the point to stop before, under its own cause.
  s.pairs[0].sigma_unproven = 0.03;
  s.first_unproven_pair = 0;
  s.first_unproven_sigma = 0.03;
  a = assess_sweep(s, o, ctx, DecisionConfig{});
  EXPECT_EQ(a.detail.cause, Cause::Unproven);
  EXPECT_EQ(a.detail.cause_pair, 0);
  EXPECT_DOUBLE_EQ(a.detail.distance_to_violation, 0.02);
}

TEST(AssessSweep, AClosingPairInsideDLowStopsAndIsTheCause) {
  testing::WallOracle o;
  SweptResult s = two_pairs(0.015, 0.012, 0.045, 0.03);
  s.pairs[0].sigma_violation = 0.9;  // far ahead: the distance would not stop
  s.first_violation_pair = 0;
  s.first_violation_sigma = 0.9;
  s.pairs[1].sigma_unproven = 0.5;  // earlier, on the other pair
  s.first_unproven_pair = 1;
  s.first_unproven_sigma = 0.5;
  const SweepAssessment a = assess_sweep(s, o, MotionContext{}, DecisionConfig{});
  EXPECT_TRUE(a.estop);
  EXPECT_EQ(a.detail.cause, Cause::PredictedViolation);
  EXPECT_EQ(a.detail.cause_pair, 0);
}

TEST(AssessSweep, AFailedQueryIsAStopAtLevelTen) {
  testing::WallOracle o;
  SweptResult s = two_pairs(0.045, 0.030, 0.04, 0.04);
  s.ok = false;
  const SweepAssessment a = assess_sweep(s, o, MotionContext{}, DecisionConfig{});
  EXPECT_TRUE(a.estop);
  EXPECT_EQ(a.detail.raw_beep, 10);
  EXPECT_EQ(a.detail.cause, Cause::QueryFailed);
  EXPECT_EQ(a.detail.cause_pair, -1);
  EXPECT_FALSE(a.detail.heading_closer);  // no pair is looked at
}

// The beep step: the level rises at once, is held beep_hold_ns, then falls only as far as the
// clearance clears the leave band.
TEST(Decider, BeepLevelFallsOnlyAfterTheHoldTimeAndByTheLeaveBand) {
  testing::WallOracle o;
  Decider dec;
  const DecisionConfig& cfg = dec.config();
  MotionContext ctx;
  ctx.now_ns = 1'000'000'000;
  const std::uint8_t high = beep_level_for(0.025, 0.02, 0.05, cfg.gamma_c);
  EXPECT_EQ(dec.decide(two_pairs(0.04, 0.025, 0.04, 0.04), o, ctx).beep_level, high);
  // Farther, but within the hold time: held.
  ctx.now_ns += cfg.beep_hold_ns - 1;
  EXPECT_EQ(dec.decide(two_pairs(0.045, 0.035, 0.04, 0.04), o, ctx).beep_level, high);
  // After the hold time: the level of the clearance less the leave band.
  ctx.now_ns += 1;
  const std::uint8_t low = dec.decide(two_pairs(0.045, 0.035, 0.04, 0.04), o, ctx).beep_level;
  EXPECT_EQ(low, std::max(beep_level_for(0.035, 0.02, 0.05, cfg.gamma_c),
                          beep_level_for(0.035 - cfg.beep_leave_band_m, 0.02, 0.05, cfg.gamma_c)));
  EXPECT_LT(low, high);
  EXPECT_EQ(dec.warnings(), 1u);
}

std::vector<PathPoint> line_x(Scalar xa, Scalar xb, int n) {
  std::vector<PathPoint> p(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const Scalar t = static_cast<Scalar>(i) / (n - 1);
    p[static_cast<std::size_t>(i)].q_rad[0] = xa + t * (xb - xa);
    p[static_cast<std::size_t>(i)].sigma = t * std::abs(xb - xa);  // metres of travel
  }
  return p;
}

struct Rig {
  testing::WallOracle oracle;
  SweptChecker checker{oracle};
  Decider decider;
  SweptResult swept;
  bool latched = false;
  Decision run(Scalar xa, Scalar xb, std::int64_t t_ns, OperatingMode mode = OperatingMode::Manual,
               Scalar speed = 0.1, DecisionDetail* det = nullptr) {
    checker.check(line_x(xa, xb, 6), swept);
    MotionContext ctx;
    ctx.estop_latched = latched;
    ctx.mode = mode;
    ctx.now_ns = t_ns;
    ctx.speed = speed;
    ctx.reaction_s = 0.1;
    ctx.estop_decel = 2.0;
    ctx.stop_distance = stopping_distance(speed, 0.1, 2.0);
    ctx.margin = 0.002;
    ctx.slow_decel = 0.2;
    ctx.speed_per_pct = speed / 100.0;
    return decider.decide(swept, oracle, ctx, det);
  }
};

// Wall face at x = 0.5, ball radius 10 mm: clearance = 0.49 - x.
TEST(Decider, ApproachWarnsRetreatIsSilent) {
  Rig rig;
  const Decision toward = rig.run(0.44, 0.455, 1'000'000'000);  // 50 -> 35 mm
  EXPECT_GT(toward.beep_level, 0);
  EXPECT_FALSE(toward.estop);
  Rig away;
  const Decision back = away.run(0.455, 0.44, 1'000'000'000);  // 35 -> 50 mm
  EXPECT_EQ(back.beep_level, 0);
  EXPECT_FALSE(back.estop);
  EXPECT_FALSE(back.set_monitor_speed);
  // Parallel to the wall (x constant): silent too.
  Rig side;
  side.checker.check(line_x(0.455, 0.455, 6), side.swept);
  MotionContext ctx;
  ctx.now_ns = 1;
  EXPECT_EQ(side.decider.decide(side.swept, side.oracle, ctx).beep_level, 0);
}

TEST(Decider, BeepRisesAsPredictedClearanceFalls) {
  Rig rig;
  std::uint8_t last = 0;
  std::int64_t t = 1'000'000'000;
  for (Scalar x = 0.43; x < 0.466; x += 0.004, t += 32'000'000) {
    const Decision d = rig.run(x, x + 0.004, t);
    EXPECT_GE(d.beep_level, last);
    last = d.beep_level;
  }
  EXPECT_GE(last, 6);
  EXPECT_EQ(rig.decider.warnings(), 1u);
}

TEST(Decider, HysteresisHoldsTheLevelThenReleases) {
  Rig rig;
  std::int64_t t = 1'000'000'000;
  const Decision a = rig.run(0.45, 0.46, t);  // 40 -> 30 mm: warning
  ASSERT_GT(a.beep_level, 0);
  // Alternating approach / retreat jitter every 32 ms: the level must not chatter.
  int changes = 0;
  std::uint8_t prev = a.beep_level;
  for (int k = 0; k < 10; ++k) {
    t += 32'000'000;
    const Decision d = k % 2 ? rig.run(0.45, 0.46, t) : rig.run(0.46, 0.45, t);
    if (d.beep_level != prev) ++changes;
    prev = d.beep_level;
  }
  EXPECT_EQ(changes, 0);
  EXPECT_EQ(rig.decider.warnings(), 1u);
  // Moving away for longer than the hold time: silent.
  for (int k = 0; k < 20; ++k) {
    t += 32'000'000;
    prev = rig.run(0.46, 0.44, t).beep_level;
  }
  EXPECT_EQ(prev, 0);
}

TEST(Decider, EstopOnlyWhenDLowIsReachedWithinTheStoppingDistance) {
  Rig rig;
  // Clearance 60 mm -> through the wall; at 0.1 m/s stop distance 0.0125 m + margin.
  Decision d = rig.run(0.43, 0.52, 1'000'000'000, OperatingMode::Manual, 0.1);
  EXPECT_FALSE(d.estop);  // violation 40 mm ahead, can still stop
  EXPECT_EQ(d.beep_level, 10);
  d = rig.run(0.458, 0.52, 1'032'000'000, OperatingMode::Manual, 0.1);  // 12 mm before d_low
  EXPECT_TRUE(d.estop);
  EXPECT_FALSE(d.set_monitor_speed);  // MANUAL: never a speed change
  EXPECT_EQ(rig.decider.estops(), 1u);
}

TEST(Decider, ClosingInsideDLowStopsAtOnceWhateverTheDistance) {
  Rig rig;
  // 15 mm from the wall (inside d_low 20 mm), creeping 3 mm closer at 1 mm/s: the violation
  // is far beyond the tiny stopping distance, but d_low is "never enter": stop now.
  Decision d = rig.run(0.475, 0.478, 1'000'000'000, OperatingMode::Auto, 0.001);
  EXPECT_TRUE(d.estop);
  // Inside d_low but moving away: no stop, no warning.
  Rig away;
  d = away.run(0.475, 0.46, 1'000'000'000, OperatingMode::Auto, 0.001);
  EXPECT_FALSE(d.estop);
  EXPECT_EQ(d.beep_level, 0);
}

TEST(Decider, FailedQueryStops) {
  Rig rig;
  rig.oracle.fail = true;
  const Decision d = rig.run(0.0, 0.01, 1'000'000'000);
  EXPECT_TRUE(d.estop);
  EXPECT_EQ(d.message_code, rig.decider.config().message_query_failed);
  EXPECT_EQ(rig.decider.query_failures(), 1u);
}

TEST(Decider, AutoSlowsSoThatTheRobotCanStopBeforeDLow) {
  Rig rig;
  DecisionDetail det;
  // Violation 150 mm ahead at 0.3 m/s: e-stop not needed yet (52 mm), but at 0.2 m/s^2
  // of monitor-speed braking and 0.1 s reaction only 0.224 m/s can still stop in time.
  const Decision d = rig.run(0.32, 0.6, 1'000'000'000, OperatingMode::Auto, 0.3, &det);
  ASSERT_TRUE(det.violation_ahead);
  EXPECT_FALSE(d.estop);
  ASSERT_TRUE(d.set_monitor_speed);
  const Scalar v = stoppable_speed(det.distance_to_violation - 0.002, 0.1, 0.2);
  EXPECT_NEAR(d.monitor_speed_pct, 100.0 * v / 0.3, 1e-6);
  EXPECT_LT(d.monitor_speed_pct, 80.0);
  EXPECT_LE(stopping_distance(0.3 * d.monitor_speed_pct / 100.0, 0.1, 0.2) + 0.002,
            det.distance_to_violation + 1e-9);
  // Moving away afterwards: the reduction is released after the hold time, never tightened.
  std::int64_t t = 1'000'000'000;
  Scalar pct = d.monitor_speed_pct;
  bool released = false;
  for (int k = 0; k < 200 && !released; ++k) {
    t += 32'000'000;
    const Decision r = rig.run(0.40, 0.30, t, OperatingMode::Auto, 0.3);
    if (r.set_monitor_speed) {
      EXPECT_GE(r.monitor_speed_pct, pct);
      pct = r.monitor_speed_pct;
      released = pct >= 100.0;
    }
  }
  EXPECT_TRUE(released);
}

TEST(Decider, EachStopNamesItsCauseAndPair) {
  Rig rig;
  DecisionDetail det;
  // Through the wall, close: a predicted violation of pair 0 (ball-wall).
  Decision d = rig.run(0.458, 0.52, 1'000'000'000, OperatingMode::Manual, 0.1, &det);
  EXPECT_TRUE(d.estop);
  EXPECT_EQ(det.cause, Cause::PredictedViolation);
  EXPECT_EQ(det.cause_pair, 0);
  // Far from everything: no cause.
  Rig far;
  far.run(0.1, 0.2, 1'000'000'000, OperatingMode::Manual, 0.1, &det);
  EXPECT_EQ(det.cause, Cause::None);
  EXPECT_EQ(det.cause_pair, -1);
  // A failed query.
  Rig failed;
  failed.oracle.fail = true;
  failed.run(0.0, 0.01, 1'000'000'000, OperatingMode::Manual, 0.1, &det);
  EXPECT_EQ(det.cause, Cause::QueryFailed);
}

TEST(Decider, UnprovenSegmentStopsFailSafeUnderItsOwnCause) {
  Rig rig;
  SweptConfig c;
  c.max_queries = 2;  // not enough to prove the path clear of the wall
  SweptChecker tight(rig.oracle, c);
  // Sliding along the wall 30 mm from it (x fixed, y moves 0.2 m): the clearance never
  // changes, but the bound of the long segment cannot prove it within two queries.
  std::vector<PathPoint> along(2);
  along[0].q_rad[0] = along[1].q_rad[0] = 0.46;
  along[1].q_rad[1] = 0.2;
  along[1].sigma = 0.2;
  tight.check(along, rig.swept);
  ASSERT_TRUE(rig.swept.budget_exhausted);
  ASSERT_EQ(rig.swept.first_violation_pair, -1);
  MotionContext ctx;
  ctx.now_ns = 1'000'000'000;
  ctx.stop_distance = 0.05;  // the unproven segment starts at the robot: within reach
  DecisionDetail det;
  const Decision d = rig.decider.decide(rig.swept, rig.oracle, ctx, &det);
  EXPECT_TRUE(d.estop) << "an unproven segment counts as a collision";
  EXPECT_EQ(det.cause, Cause::Unproven);
  EXPECT_EQ(det.cause_pair, 0);
  EXPECT_STREQ(to_string(det.cause), "unproven_within_budget");
}

TEST(Decider, NothingIsRequestedWhileTheEstopIsLatched) {
  Rig rig;
  const Decision slow = rig.run(0.32, 0.6, 1'000'000'000, OperatingMode::Auto, 0.3);
  ASSERT_TRUE(slow.set_monitor_speed);
  ASSERT_TRUE(slow.slowing);
  // Latched: the robot stands, the path is clear; for seconds no speed request goes out.
  rig.latched = true;
  std::int64_t t = 1'000'000'000;
  for (int k = 0; k < 100; ++k) {
    t += 32'000'000;
    const Decision d = rig.run(0.32, 0.32, t, OperatingMode::Auto, 0.0);
    EXPECT_FALSE(d.set_monitor_speed) << k;
  }
  // Reset: the slow-down is released as usual (hold, then the ramp) up to 100 %.
  rig.latched = false;
  bool released = false;
  for (int k = 0; k < 200 && !released; ++k) {
    t += 32'000'000;
    const Decision d = rig.run(0.32, 0.32, t, OperatingMode::Auto, 0.0);
    released = d.set_monitor_speed && d.monitor_speed_pct >= 100.0 && !d.slowing;
  }
  EXPECT_TRUE(released);
}

TEST(Decider, AutoFarFromObstaclesNeverTouchesTheSpeed) {
  Rig rig;
  std::int64_t t = 1'000'000'000;
  for (int k = 0; k < 50; ++k, t += 32'000'000) {
    const Decision d = rig.run(0.1, 0.3, t, OperatingMode::Auto, 1.0);
    EXPECT_FALSE(d.set_monitor_speed);
    EXPECT_EQ(d.beep_level, 0);
  }
  EXPECT_EQ(rig.decider.speed_requests(), 0u);
}

}  // namespace
}  // namespace vigil::watchdog
