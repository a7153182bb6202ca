// The link's fault seam (vigil/wire/link_faults.hpp, product): the delay queue, the channel as a
// pass-through without a model, and the channel driven by a fake FaultModel that delays, drops,
// duplicates and reorders; no heap use once built. Links the product only (no impairment).
#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "vigil/harness/alloc_counter.hpp"
#include "vigil/wire/link_faults.hpp"

using namespace vigil;
using namespace vigil::wire;

namespace {
constexpr std::int64_t kMs = 1'000'000;

/// A scripted model: packet k (in offer order) gets script[k] (pass-through past the script);
/// releases in [outage_from, outage_to) are dropped at release. Records its start.
class FakeModel final : public FaultModel {
 public:
  explicit FakeModel(std::vector<Fate> script) : script_(std::move(script)) {}
  void start(std::int64_t start_ns) noexcept override {
    started_at = start_ns;
    next_ = 0;
  }
  Fate offer(std::int64_t now_ns) noexcept override {
    if (next_ < script_.size()) {
      Fate f = script_[next_++];
      for (auto& r : f.release_ns) r += now_ns;  // scripted as delays
      return f;
    }
    Fate f;
    f.copies = 1;
    f.release_ns[0] = now_ns;
    return f;
  }
  bool drops_at_release(std::int64_t t_ns) const noexcept override {
    return t_ns >= outage_from && t_ns < outage_to;
  }
  std::int64_t started_at = -1;
  std::int64_t outage_from = 0, outage_to = 0;

 private:
  std::vector<Fate> script_;
  std::size_t next_ = 0;
};

Fate delayed(std::int64_t d) {
  Fate f;
  f.copies = 1;
  f.release_ns[0] = d;
  return f;
}
Fate dropped(Fate::Drop why) {
  Fate f;
  f.drop = why;
  return f;
}
Fate twice(std::int64_t d) {
  Fate f = delayed(d);
  f.copies = 2;
  f.release_ns[1] = d;
  return f;
}

std::vector<int> drain(FaultChannel<int, 16>& ch, std::int64_t now) {
  std::vector<int> out;
  int v = 0;
  while (ch.pop_due(now, v)) out.push_back(v);
  return out;
}
}  // namespace

TEST(DelayQueue, ReleasesByTimeThenInsertionOrder) {
  DelayQueue<int, 8> q;
  ASSERT_TRUE(q.push(1, 50));
  ASSERT_TRUE(q.push(2, 10));
  ASSERT_TRUE(q.push(3, 50));
  ASSERT_TRUE(q.push(4, 10));
  EXPECT_EQ(q.next_release_ns(), 10);
  int v = 0;
  EXPECT_FALSE(q.pop_due(9, v));
  std::vector<int> got;
  while (q.pop_due(100, v)) got.push_back(v);
  EXPECT_EQ(got, (std::vector<int>{2, 4, 1, 3}));
  EXPECT_EQ(q.next_release_ns(), INT64_MAX);
}

TEST(DelayQueue, FullQueueRefuses) {
  DelayQueue<int, 4> q;
  for (int i = 0; i < 4; ++i) ASSERT_TRUE(q.push(i, i));
  EXPECT_FALSE(q.push(9, 0));
  EXPECT_EQ(q.size(), 4u);
}

TEST(FaultChannel, WithoutAModelEveryPacketIsDueWhenOffered) {
  FaultChannel<int, 16> ch;
  ch.install(nullptr, 5);
  EXPECT_FALSE(ch.faulty());
  for (int i = 0; i < 10; ++i) {
    const std::int64_t t = i * 32 * kMs;
    ch.offer(i, t);
    int v = -1;
    std::int64_t r = -1;
    ASSERT_TRUE(ch.pop_due(t, v, &r)) << "offer then pop in the same call passes it through";
    EXPECT_EQ(v, i);
    EXPECT_EQ(r, t);
    EXPECT_FALSE(ch.pop_due(t, v));
  }
  // Several offered before a pop come out in offer order.
  for (int i = 0; i < 5; ++i) ch.offer(100 + i, 400 * kMs);
  EXPECT_EQ(drain(ch, 400 * kMs), (std::vector<int>{100, 101, 102, 103, 104}));
  const FaultStats& st = ch.stats();
  EXPECT_EQ(st.offered, 15u);
  EXPECT_EQ(st.delivered, 15u);
  EXPECT_EQ(st.lost + st.outage_dropped + st.duplicated + st.reordered + st.overflow, 0u);
}

TEST(FaultChannel, APassThroughCountsOverflowWhenNotDrained) {
  FaultChannel<int, 4> ch;
  for (int i = 0; i < 6; ++i) ch.offer(i, 0);
  EXPECT_EQ(ch.stats().overflow, 2u);
  EXPECT_EQ(ch.queued(), 4u);
}

TEST(FaultChannel, AModelDelaysDropsAndDuplicatesThroughTheChannel) {
  FakeModel m({delayed(30 * kMs), dropped(Fate::Drop::Lost), twice(10 * kMs),
               dropped(Fate::Drop::Outage), delayed(0)});
  FaultChannel<int, 16> ch;
  ch.install(&m, 77);
  EXPECT_TRUE(ch.faulty());
  EXPECT_EQ(m.started_at, 77) << "installing starts the model at the link's start";
  for (int i = 0; i < 5; ++i) ch.offer(i, 0);
  EXPECT_EQ(ch.next_release_ns(), 0);
  EXPECT_EQ(drain(ch, 0), (std::vector<int>{4}));
  EXPECT_EQ(drain(ch, 9 * kMs), (std::vector<int>{}));
  EXPECT_EQ(drain(ch, 10 * kMs), (std::vector<int>{2, 2}));
  EXPECT_EQ(ch.next_release_ns(), 30 * kMs);
  EXPECT_EQ(drain(ch, 30 * kMs), (std::vector<int>{0}));
  const FaultStats& st = ch.stats();
  EXPECT_EQ(st.offered, 5u);
  EXPECT_EQ(st.delivered, 4u);
  EXPECT_EQ(st.lost, 1u);
  EXPECT_EQ(st.outage_dropped, 1u);
  EXPECT_EQ(st.duplicated, 1u);
  EXPECT_EQ(st.overflow, 0u);
}

TEST(FaultChannel, AReorderedPacketIsOvertakenAndCounted) {
  Fate held = delayed(50 * kMs);
  held.reordered = true;
  FakeModel m({held});
  FaultChannel<int, 16> ch;
  ch.install(&m, 0);
  ch.offer(1, 0);
  ch.offer(2, 10 * kMs);
  EXPECT_EQ(drain(ch, 60 * kMs), (std::vector<int>{2, 1}));
  EXPECT_EQ(ch.stats().reordered, 1u);
}

TEST(FaultChannel, WhatTheModelDropsAtReleaseIsSkippedAndCounted) {
  FakeModel m({delayed(200 * kMs), delayed(200 * kMs)});
  m.outage_from = 150 * kMs;
  m.outage_to = 250 * kMs;
  FaultChannel<int, 16> ch;
  ch.install(&m, 0);
  ch.offer(1, 0);         // released at 200 ms: in the window
  ch.offer(2, 60 * kMs);  // 260 ms: after it
  std::int64_t r = 0;
  int v = 0;
  ASSERT_TRUE(ch.pop_due(300 * kMs, v, &r));
  EXPECT_EQ(v, 2);
  EXPECT_EQ(r, 260 * kMs);
  EXPECT_EQ(ch.stats().outage_dropped, 1u);
  EXPECT_EQ(ch.stats().delivered, 1u);
}

TEST(FaultChannel, OfferAndPopNeverAllocate) {
  ASSERT_TRUE(alloc::hook_installed());
  FakeModel m({twice(kMs), dropped(Fate::Drop::Lost)});
  FaultChannel<int, 16> faulty, clean;
  faulty.install(&m, 0);
  std::vector<int> out;
  out.reserve(256);
  alloc::ThreadAllocations allocations;
  for (int i = 0; i < 40; ++i) {
    faulty.offer(i, i * kMs);
    clean.offer(i, i * kMs);
    int v = 0;
    while (faulty.pop_due(i * kMs, v)) out.push_back(v);
    while (clean.pop_due(i * kMs, v)) out.push_back(v);
  }
  EXPECT_EQ(allocations.count(), 0u);
}

TEST(LinkFaults, EmptyIsTheProductsNone) {
  const LinkFaults none;
  EXPECT_FALSE(none.any());
  EXPECT_EQ(none.description, "none");
  EXPECT_EQ(none[Direction::Tx], nullptr);
  EXPECT_EQ(none[Direction::Rx], nullptr);
  FakeModel m({});
  LinkFaults rx_only;
  rx_only.model[static_cast<std::size_t>(Direction::Rx)] = &m;
  EXPECT_TRUE(rx_only.any());
  EXPECT_EQ(rx_only[Direction::Rx], &m);
  EXPECT_STREQ(to_string(Direction::Tx), "tx");
  EXPECT_STREQ(to_string(Direction::Rx), "rx");
}

TEST(LinkFaults, EveryCounterHasOneReportName) {
  wire::FaultStats s;
  s.offered = 1;
  s.delivered = 2;
  s.lost = 3;
  s.outage_dropped = 4;
  s.duplicated = 5;
  s.reordered = 6;
  s.overflow = 7;
  std::vector<std::pair<std::string, std::uint64_t>> seen;
  wire::for_each_counter(s, [&](const char* name, std::uint64_t v) { seen.emplace_back(name, v); });
  const std::vector<std::pair<std::string, std::uint64_t>> want = {
      {"offered", 1},    {"delivered", 2}, {"lost", 3},    {"outage_dropped", 4},
      {"duplicated", 5}, {"reordered", 6}, {"overflow", 7}};
  EXPECT_EQ(seen, want);
  // Every field of the struct is named (a new counter must be added to the list).
  static_assert(sizeof(wire::FaultStats) == 7 * sizeof(std::uint64_t));
}
