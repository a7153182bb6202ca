// Link impairment (harness): seeded jitter, loss and bursts, outages, duplication, reordering,
// the timeline, the --link-* options and their errors, and the models installed in the product's
// fault channel (the channel itself: test_link_faults.cpp).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <fstream>
#include <vector>

#include "vigil/impairment/impairment.hpp"
#include "vigil/link_options/link_options.hpp"

using namespace vigil;
using namespace vigil::wire;

namespace {
constexpr std::int64_t kMs = 1'000'000;
constexpr std::int64_t kPeriod = 32 * kMs;

struct Delivered {
  int id;
  std::int64_t release_ns;
};

/// Offers `n` packets every period through a channel and collects what comes out.
std::vector<Delivered> run(const ImpairmentPlan& plan, Direction dir, int n,
                           FaultStats* stats = nullptr) {
  ImpairedChannel<int, 4096> ch;
  ch.configure(plan, dir, 0);
  std::vector<Delivered> out;
  const std::int64_t end = static_cast<std::int64_t>(n) * kPeriod + 120'000 * kMs;
  int next = 0;
  for (std::int64_t t = 0; t <= end; t += kMs) {
    if (next < n && t == static_cast<std::int64_t>(next) * kPeriod) ch.offer(next++, t);
    int v = 0;
    std::int64_t r = 0;
    while (ch.pop_due(t, v, &r)) out.push_back({v, r});
  }
  if (stats) *stats = ch.stats();
  return out;
}

ImpairmentPlan with(const std::string& flag, const std::string& value) {
  ImpairmentPlan p;
  auto st = apply_link_flag(p, flag, value);
  EXPECT_TRUE(st.ok()) << (st.ok() ? "" : st.error().message);
  return p;
}
}  // namespace

TEST(Impairment, FullQueueCountsOverflow) {
  ImpairmentPlan p = with("delay-ms", "1000");
  ImpairedChannel<int, 4> ch;
  ch.configure(p, Direction::Tx, 0);
  for (int i = 0; i < 6; ++i) ch.offer(i, i);
  EXPECT_EQ(ch.stats().overflow, 2u);
  EXPECT_EQ(ch.queued(), 4u);
}

TEST(Impairment, NothingConfiguredIsAPassThrough) {
  ImpairmentPlan p;
  EXPECT_FALSE(p.active(Direction::Tx));
  const auto out = run(p, Direction::Tx, 100);
  ASSERT_EQ(out.size(), 100u);
  for (std::size_t i = 0; i < out.size(); ++i) {
    EXPECT_EQ(out[i].id, static_cast<int>(i));
    EXPECT_EQ(out[i].release_ns, static_cast<std::int64_t>(i) * kPeriod);
  }
}

TEST(Impairment, FixedDelayShiftsEveryPacket) {
  const auto out = run(with("delay-ms", "75"), Direction::Rx, 50);
  ASSERT_EQ(out.size(), 50u);
  for (const auto& d : out) EXPECT_EQ(d.release_ns, d.id * kPeriod + 75 * kMs);
}

TEST(Impairment, DirectionPrefixSetsOneDirectionOnly) {
  ImpairmentPlan p = with("delay-ms", "tx:40");
  EXPECT_TRUE(p.active(Direction::Tx));
  EXPECT_FALSE(p.active(Direction::Rx));
  EXPECT_EQ(run(p, Direction::Tx, 1)[0].release_ns, 40 * kMs);
  EXPECT_EQ(run(p, Direction::Rx, 1)[0].release_ns, 0);
}

TEST(Impairment, JitterStaysInRangeKeepsOrderAndIsSeeded) {
  ImpairmentPlan p = with("delay-ms", "10");
  ASSERT_TRUE(apply_link_flag(p, "jitter-ms", "100").ok());
  const auto a = run(p, Direction::Tx, 500);
  ASSERT_EQ(a.size(), 500u);
  double spread = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].id, static_cast<int>(i)) << "jitter must not reorder";
    const std::int64_t extra = a[i].release_ns - a[i].id * kPeriod;
    EXPECT_GE(extra, 10 * kMs);
    if (i > 0) {
      EXPECT_GE(a[i].release_ns, a[i - 1].release_ns);
    }
    spread = std::max(spread, static_cast<double>(extra));
  }
  EXPECT_GT(spread, 60.0 * kMs) << "jitter should use its range";
  const auto b = run(p, Direction::Tx, 500);
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].release_ns, b[i].release_ns);
  ASSERT_TRUE(apply_link_flag(p, "seed", "99").ok());
  const auto c = run(p, Direction::Tx, 500);
  int same = 0;
  for (std::size_t i = 0; i < a.size(); ++i) same += a[i].release_ns == c[i].release_ns;
  EXPECT_LT(same, 400) << "another seed gives another jitter sequence";
}

TEST(Impairment, IndependentLossMatchesTheRate) {
  for (double rate : {0.05, 0.2, 0.5}) {
    ImpairmentPlan p = with("loss", std::to_string(rate));
    ImpairedChannel<int, 16> ch;
    ch.configure(p, Direction::Rx, 0);
    const int n = 200'000;
    int delivered = 0;
    for (int i = 0; i < n; ++i) {
      ch.offer(i, i);
      int v;
      while (ch.pop_due(i, v)) ++delivered;
    }
    const double lost = 1.0 - static_cast<double>(delivered) / n;
    EXPECT_NEAR(lost, rate, 0.01) << "rate " << rate;
    EXPECT_EQ(ch.stats().lost, static_cast<std::uint64_t>(n - delivered));
  }
}

TEST(Impairment, BurstLossHasTheMeanBurstLengthAndTheRate) {
  ImpairmentPlan p = with("loss", "0.1");
  ASSERT_TRUE(apply_link_flag(p, "burst", "5").ok());
  ImpairmentModel m(p, Direction::Tx, 0);
  const int n = 400'000;
  int lost = 0, bursts = 0;
  bool prev_lost = false;
  for (int i = 0; i < n; ++i) {
    const bool l = m.offer(i).copies == 0;
    lost += l;
    if (l && !prev_lost) ++bursts;
    prev_lost = l;
  }
  EXPECT_NEAR(static_cast<double>(lost) / n, 0.1, 0.01);
  EXPECT_NEAR(static_cast<double>(lost) / bursts, 5.0, 0.3);
}

TEST(Impairment, OutageDropsEverythingInTheWindowOnly) {
  ImpairmentPlan p = with("outage", "1:0.5");
  FaultStats st;
  const auto out = run(p, Direction::Tx, 60, &st);
  for (const auto& d : out) {
    const bool inside = d.release_ns >= 1000 * kMs && d.release_ns < 1500 * kMs;
    EXPECT_FALSE(inside) << "packet " << d.id << " crossed during the outage";
  }
  // 32 ms period: packets 32..46 fall in [1.0 s, 1.5 s).
  EXPECT_EQ(st.outage_dropped, 15u);
  EXPECT_EQ(out.size(), 60u - 15u);
}

TEST(Impairment, PacketsInFlightWhenAnOutageStartsAreDropped) {
  ImpairmentPlan p = with("delay-ms", "200");
  ASSERT_TRUE(apply_link_flag(p, "outage", "0.1:0.2").ok());
  ImpairedChannel<int, 16> ch;
  ch.configure(p, Direction::Rx, 0);
  ch.offer(1, 0);          // released at 200 ms: inside [100, 300) ms
  ch.offer(2, 50 * kMs);   // released at 250 ms: inside
  ch.offer(3, 90 * kMs);   // released at 290 ms: inside
  ch.offer(4, 95 * kMs);   // released at 295 ms: inside
  ch.offer(5, 99 * kMs);   // 299 ms: inside
  ch.offer(6, 300 * kMs);  // after the window
  int v = 0, n = 0;
  while (ch.pop_due(600 * kMs, v)) {
    EXPECT_EQ(v, 6);
    ++n;
  }
  EXPECT_EQ(n, 1);
  EXPECT_EQ(ch.stats().outage_dropped, 5u);
}

TEST(Impairment, DuplicationDeliversTwiceAtTheSameTime) {
  ImpairmentPlan p = with("duplicate", "0.3");
  FaultStats st;
  const auto out = run(p, Direction::Tx, 2000, &st);
  EXPECT_NEAR(static_cast<double>(st.duplicated) / 2000.0, 0.3, 0.04);
  EXPECT_EQ(out.size(), 2000u + st.duplicated);
  for (std::size_t i = 1; i < out.size(); ++i) {
    if (out[i].id == out[i - 1].id) {
      EXPECT_EQ(out[i].release_ns, out[i - 1].release_ns);
    }
  }
}

TEST(Impairment, ReorderedPacketsAreOvertaken) {
  ImpairmentPlan p = with("reorder", "0.2");
  ASSERT_TRUE(apply_link_flag(p, "reorder-extra-ms", "50").ok());
  FaultStats st;
  const auto out = run(p, Direction::Rx, 1000, &st);
  ASSERT_EQ(out.size(), 1000u);
  EXPECT_NEAR(static_cast<double>(st.reordered) / 1000.0, 0.2, 0.04);
  int inversions = 0;
  for (std::size_t i = 1; i < out.size(); ++i) inversions += out[i].id < out[i - 1].id;
  EXPECT_GT(inversions, 100);
  for (const auto& d : out) {
    const std::int64_t extra = d.release_ns - d.id * kPeriod;
    EXPECT_TRUE(extra == 0 || extra == 50 * kMs) << extra;
  }
}

TEST(Timeline, ChangesSettingsOverTimePerDirection) {
  ImpairmentPlan p;
  auto st = parse_timeline(p,
                           "# a delay step, then back\n"
                           "0.5 delay_ms=120\n"
                           "1.0 delay_ms=0 dir=tx\n"
                           "2.0 outage_s=0.25 dir=rx\n",
                           "t.timeline");
  ASSERT_TRUE(st.ok()) << st.error().message;
  ASSERT_EQ(p.timeline.size(), 2u);
  EXPECT_EQ(p.outages[1].size(), 1u);
  EXPECT_EQ(p.outages[0].size(), 0u);
  ImpairmentModel tx(p, Direction::Tx, 1000), rx(p, Direction::Rx, 1000);
  EXPECT_EQ(tx.offer(1000 + 100 * kMs).release_ns[0], 1000 + 100 * kMs);
  EXPECT_EQ(tx.offer(1000 + 600 * kMs).release_ns[0], 1000 + 720 * kMs);
  // FIFO: the packet after the step back to 0 cannot overtake the delayed one.
  EXPECT_EQ(tx.offer(1000 + 1100 * kMs).release_ns[0], 1000 + 1100 * kMs);
  EXPECT_EQ(rx.offer(1000 + 1100 * kMs).release_ns[0], 1000 + 1220 * kMs);
  EXPECT_EQ(rx.offer(1000 + 2100 * kMs).copies, 0);
  EXPECT_EQ(tx.offer(1000 + 2100 * kMs).copies, 1);
}

TEST(Timeline, ErrorsNameFileLineAndKeyAndApplyNothing) {
  ImpairmentPlan p = with("delay-ms", "5");
  const ImpairmentPlan before = p;
  struct Case {
    const char* text;
    const char* expect;
  } cases[] = {
      {"0 delay_ms=10\n1 jitter=4\n", "f.tl:2: unknown key 'jitter'"},
      {"x delay_ms=1\n", "f.tl:1: expected a time"},
      {"1 delay_ms=1\n0.5 delay_ms=2\n", "f.tl:2: times must not decrease"},
      {"1 loss=1.5\n", "f.tl:1: loss: expected a number in [0, 1]"},
      {"1 delay_ms\n", "f.tl:1: expected key=value"},
      {"1\n", "f.tl:1: a time without settings"},
      {"1 dir=up delay_ms=3\n", "f.tl:1: dir must be"},
      {"1 outage_s=-1\n", "f.tl:1"},
  };
  for (const auto& c : cases) {
    auto st = parse_timeline(p, c.text, "f.tl");
    ASSERT_FALSE(st.ok()) << c.text;
    EXPECT_NE(st.error().message.find(c.expect), std::string::npos) << st.error().message;
    EXPECT_EQ(p.timeline.size(), before.timeline.size());
    EXPECT_EQ(p.base[0].delay_ms, 5.0);
  }
  auto missing = load_timeline(p, "/nonexistent/vigil.timeline");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().code, ImpairmentError::TimelineFile);
  EXPECT_NE(missing.error().message.find("/nonexistent/vigil.timeline"), std::string::npos);
}

TEST(Timeline, TooManyEntriesIsAnError) {
  std::string text;
  for (std::size_t i = 0; i <= kMaxLinkTimelineEntries; ++i)
    text += std::to_string(i) + " delay_ms=1\n";
  ImpairmentPlan p;
  auto st = parse_timeline(p, text, "big");
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.error().code, ImpairmentError::TooMany);
}

TEST(LinkFlags, BadValuesAreErrorsNamingTheOption) {
  ImpairmentPlan p;
  struct Case {
    const char* flag;
    const char* value;
    const char* expect;
  } cases[] = {
      {"delay-ms", "-1", "--link-delay-ms -1"},
      {"delay-ms", "abc", "expected [tx:|rx:]a number"},
      {"loss", "2", "--link-loss 2"},
      {"burst", "0.5", "--link-burst 0.5"},
      {"outage", "3", "START_S:DURATION_S"},
      {"outage", "1:0", "DURATION_S > 0"},
      {"seed", "x", "--link-seed x: not a number"},
      {"seed", "-5", "--link-seed -5: out of range"},
      {"seed", "99999999999999999999999", "out of range"},
      {"bogus", "1", "unknown option --link-bogus"},
  };
  for (const auto& c : cases) {
    auto st = apply_link_flag(p, c.flag, c.value);
    ASSERT_FALSE(st.ok()) << c.flag;
    EXPECT_NE(st.error().message.find(c.expect), std::string::npos) << st.error().message;
  }
  EXPECT_FALSE(p.active(Direction::Tx));
}

TEST(LinkFlags, TooManyOutagesIsAnError) {
  ImpairmentPlan p;
  for (std::size_t i = 0; i < kMaxLinkOutages; ++i)
    ASSERT_TRUE(apply_link_flag(p, "outage", "tx:1:1").ok());
  auto st = apply_link_flag(p, "outage", "tx:1:1");
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.error().code, ImpairmentError::TooMany);
}

TEST(LinkOptions, ParsesDomainAndConfigAndLeavesTheLinkFlagsToTheHarness) {
  const std::vector<std::string> args = {"--domain",        "17",    "--dds-config=x.xml",
                                         "--link-delay-ms", "rx:30", "--link-outage=2:0.5",
                                         "--other"};
  LinkOptions o;
  const auto used = [&](std::size_t i) {
    auto n = parse_link_option(args, i, o);
    return n.ok() ? static_cast<int>(*n) : -1;
  };
  EXPECT_EQ(used(0), 2);
  EXPECT_EQ(used(2), 1);
  EXPECT_EQ(used(3), 0) << "--link-* is not the product's";
  EXPECT_EQ(used(5), 0);
  EXPECT_EQ(used(6), 0);
  EXPECT_EQ(o.domain_id, 17u);
  EXPECT_EQ(o.dds_config, "x.xml");

  const std::vector<std::string> bad = {"--domain", "231"};
  auto out_of_range = parse_link_option(bad, 0, o);
  ASSERT_FALSE(out_of_range.ok());
  EXPECT_EQ(out_of_range.error().code, LinkOptionError::BadValue);
  EXPECT_NE(out_of_range.error().message.find("0..230"), std::string::npos);
  EXPECT_EQ(link_options_help().find("--link-"), std::string::npos);
}

TEST(LinkFlags, ParseInBothFormsAndOnlyTheirOwn) {
  const std::vector<std::string> args = {"--domain",        "17",    "--dds-config=x.xml",
                                         "--link-delay-ms", "rx:30", "--link-outage=2:0.5",
                                         "--other"};
  ImpairmentPlan p;
  const auto used = [&](std::size_t i) {
    auto n = parse_impairment_option(args, i, p);
    EXPECT_TRUE(n.ok()) << n.error().message;
    return n.ok() ? *n : 99;
  };
  EXPECT_EQ(used(0), 0u);
  EXPECT_EQ(used(2), 0u);
  EXPECT_EQ(used(3), 2u);
  EXPECT_EQ(used(5), 1u);
  EXPECT_EQ(used(6), 0u);
  EXPECT_EQ(p.base[1].delay_ms, 30.0);
  EXPECT_EQ(p.base[0].delay_ms, 0.0);
  EXPECT_EQ(p.outages[0].size(), 1u);

  const std::vector<std::string> missing = {"--link-loss"};
  auto m = parse_impairment_option(missing, 0, p);
  ASSERT_FALSE(m.ok());
  EXPECT_EQ(m.error().message, "--link-loss: missing value");
  const std::vector<std::string> bad = {"--link-loss=2"};
  auto b = parse_impairment_option(bad, 0, p);
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.error().message.find("--link-loss 2: expected [tx:|rx:]a number in [0, 1]"),
            std::string::npos)
      << b.error().message;
  EXPECT_NE(impairment_options_help().find("--link-timeline FILE"), std::string::npos);
}

TEST(LinkFaultsOfAPlan, ModelsOnlyForTheImpairedDirections) {
  std::array<ImpairmentModel, 2> models{};
  const ImpairmentPlan clean;
  const LinkFaults none = link_faults(clean, models);
  EXPECT_FALSE(none.any());
  EXPECT_EQ(none.description, "none");

  const ImpairmentPlan p = with("delay-ms", "tx:40");
  const LinkFaults f = link_faults(p, models);
  ASSERT_NE(f[Direction::Tx], nullptr);
  EXPECT_EQ(f[Direction::Rx], nullptr);
  EXPECT_EQ(f.description, describe(p));
  // Installed in the product's channel, the model delays what it sends.
  FaultChannel<int, 8> ch;
  ch.install(f[Direction::Tx], 1000);
  ch.offer(7, 1000);
  int v = 0;
  EXPECT_FALSE(ch.pop_due(1000 + 39 * kMs, v));
  ASSERT_TRUE(ch.pop_due(1000 + 40 * kMs, v));
  EXPECT_EQ(v, 7);
}
