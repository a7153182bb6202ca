// Adaptive horizon: the link-health estimator (bursts of lost states, heartbeats and acks, the
// windowed RTT tail, hold and decay) and the horizon rule with its cap, in virtual time.
#include <gtest/gtest.h>

#include <cstdint>

#include "vigil/watchdog/horizon.hpp"
#include "vigil/watchdog/link_health.hpp"

namespace vigil::watchdog {
namespace {

constexpr std::int64_t kP = 32'000'000;  // state period
constexpr std::int64_t kS = 1'000'000'000;

/// A link that feeds states at the nominal period with the echo advancing every state.
struct Feed {
  LinkHealth h;
  LinkSample s;
  std::int64_t now = 0;
  Feed() { s.echo_heartbeat_seq = 0; }
  /// One state period later; `echo_step`: how far the echoed heartbeat advances (0: stalls),
  /// `lost`: states lost just before this one.
  void step(std::uint32_t echo_step = 1, std::uint64_t lost = 0) {
    now += kP * static_cast<std::int64_t>(1 + lost);
    s.seq += static_cast<std::uint32_t>(1 + lost);
    s.states_lost += lost;
    s.echo_heartbeat_seq += echo_step + static_cast<std::uint32_t>(lost);
    h.on_sample(s, now);
  }
  LinkHealthEstimate at(std::int64_t t) const { return h.estimate(t); }
};

TEST(LinkHealth, CleanLinkHasNoBurst) {
  Feed f;
  f.s.echo_heartbeat_seq = 1;
  for (int i = 0; i < 1000; ++i) f.step();
  const LinkHealthEstimate e = f.at(f.now);
  EXPECT_EQ(e.burst, 0);
  EXPECT_EQ(e.rx_burst, 0);
  EXPECT_EQ(e.tx_burst, 0);
  EXPECT_EQ(e.ack_burst, 0);
  EXPECT_EQ(e.rtt_tail_ns, -1);  // none measured
  EXPECT_EQ(f.h.max_burst(), 0);
}

TEST(LinkHealth, PhaseSlipOfOnePeriodIsAtMostOnePacket) {
  // Two heartbeats in one controller cycle, then none: the echo stalls one state and jumps two.
  Feed f;
  f.s.echo_heartbeat_seq = 1;
  for (int i = 0; i < 200; ++i) {
    f.step(i % 7 == 3 ? 0 : (i % 7 == 4 ? 2 : 1));
    EXPECT_LE(f.at(f.now).tx_burst, 1) << i;
  }
  EXPECT_LE(f.at(f.now).burst, 1);  // the horizon's retry_periods floor (1) already covers it
}

TEST(LinkHealth, SixLostStatesInARowAreABurstOfSix) {
  Feed f;
  f.s.echo_heartbeat_seq = 1;
  for (int i = 0; i < 10; ++i) f.step();
  f.step(1, 6);
  const LinkHealthEstimate e = f.at(f.now);
  EXPECT_EQ(e.rx_burst, 6);
  EXPECT_EQ(e.burst, 6);
  EXPECT_EQ(f.h.max_burst(), 6);
}

TEST(LinkHealth, SixLostHeartbeatsStallTheEchoSixPeriods) {
  Feed f;
  f.s.echo_heartbeat_seq = 1;
  for (int i = 0; i < 10; ++i) f.step();
  // Heartbeats lost: the states keep coming, echoing the same heartbeat; the stall in progress
  // counts while it lasts (the horizon widens during the burst, not only after it).
  for (int i = 1; i <= 6; ++i) {
    f.step(0);
    EXPECT_EQ(f.at(f.now).tx_burst, i);
  }
  f.step(7);  // the next heartbeat arrives: the echo catches up
  EXPECT_EQ(f.at(f.now).tx_burst, 6);
  EXPECT_EQ(f.at(f.now).rx_burst, 0);
}

TEST(LinkHealth, MissedAcksInARow) {
  Feed f;
  f.s.echo_heartbeat_seq = 1;
  f.step();
  f.s.ack_miss_run = 6;
  f.step();
  f.s.ack_miss_run = 0;
  f.step();
  EXPECT_EQ(f.at(f.now).ack_burst, 6);  // held: the run ended, the window keeps it
  EXPECT_EQ(f.at(f.now).burst, 6);
}

TEST(LinkHealth, HeldForTheWindowThenDecaysOnePacketPerDecayPeriod) {
  LinkHealth h(LinkHealthConfig{10 * kS, kS});
  LinkSample s;
  s.echo_heartbeat_seq = 0;  // no echo: only the state gaps count
  s.seq = 8;
  h.on_sample(s, kS / 4);
  s.states_lost = 6;
  s.seq = 15;
  h.on_sample(s, kS / 2);  // bucket [0, 1 s): held in full until 11 s
  EXPECT_EQ(h.estimate(kS).burst, 6);
  EXPECT_EQ(h.estimate(11 * kS).burst, 6);
  EXPECT_EQ(h.estimate(11 * kS + kS / 2).burst, 5);
  EXPECT_EQ(h.estimate(12 * kS).burst, 5);
  EXPECT_EQ(h.estimate(12 * kS + 1).burst, 4);
  EXPECT_EQ(h.estimate(16 * kS + 1).burst, 0);
  EXPECT_EQ(h.max_burst(), 6);  // the run's maximum stays
}

TEST(LinkHealth, ASmallerLaterBurstOutlivesTheDecayOfABiggerOne) {
  LinkHealth h(LinkHealthConfig{10 * kS, kS});
  LinkSample s;
  h.on_sample(s, 0);
  s.states_lost = 8;
  h.on_sample(s, kS / 2);  // 8 in bucket 0: full until 11 s, 0 after 19 s
  s.states_lost = 11;
  h.on_sample(s, 9 * kS + kS / 2);                   // 3 in bucket 9: full until 20 s
  EXPECT_EQ(h.estimate(14 * kS + kS / 2).burst, 4);  // 8 - 4
  EXPECT_EQ(h.estimate(18 * kS + kS / 2).burst, 3);  // the later burst, in full
  EXPECT_EQ(h.estimate(20 * kS).burst, 3);
  EXPECT_EQ(h.estimate(20 * kS + kS / 2).burst, 2);
}

TEST(LinkHealth, CounterRestartAndControllerTimeGoingBackAreNoBurst) {
  Feed f;
  f.s.echo_heartbeat_seq = 1;
  f.s.states_lost = 100;  // the first sample: no gap, whatever the counter says
  for (int i = 0; i < 5; ++i) f.step();
  EXPECT_EQ(f.at(f.now).rx_burst, 0);
  f.s.states_lost = 0;  // counters restarted (a new binding): no gap
  f.h.on_sample(f.s, f.now + kP);
  EXPECT_EQ(f.at(f.now + kP).rx_burst, 0);
  f.s.seq = 1;  // a restarted controller: its sequence starts again
  f.h.on_sample(f.s, f.now + 2 * kP);
  EXPECT_EQ(f.at(f.now + 2 * kP).tx_burst, 0);
}

TEST(LinkHealth, AFrozenControllerLostNoHeartbeat) {
  // SIGSTOP for 2 s: no state published, so none lost; the next one echoes a newer heartbeat.
  Feed f;
  f.s.echo_heartbeat_seq = 1;
  for (int i = 0; i < 10; ++i) f.step();
  f.now += 2 * kS;
  f.step(62);
  EXPECT_EQ(f.at(f.now).burst, 0);
}

TEST(LinkHealth, RttTailIsTheP99OfTheNewestRoundTripsAndForgetsOldOnes) {
  LinkHealth h;
  LinkSample s;
  for (std::uint64_t i = 1; i <= 100; ++i) {
    s.rtt_count = i;
    s.rtt_last_ns = static_cast<std::int64_t>(i) * 1'000'000;
    h.on_sample(s, static_cast<std::int64_t>(i) * kP);
  }
  EXPECT_EQ(h.estimate(100 * kP).rtt_tail_ns, 99'000'000);  // rank ceil(0.99 x 100)
  h.on_sample(s, 101 * kP);  // the same count again: no new round trip
  EXPECT_EQ(h.estimate(101 * kP).rtt_tail_ns, 99'000'000);
  for (std::uint64_t i = 101; i <= 100 + kRttTailSamples; ++i) {
    s.rtt_count = i;
    s.rtt_last_ns = 2'000'000;
    h.on_sample(s, static_cast<std::int64_t>(i) * kP);
  }
  EXPECT_EQ(h.estimate(400 * kP).rtt_tail_ns, 2'000'000);  // the slow ones left the window
}

HorizonConfig horizon_config(Scalar margin_s, int retry_periods) {
  HorizonConfig c;
  c.margin_s = margin_s;
  c.retry_periods = retry_periods;
  c.max_retry_periods = 10;
  return c;
}

LinkTiming timing(std::int64_t rtt_last_ns, std::int64_t rtt_tail_ns) {
  LinkTiming l;
  l.rtt_last_ns = rtt_last_ns;
  l.rtt_tail_ns = rtt_tail_ns;
  l.state_interval_ns = kP;
  return l;
}

TEST(AdaptiveHorizon, EachPacketOfTheBurstAddsOnePeriodUpToTheCap) {
  HorizonConfig c = horizon_config(0.02, 1);
  LinkTiming l = timing(1'000'000, 2'000'000);
  const Horizon h0 = compute_horizon(c, l, 0.0);
  EXPECT_EQ(h0.retry_periods, 1);  // the floor
  EXPECT_FALSE(h0.capped);
  EXPECT_NEAR(h0.reaction_s, 0.002 + 0.064 + 0.016 + 0.02, 1e-12);
  l.burst_packets = 1;
  EXPECT_NEAR(compute_horizon(c, l, 0.0).reaction_s, h0.reaction_s, 1e-12);
  l.burst_packets = 6;  // six lost in a row: act six periods earlier than with no retry at all
  const Horizon h6 = compute_horizon(c, l, 0.0);
  EXPECT_EQ(h6.retry_periods, 6);
  EXPECT_NEAR(h6.reaction_s - h0.reaction_s, 5 * 0.032, 1e-12);
  EXPECT_FALSE(h6.capped);
  l.burst_packets = 10;
  EXPECT_FALSE(compute_horizon(c, l, 0.0).capped);
  l.burst_packets = 11;  // beyond the cap: bounded, and flagged for the fail-safe
  const Horizon hc = compute_horizon(c, l, 0.0);
  EXPECT_TRUE(hc.capped);
  EXPECT_EQ(hc.retry_periods, 10);
  EXPECT_NEAR(hc.reaction_s - h0.reaction_s, 9 * 0.032, 1e-12);
  l.burst_packets = 1'000'000;
  EXPECT_EQ(compute_horizon(c, l, 0.0).retry_periods, 10);
  c.max_retry_periods = 1'000;  // the configured cap itself is bounded by kMaxRetryPeriods
  EXPECT_EQ(compute_horizon(c, l, 0.0).retry_periods, kMaxRetryPeriods);
}

TEST(AdaptiveHorizon, TheWindowedRttTailCountsNotTheWholeRun) {
  const HorizonConfig c = horizon_config(0.0, 0);
  LinkTiming l = timing(10'000'000, 80'000'000);
  EXPECT_NEAR(compute_horizon(c, l, 0.0).reaction_s, 0.080 + 0.032 + 0.016, 1e-12);
  l.rtt_tail_ns = 0;  // the tail decayed: the newest round trip alone
  EXPECT_NEAR(compute_horizon(c, l, 0.0).reaction_s, 0.010 + 0.032 + 0.016, 1e-12);
}

}  // namespace
}  // namespace vigil::watchdog
