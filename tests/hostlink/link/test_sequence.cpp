// Sequence filtering and the listener ring.
#include <gtest/gtest.h>

#include <thread>

#include "vigil/wire/sequence.hpp"
#include "vigil/wire/spsc_ring.hpp"

using namespace vigil::wire;

TEST(SequenceFilter, AcceptsNewerDropsDuplicatesAndStaleCountsGaps) {
  SequenceFilter f;
  std::uint32_t gap = 0;
  bool nw = false;
  EXPECT_EQ(f.check(7, 100, gap, nw), SeqVerdict::Accept);
  EXPECT_EQ(gap, 0u) << "the first sample of a writer is no gap";
  EXPECT_FALSE(nw);
  EXPECT_EQ(f.check(7, 101, gap, nw), SeqVerdict::Accept);
  EXPECT_EQ(f.check(7, 101, gap, nw), SeqVerdict::Duplicate);
  EXPECT_EQ(f.check(7, 104, gap, nw), SeqVerdict::Accept);
  EXPECT_EQ(gap, 2u);
  EXPECT_EQ(f.check(7, 103, gap, nw), SeqVerdict::Stale) << "a reordered sample arriving late";
  EXPECT_EQ(f.check(7, 50, gap, nw), SeqVerdict::Stale);
  EXPECT_EQ(f.last(), 104u);
}

TEST(SequenceFilter, ANewWriterStartsANewSequence) {
  SequenceFilter f;
  std::uint32_t gap = 0;
  bool nw = false;
  ASSERT_EQ(f.check(1, 500, gap, nw), SeqVerdict::Accept);
  EXPECT_EQ(f.check(2, 1, gap, nw), SeqVerdict::Accept) << "restarted process";
  EXPECT_TRUE(nw);
  EXPECT_EQ(f.check(2, 2, gap, nw), SeqVerdict::Accept);
  EXPECT_FALSE(nw);
}

// A forged 0xFFFFFFFE after 3 must not count four billion lost samples: an implausible step
// is rejected and the good sequence goes on; a reset (a new binding) starts afresh.
TEST(SequenceFilter, AnImplausibleJumpIsRejectedAndTheSequenceGoesOn) {
  SequenceFilter f;
  std::uint32_t gap = 0;
  bool nw = false;
  EXPECT_EQ(f.check(1, 3, gap, nw), SeqVerdict::Accept);
  EXPECT_EQ(f.check(1, 0xFFFFFFFEu, gap, nw), SeqVerdict::Jump);
  EXPECT_EQ(f.last(), 3u);
  EXPECT_EQ(f.check(1, 3 + vigil::kMaxSequenceStep + 1, gap, nw), SeqVerdict::Jump);
  EXPECT_EQ(f.check(1, 3 + vigil::kMaxSequenceStep, gap, nw), SeqVerdict::Accept);
  EXPECT_EQ(gap, vigil::kMaxSequenceStep - 1);
  f.reset();
  EXPECT_EQ(f.check(1, 0xFFFFFFFEu, gap, nw), SeqVerdict::Accept);
  EXPECT_FALSE(nw);
  EXPECT_EQ(gap, 0u);
}

TEST(SpscRing, FifoAndFull) {
  SpscRing<int, 4> r;
  for (int i = 0; i < 4; ++i) ASSERT_TRUE(r.push(i));
  EXPECT_FALSE(r.push(4));
  int v = -1;
  for (int i = 0; i < 4; ++i) {
    ASSERT_TRUE(r.pop(v));
    EXPECT_EQ(v, i);
  }
  EXPECT_FALSE(r.pop(v));
}

TEST(SpscRing, ConcurrentProducerAndConsumerLoseNothingInOrder) {
  SpscRing<std::uint64_t, 64> r;
  constexpr std::uint64_t n = 20'000;
  std::thread producer([&] {
    for (std::uint64_t i = 1; i <= n;) {
      if (r.push(i)) ++i;
    }
  });
  std::uint64_t expect = 1, v = 0;
  while (expect <= n) {
    if (r.pop(v)) {
      ASSERT_EQ(v, expect);
      ++expect;
    }
  }
  producer.join();
}
