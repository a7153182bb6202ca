// Constraint functions (eqs. 3-5) against hand-computed values.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "vigil/planner/constraints.hpp"

namespace vigil::planner {
namespace {

TEST(JointLimitFactor, Eq4HandValues) {
  // Range [-1, 3]: mid-range at 1 gives sin(pi/2) = 1.
  EXPECT_DOUBLE_EQ(joint_limit_factor(1.0, -1.0, 3.0, 1.0), 1.0);
  // A quarter of the range: sin(pi/4) = 0.70710678.
  EXPECT_NEAR(joint_limit_factor(0.0, -1.0, 3.0, 1.0), std::sqrt(0.5), 1e-15);
  // With gamma = 2: sin^2(pi/4) = 0.5; gamma = 0.5: 0.5^0.25.
  EXPECT_NEAR(joint_limit_factor(0.0, -1.0, 3.0, 2.0), 0.5, 1e-15);
  EXPECT_NEAR(joint_limit_factor(0.0, -1.0, 3.0, 0.5), std::pow(0.5, 0.25), 1e-15);
  // A sixth of the range: sin(pi/6) = 0.5.
  EXPECT_NEAR(joint_limit_factor(-1.0 + 4.0 / 6.0, -1.0, 3.0, 1.0), 0.5, 1e-12);
  // At and beyond the limits: 0.
  EXPECT_EQ(joint_limit_factor(-1.0, -1.0, 3.0, 1.0), 0.0);
  EXPECT_EQ(joint_limit_factor(3.0, -1.0, 3.0, 1.0), 0.0);
  EXPECT_EQ(joint_limit_factor(5.0, -1.0, 3.0, 1.0), 0.0);
  EXPECT_EQ(joint_limit_factor(std::nan(""), -1.0, 3.0, 1.0), 0.0);
  // Viper J2 (-190..45 deg) at -72.5 deg is mid-range.
  EXPECT_NEAR(joint_limit_factor(deg2rad(-72.5), deg2rad(-190), deg2rad(45), 1.0), 1.0, 1e-12);
}

TEST(ClearanceFactor, Eq5AtLowHighAndMidpoint) {
  const Scalar lo = 0.020;
  const Scalar hi = 0.050;
  EXPECT_EQ(clearance_factor(0.019, lo, hi, 1.0), 0.0);
  EXPECT_EQ(clearance_factor(-0.01, lo, hi, 1.0), 0.0);
  EXPECT_NEAR(clearance_factor(lo, lo, hi, 1.0), 0.0, 1e-15);
  EXPECT_DOUBLE_EQ(clearance_factor(hi, lo, hi, 1.0), 1.0);
  EXPECT_DOUBLE_EQ(clearance_factor(0.2, lo, hi, 1.0), 1.0);
  // Midpoint: sin(pi/4)^gamma.
  EXPECT_NEAR(clearance_factor(0.035, lo, hi, 1.0), std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(clearance_factor(0.035, lo, hi, 2.0), 0.5, 1e-12);
  EXPECT_NEAR(clearance_factor(0.035, lo, hi, 4.0), 0.25, 1e-12);
  EXPECT_NEAR(clearance_factor(0.035, lo, hi, 0.5), std::pow(0.5, 0.25), 1e-12);
  // A third of the way: sin(pi/6) = 0.5.
  EXPECT_NEAR(clearance_factor(0.030, lo, hi, 1.0), 0.5, 1e-12);
  // Monotone and continuous at d_high (the paper's literal "* pi" would drop to 0 there).
  Scalar prev = 0.0;
  for (Scalar d = lo; d <= hi + 1e-9; d += 1e-4) {
    const Scalar f = clearance_factor(d, lo, hi, 1.5);
    EXPECT_GE(f, prev - 1e-15);
    prev = f;
  }
  EXPECT_NEAR(clearance_factor(hi - 1e-9, lo, hi, 1.0), 1.0, 1e-12);
  // Degenerate d_high <= d_low: a step at d_low.
  EXPECT_EQ(clearance_factor(0.01, 0.02, 0.02, 1.0), 0.0);
  EXPECT_EQ(clearance_factor(0.02, 0.02, 0.02, 1.0), 1.0);
}

TEST(JointLimitConstraint, IsTheProductOverTheArmJoints) {
  ArmJoints lo{-1, -1, -1, -1, -1, -1};
  ArmJoints hi{1, 1, 1, 1, 1, 1};
  ArmJoints gamma{1, 1, 1, 1, 1, 2};
  JointLimitConstraint c(lo, hi, gamma);
  JointArray q{};
  EXPECT_DOUBLE_EQ(c.evaluate(q), 1.0);
  q[0] = -0.5;  // sin(pi/4)
  q[5] = 0.5;   // sin(3 pi / 4)^2 = 0.5
  EXPECT_NEAR(c.evaluate(q), std::sqrt(0.5) * 0.5, 1e-12);
  q[6] = 100.0;  // the table is not an arm joint
  EXPECT_NEAR(c.evaluate(q), std::sqrt(0.5) * 0.5, 1e-12);
  q[3] = 1.0;
  EXPECT_EQ(c.evaluate(q), 0.0);
}

/// Two pairs with distances q[0] and q[1] (m); fails when q[2] != 0.
class FakeDistances final : public DistanceProvider {
 public:
  FakeDistances() : pairs_{{"probe/table", 0.020, 0.050}, {"probe/link4", 0.005, 0.010}} {}
  [[nodiscard]] std::span<const Pair> pairs() const noexcept override { return pairs_; }
  [[nodiscard]] bool distances(const JointArray& q, std::span<Scalar> out) override {
    ++calls;
    if (q[2] != 0.0) return false;
    out[0] = q[0];
    out[1] = q[1];
    return true;
  }
  int calls = 0;

 private:
  std::vector<Pair> pairs_;
};

TEST(CollisionConstraint, ProductOrMinOverPairsAndFailSafe) {
  FakeDistances fake;
  CollisionConstraint prod(fake, 1.0, PairCombine::Product);
  CollisionConstraint worst(fake, 1.0, PairCombine::Min);
  JointArray q{};
  q[0] = 0.035;   // sqrt(0.5)
  q[1] = 0.0075;  // midpoint of pair 2: sqrt(0.5)
  EXPECT_NEAR(prod.evaluate(q), 0.5, 1e-12);
  EXPECT_NEAR(worst.evaluate(q), std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(prod.last_distances()[1], 0.0075, 1e-15);
  q[1] = 0.02;  // pair 2 fully satisfied
  EXPECT_NEAR(prod.evaluate(q), std::sqrt(0.5), 1e-12);
  q[0] = 0.019;  // below d_low of pair 1
  EXPECT_EQ(prod.evaluate(q), 0.0);
  EXPECT_EQ(worst.evaluate(q), 0.0);
  q[0] = 1.0;
  q[2] = 1.0;  // query fails: counts as a collision
  EXPECT_EQ(prod.evaluate(q), 0.0);
  EXPECT_TRUE(prod.expensive());
}

class ConstantConstraint final : public Constraint {
 public:
  explicit ConstantConstraint(Scalar v, int* calls = nullptr) : v_(v), calls_(calls) {}
  [[nodiscard]] const char* name() const noexcept override { return "constant"; }
  [[nodiscard]] Scalar evaluate(const JointArray&) override {
    if (calls_) ++*calls_;
    return v_;
  }

 private:
  Scalar v_;
  int* calls_;
};

TEST(ConstraintSet, MultipliesCheapFirstAndStopsEarly) {
  FakeDistances fake;
  ConstraintSet set;
  set.add(std::make_unique<CollisionConstraint>(fake, 1.0, PairCombine::Product));
  int cheap_calls = 0;
  set.add(std::make_unique<ConstantConstraint>(0.5, &cheap_calls));
  set.add(std::make_unique<ConstantConstraint>(0.8));
  ASSERT_EQ(set.size(), 3U);
  EXPECT_FALSE(set.at(0).expensive());
  EXPECT_FALSE(set.at(1).expensive());
  EXPECT_TRUE(set.at(2).expensive());
  JointArray q{};
  q[0] = 0.035;
  q[1] = 1.0;
  auto v = set.evaluate(q);
  EXPECT_TRUE(v.exact);
  EXPECT_NEAR(v.f, 0.5 * 0.8 * std::sqrt(0.5), 1e-12);  // eq. 3
  EXPECT_EQ(fake.calls, 1);
  // A pose that cannot beat 0.45 skips the distance query.
  auto skipped = set.evaluate(q, 0.45);
  EXPECT_FALSE(skipped.exact);
  EXPECT_LE(skipped.f, 0.45);
  EXPECT_EQ(fake.calls, 1);
  const auto factors = set.factors(q);
  ASSERT_EQ(factors.size(), 3U);
  EXPECT_NEAR(factors[0] * factors[1] * factors[2], v.f, 1e-15);
  // A zero factor zeroes f.
  set.add(std::make_unique<ConstantConstraint>(0.0));
  EXPECT_EQ(set.evaluate(q).f, 0.0);
}

}  // namespace
}  // namespace vigil::planner
