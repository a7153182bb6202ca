// Swept check: certified bounds between samples; the bullet does not pass through the wall.
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "test_oracles.hpp"
#include "vigil/watchdog/swept_check.hpp"

namespace vigil::watchdog {
namespace {

std::vector<PathPoint> line(Scalar xa, Scalar ya, Scalar xb, Scalar yb, int n) {
  std::vector<PathPoint> p(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const Scalar t = n > 1 ? static_cast<Scalar>(i) / (n - 1) : 0.0;
    p[static_cast<std::size_t>(i)].q_rad[0] = xa + t * (xb - xa);
    p[static_cast<std::size_t>(i)].q_rad[1] = ya + t * (yb - ya);
    p[static_cast<std::size_t>(i)].sigma = t;
  }
  return p;
}

TEST(SweptCheck, BulletThroughAThinWallIsCaught) {
  testing::WallOracle o;  // 1 mm wall at x = 0.5
  SweptChecker chk(o);
  SweptResult r;
  const auto path = line(0.2, 0.0, 0.8, 0.0, 2);  // both samples 0.3 m from the wall
  chk.check(path, r);
  ASSERT_TRUE(r.ok);
  EXPECT_GT(r.pairs[0].now_m, 0.25);
  EXPECT_EQ(r.first_violation_pair, 0);
  // The violation is reported no later than where the ball meets d_low before the wall.
  const Scalar sigma_contact = (0.5 - 0.01 - 0.02 - 0.2) / 0.6;
  EXPECT_LE(r.first_violation_sigma, sigma_contact + 1e-9);
  EXPECT_LT(r.pairs[0].min_bound_m, 0.02);
  // Sampled-only: both ends are far, it would have missed it.
  EXPECT_GT(std::min(o.wall(0.2), o.wall(0.8)), 0.25);
}

TEST(SweptCheck, BoundIsNeverAboveTheTrueClearanceOnRandomPaths) {
  testing::WallOracle o;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<Scalar> u(0.0, 1.0);
  int caught = 0, dangerous = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    SweptChecker chk(o);
    SweptResult r;
    const int n = 2 + static_cast<int>(u(rng) * 10);
    std::vector<PathPoint> path(static_cast<std::size_t>(n));
    Scalar x = u(rng), y = -0.9 + 0.2 * u(rng);
    for (int i = 0; i < n; ++i) {
      path[static_cast<std::size_t>(i)].q_rad[0] = x;
      path[static_cast<std::size_t>(i)].q_rad[1] = y;
      path[static_cast<std::size_t>(i)].sigma = i;
      x += 0.2 * (u(rng) - 0.5);
      y += 0.05 * (u(rng) - 0.5);
    }
    chk.check(path, r);
    ASSERT_TRUE(r.ok);
    // Dense truth along the polyline.
    Scalar true_min[2] = {1e9, 1e9};
    bool violates = false;
    const Scalar now0 = o.wall(path[0].q_rad[0]), now1 = path[0].q_rad[1] + 1.0 - o.r;
    for (int i = 0; i + 1 < n; ++i) {
      for (int k = 0; k <= 400; ++k) {
        const Scalar t = k / 400.0;
        const auto& a = path[static_cast<std::size_t>(i)].q_rad;
        const auto& b = path[static_cast<std::size_t>(i + 1)].q_rad;
        const Scalar d0 = o.wall(a[0] + t * (b[0] - a[0]));
        const Scalar d1 = a[1] + t * (b[1] - a[1]) + 1.0 - o.r;
        true_min[0] = std::min(true_min[0], d0);
        true_min[1] = std::min(true_min[1], d1);
        if ((d0 < 0.02 && d0 < now0 - 1.5e-3) || (d1 < 0.02 && d1 < now1 - 1.5e-3)) violates = true;
      }
    }
    EXPECT_LE(r.pairs[0].min_bound_m, true_min[0] + 1e-12) << trial;
    EXPECT_LE(r.pairs[1].min_bound_m, true_min[1] + 1e-12) << trial;
    if (violates) {
      ++dangerous;
      if (r.first_violation_pair >= 0) ++caught;
    }
  }
  EXPECT_GT(dangerous, 50);
  EXPECT_EQ(caught, dangerous);
}

TEST(SweptCheck, FarFromEverythingSkipsQueries) {
  testing::WallOracle o;
  o.x0 = 5.0;
  o.x1 = 5.001;
  o.floor_y = -10.0;
  SweptChecker chk(o);
  SweptResult r;
  const auto path = line(0.0, 0.0, 0.5, 0.0, 40);
  chk.check(path, r);
  ASSERT_TRUE(r.ok);
  EXPECT_EQ(r.first_violation_pair, -1);
  EXPECT_LE(r.queries, 2u);
  EXPECT_GE(r.pairs[0].min_bound_m, 0.05);
}

TEST(SweptCheck, MovingAwayFromInsideDLowIsNoViolation) {
  testing::WallOracle o;
  SweptChecker chk(o);
  SweptResult r;
  chk.check(line(0.475, 0.0, 0.3, 0.0, 8), r);  // starts 15 mm from the wall, leaves it
  ASSERT_TRUE(r.ok);
  EXPECT_LT(r.pairs[0].now_m, 0.02);
  EXPECT_EQ(r.first_violation_pair, -1);
}

// WallOracle: d_low 20 mm, ball clearance 0.49 - x. A pair just outside d_low (20.5 mm, less
// than closer_epsilon above it) that creeps 1 mm closer must report entering d_low, at the
// d_low crossing; the old tau = min(d_low, now - eps) waited for now - 1 mm, i.e. trailed
// every slow approach by eps and let it creep through d_low sample by sample.
TEST(SweptCheck, EnteringDLowIsAViolationEvenJustOutsideIt) {
  testing::WallOracle o;
  SweptChecker chk(o);
  SweptResult r;
  chk.check(line(0.4695, 0.0, 0.4705, 0.0, 6), r);  // 20.5 -> 19.5 mm
  ASSERT_TRUE(r.ok);
  EXPECT_GT(r.pairs[0].now_m, 0.020);
  ASSERT_EQ(r.first_violation_pair, 0);
  EXPECT_LE(r.first_violation_sigma, 0.5 + 1e-9);  // the crossing is half-way
  // Already inside d_low (15 mm): only getting closer by more than eps is a violation.
  SweptResult in;
  chk.check(line(0.475, 0.0, 0.4755, 0.0, 6), in);  // 15 -> 14.5 mm: noise
  ASSERT_TRUE(in.ok);
  EXPECT_EQ(in.first_violation_pair, -1);
  chk.check(line(0.475, 0.0, 0.478, 0.0, 6), in);  // 15 -> 12 mm: closer
  EXPECT_EQ(in.first_violation_pair, 0);
}

TEST(SweptCheck, FailedQueryIsReported) {
  testing::WallOracle o;
  o.fail = true;
  SweptChecker chk(o);
  SweptResult r;
  chk.check(line(0.0, 0.0, 0.1, 0.0, 4), r);
  EXPECT_FALSE(r.ok);
}

TEST(SweptCheck, ExhaustedBudgetIsUnprovenNotAViolation) {
  testing::WallOracle o;
  SweptConfig c;
  c.max_queries = 2;  // the two ends, then no budget left for the bisection
  SweptChecker chk(o, c);
  SweptResult r;
  chk.check(line(0.2, 0.0, 0.8, 0.0, 2), r);
  ASSERT_TRUE(r.ok);
  EXPECT_LE(r.queries, 2u);
  EXPECT_TRUE(r.budget_exhausted);
  // Both queried ends are 0.29 m clear: nothing says the wall is reached, only that the
  // budget could not prove it is not. Reported as its own cause, at the segment's start.
  EXPECT_EQ(r.first_violation_pair, -1);
  EXPECT_EQ(r.first_unproven_pair, 0);
  EXPECT_EQ(r.first_unproven_sigma, 0.0);
  EXPECT_EQ(r.pairs[0].sigma_violation, kNoViolation);
  EXPECT_EQ(r.pairs[0].sigma_unproven, 0.0);
  EXPECT_EQ(r.pairs[1].sigma_unproven, kNoViolation) << "the floor is far: proven clear";
  // With the default budget the same path is a predicted violation and nothing is unproven.
  SweptChecker full(o);
  full.check(line(0.2, 0.0, 0.8, 0.0, 2), r);
  EXPECT_FALSE(r.budget_exhausted);
  EXPECT_EQ(r.first_violation_pair, 0);
  EXPECT_EQ(r.first_unproven_pair, -1);
}

TEST(SweptCheck, QueriedSampleInsideDLowIsAViolationEvenOutOfBudget) {
  testing::WallOracle o;
  SweptConfig c;
  c.max_queries = 3;  // ends and the midpoint, which lies inside the wall
  SweptChecker chk(o, c);
  SweptResult r;
  chk.check(line(0.2, 0.0, 0.8, 0.0, 2), r);
  ASSERT_TRUE(r.ok);
  EXPECT_TRUE(r.budget_exhausted);
  EXPECT_EQ(r.first_violation_pair, 0);
  EXPECT_LT(r.pairs[0].min_sample_m, 0.0);
}

}  // namespace
}  // namespace vigil::watchdog
