// Both link endpoints in one process over real Cyclone DDS (loopback config): heartbeats and
// states flow, the round trip excludes the controller's cycle wait, duplicates / reordered /
// stale messages are dropped by sequence number, a restarted watchdog is renumbered, requests
// are acknowledged with the PC's sequence, and poll()/publish() allocate nothing.
// Domains 210..216, 116..117, 128 and 129 (one per test: ctest may run them in parallel).
#include <gtest/gtest.h>
#include <pthread.h>
#include <sched.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <ctime>
#include <list>
#include <thread>
#include <vector>

#include "vigil/core/clock.hpp"
#include "vigil/harness/alloc_counter.hpp"
#include "vigil/impairment/impairment.hpp"
#include "vigil/link/watchdog_link.hpp"
#include "vigil/sim/dds_host_link.hpp"
#include "vigil/wire/codec.hpp"

using namespace vigil;

namespace {

struct Endpoints {
  std::unique_ptr<sim::DdsHostLink> controller;
  std::unique_ptr<link::WatchdogLink> watchdog;
};

class LinkEndpoints : public ::testing::Test {
 protected:
  void SetUp() override { unsetenv("CYCLONEDDS_URI"); }

  static std::unique_ptr<sim::DdsHostLink> make_controller(
      std::uint32_t domain, const std::vector<std::string>& flags = {}) {
    sim::DdsHostLinkConfig cfg;
    cfg.link.domain_id = domain;
    // Both endpoints live in this one process, and Cyclone 0.10's access-control plugin keeps
    // one set of local permissions per domain (the first participant's): a secure pair cannot
    // share a process (docs/security.md). These tests are about the link, not security, which
    // tests/integration/test_security.cpp covers with two processes.
    cfg.link.security.insecure = true;
    parse(flags, cfg.link, cfg.plan);
    auto c = sim::DdsHostLink::create(cfg, monotonic_ns());
    EXPECT_TRUE(c.ok()) << (c.ok() ? "" : c.error().message);
    return c.ok() ? std::move(c).value() : nullptr;
  }
  static std::unique_ptr<link::WatchdogLink> make_watchdog(
      std::uint32_t domain, const std::vector<std::string>& flags = {}) {
    link::WatchdogLinkConfig cfg;
    cfg.link.domain_id = domain;
    cfg.link.security.insecure = true;  // as make_controller says
    // The impairment as vigil-watchdog-impaired installs it: models that outlive the link.
    static std::list<WatchdogFaults> kept;
    WatchdogFaults& f = kept.emplace_back();
    parse(flags, cfg.link, f.plan);
    cfg.faults = wire::link_faults(f.plan, f.models);
    auto w = link::WatchdogLink::create(cfg, monotonic_ns());
    EXPECT_TRUE(w.ok()) << (w.ok() ? "" : w.error().message);
    return w.ok() ? std::move(w).value() : nullptr;
  }
  /// A watchdog endpoint's impairment (plan and models: they must outlive its link).
  struct WatchdogFaults {
    wire::ImpairmentPlan plan{};
    std::array<wire::ImpairmentModel, 2> models{};
  };
  /// The link's options and the --link-* impairment, as the executables parse them.
  static void parse(const std::vector<std::string>& flags, wire::LinkOptions& o,
                    wire::ImpairmentPlan& plan) {
    for (std::size_t i = 0; i < flags.size();) {
      auto link = wire::parse_link_option(flags, i, o);
      ASSERT_TRUE(link.ok()) << link.error().message;
      std::size_t n = *link;
      if (n == 0) {
        auto imp = wire::parse_impairment_option(flags, i, plan);
        ASSERT_TRUE(imp.ok()) << imp.error().message;
        n = *imp;
      }
      ASSERT_GT(n, 0u) << flags[i];
      i += n;
    }
  }

  /// Runs both sides for `seconds` of real time: the controller every 16 ms (poll, step echo,
  /// publish), the watchdog every 1 ms. Collects what each side got.
  struct Run {
    std::vector<firmware::HostMessage> inbox;
    std::vector<wire::RobotState> states;
    std::vector<wire::Ack> acks;
    std::uint64_t cycles = 0;
  };
  static void drive(sim::DdsHostLink& c, link::WatchdogLink* w, double seconds, Run& r,
                    const std::vector<firmware::Ack>* acks_to_send = nullptr) {
    const std::int64_t t0 = monotonic_ns();
    std::int64_t next_cycle = t0;
    const auto end = t0 + static_cast<std::int64_t>(seconds * 1e9);
    firmware::StepOutput out;
    while (monotonic_ns() < end) {
      const std::int64_t now = monotonic_ns();
      if (now >= next_cycle) {
        FixedVector<firmware::HostMessage, kMaxHostMessagesPerCycle> in;
        c.poll(now, in);
        out.acks.clear();
        for (const auto& m : in) {
          r.inbox.push_back(m);
          if (m.kind != firmware::HostMessageKind::Heartbeat) {
            (void)out.acks.push_back(firmware::Ack{m.kind, m.seq, firmware::AckCode::Accepted});
          }
        }
        if (acks_to_send && r.cycles == 5) {
          for (const auto& a : *acks_to_send) (void)out.acks.push_back(a);
        }
        out.cycle = r.cycles++;
        out.controller_time_ns = now;
        c.publish(now, out);
        next_cycle += 16'000'000;
      }
      if (w) {
        wire::RobotState s;
        while (w->next_state(now, s)) r.states.push_back(s);
        wire::Ack a;
        while (w->next_ack(now, a)) r.acks.push_back(a);
        w->service(now);
      }
      std::this_thread::sleep_for(std::chrono::microseconds(500));
    }
  }
  /// Both endpoints on `domain`, discovered each other, then driven for `seconds`.
  static bool run_pair(std::uint32_t domain, Endpoints& e, double seconds, Run& r) {
    e.controller = make_controller(domain);
    e.watchdog = make_watchdog(domain);
    if (!e.controller || !e.watchdog || !connect(*e.controller, *e.watchdog)) return false;
    drive(*e.controller, e.watchdog.get(), seconds, r);
    return true;
  }
  /// Until both sides have discovered each other (bounded).
  static bool connect(sim::DdsHostLink& c, link::WatchdogLink& w) {
    for (int i = 0; i < 400; ++i) {
      if (c.connected() && w.connected()) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return false;
  }
  static std::size_t count(const std::vector<firmware::HostMessage>& v,
                           firmware::HostMessageKind k) {
    std::size_t n = 0;
    for (const auto& m : v) n += m.kind == k;
    return n;
  }
  static void expect_increasing(const std::vector<firmware::HostMessage>& v) {
    std::uint32_t last[5] = {};
    for (const auto& m : v) {
      const auto k = static_cast<std::size_t>(m.kind);
      EXPECT_GT(m.seq, last[k]) << "kind " << k;
      last[k] = m.seq;
    }
  }
};

}  // namespace

TEST_F(LinkEndpoints, HeartbeatsAndStatesFlowBothWaysWithRoundTrip) {
  auto c = make_controller(210);
  auto w = make_watchdog(210);
  ASSERT_TRUE(c && w);
  ASSERT_TRUE(connect(*c, *w));
  Run r;
  drive(*c, w.get(), 1.6, r);
  const auto st = w->stats(monotonic_ns());
  const auto cc = c->counters();
  // 1.6 s at 32 ms: about 50 each way; the link is lossless on loopback.
  EXPECT_GE(st.heartbeats_sent, 45u);
  // Best effort, keep last 1: a sample is lost only when its reader stalls a whole period (a
  // loaded machine); allow 10 %.
  EXPECT_GE(count(r.inbox, firmware::HostMessageKind::Heartbeat) * 10 + 20, st.heartbeats_sent * 9);
  EXPECT_EQ(cc.states_published, (r.cycles + 1) / 2) << "a state every 2 cycles";
  EXPECT_GE(r.states.size() * 10 + 20, cc.states_published * 9);
  EXPECT_EQ(r.states.size() + st.states_lost, r.states.back().seq - r.states.front().seq + 1)
      << "accepted + gaps = the sequence span";
  expect_increasing(r.inbox);
  for (std::size_t i = 1; i < r.states.size(); ++i) EXPECT_GT(r.states[i].seq, r.states[i - 1].seq);
  ASSERT_GT(w->rtt().count(), 30u);
  // The controller's wait for its next cycle (up to 32 ms) is subtracted: what remains is the
  // two DDS deliveries plus the watchdog's 0.5 ms polling.
  EXPECT_LT(st.rtt_p50_ns, 8'000'000);
  EXPECT_GE(st.rtt_p50_ns, 0);
  EXPECT_EQ(cc.duplicates_dropped + cc.stale_dropped, 0u);
}

TEST_F(LinkEndpoints, PublishEveryCycleWhenConfigured) {
  sim::DdsHostLinkConfig cfg;
  cfg.link.domain_id = 211;
  cfg.link.security.insecure = true;  // as make_controller says
  cfg.publish_every_cycles = 1;
  auto c = sim::DdsHostLink::create(cfg, monotonic_ns());
  ASSERT_TRUE(c.ok()) << c.error().message;
  auto w = make_watchdog(211);
  ASSERT_TRUE(connect(**c, *w));
  Run r;
  drive(**c, w.get(), 0.5, r);
  EXPECT_EQ((*c)->counters().states_published, r.cycles);
  cfg.publish_every_cycles = 0;
  cfg.link.domain_id = 212;
  auto bad = sim::DdsHostLink::create(cfg, monotonic_ns());
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().code, sim::DdsHostLinkError::BadConfig);
  EXPECT_NE(bad.error().message.find("publish_every_cycles"), std::string::npos);
  cfg.publish_every_cycles = 2;
  cfg.heartbeat_lost_ns = cfg.heartbeat_late_ns;
  auto bad_thresholds = sim::DdsHostLink::create(cfg, monotonic_ns());
  ASSERT_FALSE(bad_thresholds.ok());
  EXPECT_EQ(bad_thresholds.error().code, sim::DdsHostLinkError::BadConfig);
  EXPECT_STREQ(sim::to_string(bad_thresholds.error().code), "bad_config");
}

TEST_F(LinkEndpoints, DuplicatedReorderedAndStaleMessagesAreIgnoredBySequence) {
  // Both sides duplicate and reorder what they send.
  auto c = make_controller(
      213, {"--link-duplicate", "0.4", "--link-reorder", "tx:0.3", "--link-seed", "3"});
  auto w = make_watchdog(
      213, {"--link-duplicate", "0.4", "--link-reorder", "tx:0.3", "--link-seed", "4"});
  ASSERT_TRUE(c && w);
  ASSERT_TRUE(connect(*c, *w));
  Run r;
  drive(*c, w.get(), 2.0, r);
  const auto cc = c->counters();
  const auto st = w->stats(monotonic_ns());
  EXPECT_GT(cc.tx.duplicated, 5u);
  EXPECT_GT(cc.rx.offered, 0u);
  EXPECT_GT(cc.duplicates_dropped, 5u) << "duplicated heartbeats reached the filter";
  EXPECT_GT(cc.stale_dropped, 3u) << "reordered heartbeats arrive after newer ones";
  EXPECT_GT(st.states_duplicate, 5u);
  EXPECT_GT(st.states_stale, 3u);
  expect_increasing(r.inbox);
  for (std::size_t i = 1; i < r.states.size(); ++i) EXPECT_GT(r.states[i].seq, r.states[i - 1].seq);
  // Accepted + dropped = what arrived.
  EXPECT_EQ(st.states_received + st.states_duplicate + st.states_stale, w->counters().rx.delivered);
}

TEST_F(LinkEndpoints, RestartedWatchdogIsRenumberedAndAccepted) {
  auto c = make_controller(214);
  ASSERT_TRUE(c);
  Run r;
  {
    auto w1 = make_watchdog(214);
    ASSERT_TRUE(connect(*c, *w1));
    drive(*c, w1.get(), 0.5, r);
  }
  const std::size_t first = count(r.inbox, firmware::HostMessageKind::Heartbeat);
  ASSERT_GT(first, 5u);
  auto w2 = make_watchdog(214);  // sequence numbers start at 1 again
  ASSERT_TRUE(connect(*c, *w2));
  drive(*c, w2.get(), 0.5, r);
  EXPECT_GT(count(r.inbox, firmware::HostMessageKind::Heartbeat), first + 5);
  expect_increasing(r.inbox);
  EXPECT_EQ(c->counters().watchdog_restarts, 1u);
  EXPECT_EQ(c->counters().stale_dropped, 0u) << "the new watchdog's heartbeats are not stale";
  EXPECT_GT(w2->rtt().count(), 3u) << "the echo of the new watchdog's heartbeats gives its RTT";
}

TEST_F(LinkEndpoints, AHeartbeatQueuedByAWatchdogThatLeftNeverBindsIt) {
  // The race a loaded machine produced: the old watchdog's last heartbeat is still in the
  // controller's ring when its writer leaves. Binding from it would bind a watchdog that is gone,
  // and its successor, heard while that binding looked live, would be refused as an intruder.
  auto c = make_controller(217);
  ASSERT_TRUE(c);
  Run r;
  {
    auto w1 = make_watchdog(217);
    ASSERT_TRUE(connect(*c, *w1));
    drive(*c, w1.get(), 0.3, r);
    // One more heartbeat, delivered to the controller's listener but not yet polled.
    const auto sent = w1->stats(monotonic_ns()).heartbeats_sent;
    for (int i = 0; i < 200 && w1->stats(monotonic_ns()).heartbeats_sent == sent; ++i) {
      w1->service(monotonic_ns());
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    ASSERT_GT(w1->stats(monotonic_ns()).heartbeats_sent, sent);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  auto w2 = make_watchdog(217);
  ASSERT_TRUE(connect(*c, *w2));
  drive(*c, w2.get(), 0.5, r);
  const auto cc = c->counters();
  EXPECT_EQ(cc.binding_ended, 1u);
  EXPECT_EQ(cc.intruders, 0u) << "the successor is not an intruder";
  EXPECT_EQ(cc.watchdog_restarts, 1u) << "the new watchdog is bound";
  EXPECT_GT(w2->rtt().count(), 3u);
}

TEST_F(LinkEndpoints, RequestsAndMotionsAreAcknowledgedWithThePcSequence) {
  auto c = make_controller(215);
  auto w = make_watchdog(215);
  ASSERT_TRUE(connect(*c, *w));
  const auto now = monotonic_ns();
  const std::uint32_t s1 = w->send_monitor_speed(now, 40.0);
  const std::uint32_t s2 = w->send_feedback(now, 5, 77);
  wire::Move mv;
  mv.type = wire::MoveType::Joint;
  mv.q_target_rad[0] = 0.3;
  mv.id = 9;
  const std::uint32_t s3 = w->send_motion(now, mv);
  Run r;
  drive(*c, w.get(), 0.4, r);
  bool speed = false, feedback = false, motion = false;
  for (const auto& m : r.inbox) {
    if (m.kind == firmware::HostMessageKind::MonitorSpeed) speed = m.monitor_speed_pct == 40.0;
    if (m.kind == firmware::HostMessageKind::PendantFeedback)
      feedback = m.beep_level == 5 && m.message_code == 77;
    if (m.kind == firmware::HostMessageKind::Motion)
      motion = m.move.q_target_rad[0] == 0.3 && m.move.id == 9;
  }
  EXPECT_TRUE(speed && feedback && motion);
  ASSERT_EQ(r.acks.size(), 3u);
  for (const auto& a : r.acks) {
    EXPECT_EQ(a.code, wire::AckCode::Accepted);
    const std::uint32_t expect = a.kind == wire::RequestKind::MonitorSpeed      ? s1
                                 : a.kind == wire::RequestKind::PendantFeedback ? s2
                                                                                : s3;
    EXPECT_EQ(a.seq, expect) << wire::to_string(a.kind);
  }
}

TEST_F(LinkEndpoints, PollAndPublishAllocateNothingAfterInit) {
  ASSERT_TRUE(alloc::hook_installed());
  auto c = make_controller(
      216, {"--link-delay-ms", "20", "--link-jitter-ms", "5", "--link-duplicate", "0.1"});
  auto w = make_watchdog(216);
  ASSERT_TRUE(connect(*c, *w));
  std::atomic<bool> stop{false};
  // The watchdog runs on its own thread, as in its own process.
  std::thread pc([&] {
    while (!stop.load()) {
      const auto now = monotonic_ns();
      wire::RobotState s;
      while (w->next_state(now, s)) {
      }
      w->service(now);
      w->wait(std::min(w->next_due_ns(), now + 2'000'000));
    }
  });
  firmware::StepOutput out;
  FixedVector<firmware::HostMessage, kMaxHostMessagesPerCycle> in;
  // Warm-up: the first samples through a writer may allocate inside Cyclone.
  std::int64_t next = monotonic_ns();
  for (int i = 0; i < 20; ++i) {
    in.clear();
    c->poll(next, in);
    c->publish(next, out);
    next += 16'000'000;
    std::this_thread::sleep_until(
        std::chrono::steady_clock::time_point(std::chrono::nanoseconds(next)));
  }
  const std::uint64_t before = alloc::counted();
  alloc::begin_counting_this_thread();
  std::uint64_t heartbeats = 0;
  for (int i = 0; i < 120; ++i) {
    in.clear();
    c->poll(next, in);
    for (const auto& m : in) heartbeats += m.kind == firmware::HostMessageKind::Heartbeat;
    out.cycle = static_cast<std::uint64_t>(i);
    c->publish(next, out);
    next += 16'000'000;
    std::this_thread::sleep_until(
        std::chrono::steady_clock::time_point(std::chrono::nanoseconds(next)));
  }
  alloc::end_counting_this_thread();
  const std::uint64_t allocs = alloc::counted() - before;
  stop = true;
  pc.join();
  EXPECT_GT(heartbeats, 30u);
  EXPECT_EQ(allocs, 0u) << "poll()/publish() allocated on the loop thread";
}

// Priority: an e-stop behind a flood of the bound watchdog's own requests is handed over in
// the first poll after it arrived, first of all, with the newest heartbeat (one queue per
// kind, e-stops first; before, one shared queue of 16 held it back for many cycles).
TEST_F(LinkEndpoints, EStopBehindARequestFloodIsHandedOverFirstInTheNextPoll) {
  auto c = make_controller(116);
  auto w = make_watchdog(116);
  ASSERT_TRUE(connect(*c, *w));
  Run r;
  drive(*c, w.get(), 0.4, r);  // binds the watchdog
  ASSERT_GT(count(r.inbox, firmware::HostMessageKind::Heartbeat), 5u);
  std::int64_t now = monotonic_ns();
  for (int i = 0; i < 120; ++i) (void)w->send_feedback(now, 2, 7);
  (void)w->send_estop(now);
  w->service(now + 40'000'000);                                 // one more heartbeat behind them
  std::this_thread::sleep_for(std::chrono::milliseconds(150));  // all arrived, none polled
  FixedVector<firmware::HostMessage, kMaxHostMessagesPerCycle> in;
  c->poll(monotonic_ns(), in);
  ASSERT_FALSE(in.empty());
  EXPECT_EQ(in[0].kind, firmware::HostMessageKind::EStop) << "the e-stop comes first";
  EXPECT_EQ(count(std::vector<firmware::HostMessage>(in.begin(), in.end()),
                  firmware::HostMessageKind::Heartbeat),
            1u);
  EXPECT_LE(count(std::vector<firmware::HostMessage>(in.begin(), in.end()),
                  firmware::HostMessageKind::PendantFeedback),
            kHostBudgetFeedback);
}

// A foreign participant floods heartbeats: refused and counted, the bound watchdog's
// heartbeats still arrive every cycle or two (age bounded), its e-stop within two polls.
TEST_F(LinkEndpoints, ForeignHeartbeatFloodNeitherStarvesHeartbeatsNorDelaysTheEStop) {
  auto c = make_controller(117);
  auto w = make_watchdog(117);
  ASSERT_TRUE(connect(*c, *w));
  Run r;
  drive(*c, w.get(), 0.4, r);
  auto conf = wire::resolve_config("");
  ASSERT_TRUE(conf);
  auto ap = wire::Participant::create(117, *conf);
  ASSERT_TRUE(ap);
  auto at = wire::Topic::create(*ap, &vigil_wire_Heartbeat_desc, wire::kHeartbeatTopic);
  ASSERT_TRUE(at);
  auto aw =
      wire::Writer<vigil_wire_Heartbeat>::create(*ap, *at, wire::TopicQos{false, 1, 32'000'000});
  ASSERT_TRUE(aw);
  std::atomic<bool> stop{false};
  std::atomic<std::uint64_t> flooded{0};
  std::thread flood([&] {
    vigil_wire_Heartbeat h{};
    while (!stop.load()) {
      for (int i = 0; i < 50; ++i) {
        ++h.seq;
        h.send_time_ns = monotonic_ns();
        if (aw->write(h).ok()) flooded.fetch_add(1);
      }
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
  });
  Run f;
  drive(*c, w.get(), 0.6, f);
  const std::int64_t sent = monotonic_ns();
  (void)w->send_estop(sent);
  int polls = 0;
  bool seen = false;
  std::int64_t next = monotonic_ns();
  firmware::StepOutput out;
  while (!seen && polls < 20) {
    next += 16'000'000;
    std::this_thread::sleep_until(
        std::chrono::steady_clock::time_point(std::chrono::nanoseconds(next)));
    FixedVector<firmware::HostMessage, kMaxHostMessagesPerCycle> in;
    c->poll(next, in);
    ++polls;
    for (const auto& m : in) seen = seen || m.kind == firmware::HostMessageKind::EStop;
    w->service(monotonic_ns());
    c->publish(next, out);
  }
  stop = true;
  flood.join();
  EXPECT_TRUE(seen);
  EXPECT_LE(polls, 2) << "e-stop handed over " << polls << " polls after it was sent";
  EXPECT_GT(flooded.load(), 1000u);
  const auto cc = c->counters();
  EXPECT_GT(cc.refused[0], 1000u) << "the foreign heartbeats are refused";
  EXPECT_GE(cc.intruders, 1u);
  EXPECT_EQ(cc.bindings, 1u);
  // 0.6 s at 32 ms: about 18 heartbeats; none refused from the bound watchdog.
  EXPECT_GE(count(f.inbox, firmware::HostMessageKind::Heartbeat), 14u);
}

// The decision in every heartbeat (docs/link.md): the seqs it names are in the firmware's
// numbering, the same the requests themselves get, also for a restarted watchdog. Domain 124.
TEST_F(LinkEndpoints, HeartbeatsCarryTheDecisionInTheFirmwaresNumbering) {
  auto c = make_controller(124);
  ASSERT_TRUE(c);
  Run r;
  const auto last_request = [&r](firmware::HostMessageKind k) {
    std::uint32_t seq = 0;
    for (const auto& m : r.inbox) {
      if (m.kind == k) seq = m.seq;
    }
    return seq;
  };
  const auto last_heartbeat = [&r]() {
    firmware::HostMessage hb;
    for (const auto& m : r.inbox) {
      if (m.kind == firmware::HostMessageKind::Heartbeat) hb = m;
    }
    return hb;
  };
  for (int round = 0; round < 2; ++round) {  // the second watchdog numbers from 1 again
    auto w = make_watchdog(124);
    ASSERT_TRUE(connect(*c, *w));
    drive(*c, w.get(), 0.5, r);
    (void)w->send_monitor_speed(monotonic_ns(), 40.0 + round);
    (void)w->send_feedback(monotonic_ns(), 4, 17);
    (void)w->send_estop(monotonic_ns());
    w->set_estop_wanted(true);
    drive(*c, w.get(), 0.5, r);
    const firmware::HostMessage hb = last_heartbeat();
    const auto& d = hb.decision;
    EXPECT_TRUE(d.estop_wanted) << "round " << round;
    EXPECT_EQ(d.estop_seq, last_request(firmware::HostMessageKind::EStop)) << "round " << round;
    EXPECT_EQ(d.monitor_speed_seq, last_request(firmware::HostMessageKind::MonitorSpeed))
        << "round " << round;
    EXPECT_EQ(d.monitor_speed_pct, 40.0 + round);
    EXPECT_EQ(d.feedback_seq, last_request(firmware::HostMessageKind::PendantFeedback))
        << "round " << round;
    EXPECT_EQ(d.beep_level, 4);
    EXPECT_EQ(d.message_code, 17);
    EXPECT_EQ(d.estop_seq, static_cast<std::uint32_t>(round + 1))
        << "numbered after the first watchdog's";
    w->set_estop_wanted(false);
    drive(*c, w.get(), 0.2, r);
    EXPECT_FALSE(last_heartbeat().decision.estop_wanted);
    w.reset();
    // The old watchdog's last heartbeat must be past late_ms before the next one appears, or
    // the next one counts as an intruder (docs/link.md, "One watchdog at a time").
    drive(*c, nullptr, 0.4, r);
  }
  expect_increasing(r.inbox);
}

TEST_F(LinkEndpoints, RoundTripSplitsIntoHopsThatAddUpToIt) {
  // Domain 128. One process, one clock: heartbeat send -> controller listener, controller
  // publish -> watchdog listener, watchdog listener -> the take; per echo they sum to its RTT.
  Endpoints e;
  Run r;
  ASSERT_TRUE(run_pair(128, e, 1.6, r));
  const auto& c = e.controller;
  const auto& w = e.watchdog;
  const LatencyHistogram& rtt = w->rtt();
  const link::RttHops& hops = w->rtt_hops();
  ASSERT_GT(rtt.count(), 30u);
  EXPECT_EQ(hops.heartbeat_in.count(), rtt.count());
  EXPECT_EQ(hops.state_out.count(), rtt.count());
  EXPECT_EQ(hops.watchdog_wake.count(), rtt.count());
  const double sum =
      hops.heartbeat_in.mean_ns() + hops.state_out.mean_ns() + hops.watchdog_wake.mean_ns();
  EXPECT_NEAR(sum, rtt.mean_ns(), 1.0) << "the hops of each echo add up to its round trip";
  EXPECT_GT(hops.heartbeat_in.min_ns(), 0) << "a heartbeat needs time to reach the controller";
  EXPECT_GT(hops.state_out.min_ns(), 0) << "a state needs time to reach the watchdog";
  // The controller's writer thread timed every state it wrote (the last may still be queued).
  const sim::StateWriteTiming wt = c->state_write_timing();
  const std::uint64_t published = c->counters().states_published;
  EXPECT_GE(wt.handoff.count() + 1, published);
  EXPECT_LE(wt.handoff.count(), published);
  EXPECT_EQ(wt.write.count(), wt.handoff.count());
  EXPECT_LE(wt.handoff.percentile_ns(0.5), hops.state_out.max_ns())
      << "the hand-off to the writer thread is part of the state's way out";
}

TEST_F(LinkEndpoints, WriterThreadPreWakesForTheNextStateAndGivesUpWhenNoneComes) {
  // Domain 129. States every 32 ms: the writer thread wakes on its own timer before each and
  // waits for it in the ring. When the loop stops publishing, the spin ends at its bound. The
  // pre-wake needs SCHED_FIFO (as vigil-controller's --rt-priority gives the link's threads):
  // this thread gets it before the link exists, so that Cyclone's threads and the writer inherit
  // it.
  sched_param fifo{};
  fifo.sched_priority = 20;
  if (pthread_setschedparam(pthread_self(), SCHED_FIFO, &fifo) != 0) {
    GTEST_SKIP() << "needs SCHED_FIFO (root or CAP_SYS_NICE) for the writer thread's pre-wake";
  }
  struct Restore {
    ~Restore() {
      sched_param other{};
      (void)pthread_setschedparam(pthread_self(), SCHED_OTHER, &other);
    }
  } restore;
  Endpoints e;
  Run r;
  ASSERT_TRUE(run_pair(129, e, 1.0, r));
  const auto& c = e.controller;
  const auto& w = e.watchdog;
  // Every state is written (the writer may be behind on a loaded machine: bounded wait).
  const auto all_written = [&] {
    for (int i = 0; i < 200; ++i) {
      if (c->state_write_timing().handoff.count() >= c->counters().states_published) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return false;
  };
  EXPECT_TRUE(all_written());
  const sim::StateWriteTiming during = c->state_write_timing();
  EXPECT_GT(during.prewake_spins, 0u) << "the writer woke ahead of the states";
  EXPECT_GT(during.prewake_spins, during.prewake_misses) << "and found states by spinning";
  // No publish(): the pre-wake that was armed finds nothing and gives up (bounded spin).
  for (int i = 0; i < 200 && c->state_write_timing().prewake_misses == during.prewake_misses; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  const sim::StateWriteTiming after = c->state_write_timing();
  EXPECT_EQ(after.prewake_misses, during.prewake_misses + 1);
  EXPECT_EQ(after.prewake_spins, during.prewake_spins + 1) << "one pre-wake per expected state";
  drive(*c, w.get(), 0.3, r);  // publishing again: written as before
  EXPECT_TRUE(all_written());
}
