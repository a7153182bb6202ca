// SplitMix64 (the one seedable generator) and monotonic_ns (the one clock read).
#include <gtest/gtest.h>

#include <cstdint>

#include "vigil/core/clock.hpp"
#include "vigil/core/random.hpp"

namespace {

using vigil::SplitMix64;

TEST(SplitMix64, MatchesTheReferenceSequence) {
  // First outputs of splitmix64 seeded with 1234567 (the reference implementation by Vigna,
  // prng.di.unimi.it/splitmix64.c).
  SplitMix64 r(1234567);
  EXPECT_EQ(r.next(), 6457827717110365317ULL);
  EXPECT_EQ(r.next(), 3203168211198807973ULL);
  EXPECT_EQ(r.next(), 9817491932198370423ULL);
}

TEST(SplitMix64, SameSeedSameSequenceOtherSeedOther) {
  SplitMix64 a(42), b(42), c(43);
  bool differs = false;
  for (int i = 0; i < 100; ++i) {
    const std::uint64_t x = a.next();
    EXPECT_EQ(x, b.next());
    differs = differs || x != c.next();
  }
  EXPECT_TRUE(differs);
}

TEST(SplitMix64, UniformStaysInTheUnitInterval) {
  SplitMix64 r(7);
  double sum = 0.0;
  for (int i = 0; i < 10000; ++i) {
    const double u = r.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
  }
  EXPECT_NEAR(sum / 10000.0, 0.5, 0.02);
}

TEST(MonotonicClock, NeverGoesBackwards) {
  std::int64_t last = vigil::monotonic_ns();
  EXPECT_GT(last, 0);
  for (int i = 0; i < 1000; ++i) {
    const std::int64_t now = vigil::monotonic_ns();
    ASSERT_GE(now, last);
    last = now;
  }
}

}  // namespace
