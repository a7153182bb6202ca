// The swept check's per-pair motion bound on the reference cell: only joints on the tree path
// between the two bodies count, and the bound over-approximates the true clearance change.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <memory>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "vigil/cell/cell_model.hpp"
#include "vigil/cell/scene_from_cell.hpp"
#include "vigil/geometry/scene.hpp"
#include "vigil/watchdog/scene_oracle.hpp"
#include "vigil/watchdog/swept_check.hpp"

namespace vigil::watchdog {
namespace {

struct Cell {
  cell::CellModel model;
  std::unique_ptr<geometry::Scene> scene;
  Cell() {
    auto c = cell::load_cell(cell::reference_cell_dir());
    if (!c) ADD_FAILURE() << c.error().message;
    model = std::move(c.value());
    scene = std::make_unique<geometry::Scene>(std::move(cell::scene_from_cell(model).value()));
  }
};

Cell& ref() {
  static Cell c;
  return c;
}

int pair_of(const geometry::Scene& s, const std::string& a, const std::string& b) {
  for (std::size_t p = 0; p < s.pair_count(); ++p) {
    const geometry::ScenePair& sp = s.pair(static_cast<int>(p));
    const std::string na = s.body(sp.body_a).name, nb = s.body(sp.body_b).name;
    if ((na == a && nb == b) || (na == b && nb == a)) return static_cast<int>(p);
  }
  return -1;
}

/// Exact clearance of every pair at q.
std::vector<Scalar> clearances(geometry::Scene& s, const JointArray& q) {
  geometry::ClearanceRequest req;
  req.per_pair = true;
  geometry::ClearanceResult res;
  s.clearance(q, req, res);
  std::vector<Scalar> d(s.pair_count());
  for (std::size_t p = 0; p < d.size(); ++p) d[p] = res.pairs[p].distance;
  return d;
}

/// Joint limits of the tree (a continuous joint: +-pi), rad.
void joint_limits(const kinematics::Tree& tree, JointArray& lo, JointArray& hi) {
  for (const auto& tj : tree.joints) {
    if (tj.q_index < 0) continue;
    const auto qi = static_cast<std::size_t>(tj.q_index);
    lo[qi] = std::isfinite(tj.lower) ? tj.lower : -kPi;
    hi[qi] = std::isfinite(tj.upper) ? tj.upper : kPi;
  }
}

Scalar bound(const JointArray& coef, const JointArray& a, const JointArray& b) {
  Scalar m = 0.0;
  for (std::size_t j = 0; j < kMaxJoints; ++j) m += coef[j] * std::abs(b[j] - a[j]);
  return m;
}

// The case that made the bound per-path: a J2 jog moves upper_arm (link2) and forearm (link4)
// rigidly together, so it cannot change their distance; the old bound r(A) + r(B) counted J1 and J2
// for both bodies and spent the whole query budget proving that pair clear.
TEST(MotionBound, JointsUpstreamOfBothBodiesDoNotCount) {
  geometry::Scene& s = *ref().scene;
  const int p = pair_of(s, "link2/upper_arm", "link4/forearm");
  ASSERT_GE(p, 0);
  const geometry::ScenePair& sp = s.pair(p);
  const JointArray coef = pair_motion_coefficients(s, sp.body_a, sp.body_b);
  EXPECT_EQ(coef[0], 0.0) << "J1 is upstream of both bodies";
  EXPECT_EQ(coef[1], 0.0) << "J2 is upstream of both bodies (link2 is its child)";
  EXPECT_GT(coef[2], 0.0) << "J3 lies between them";
  EXPECT_EQ(coef[6], 0.0) << "the rotary table is on another branch";
  // The oracle hands the checker the same coefficients.
  SceneOracle oracle(s);
  JointArray via_oracle{};
  oracle.sweep_coefficients(static_cast<std::size_t>(p), via_oracle);
  for (std::size_t j = 0; j < kMaxJoints; ++j) EXPECT_EQ(via_oracle[j], coef[j]) << j;
  // And the truth agrees: a 0.6 rad J2 jog leaves the pair's clearance where it was.
  JointArray q0 = ref().model.home;
  JointArray q1 = q0;
  q1[1] += 0.6;
  const auto d0 = clearances(s, q0), d1 = clearances(s, q1);
  EXPECT_NEAR(d0[static_cast<std::size_t>(p)], d1[static_cast<std::size_t>(p)], 1e-6);
  EXPECT_EQ(bound(coef, q0, q1), 0.0);
}

TEST(MotionBound, ArmToWorldAndTablePairsCountTheirWholeChains) {
  geometry::Scene& s = *ref().scene;
  const auto reach = body_reach(s);
  for (std::size_t p = 0; p < s.pair_count(); ++p) {
    const geometry::ScenePair& sp = s.pair(static_cast<int>(p));
    if (sp.link_a != 0 && sp.link_b != 0) continue;  // one body fixed to the world
    const JointArray coef = pair_motion_coefficients(s, sp.body_a, sp.body_b);
    for (std::size_t j = 0; j < kMaxJoints; ++j)
      EXPECT_EQ(coef[j], reach[sp.body_a][j] + reach[sp.body_b][j])
          << s.pair_name(static_cast<int>(p)) << " j" << j;
  }
}

// Soundness: over seeded random joint segments (all joints, or a few), the clearance of every
// separated pair at any point of the segment differs from its start value by at most the bound.
TEST(MotionBound, OverApproximatesTheTrueClearanceChangeOnRandomSegments) {
  geometry::Scene& s = *ref().scene;
  const kinematics::Tree& tree = s.tree();
  std::vector<JointArray> coef(s.pair_count());
  for (std::size_t p = 0; p < s.pair_count(); ++p)
    coef[p] = pair_motion_coefficients(s, s.pair(static_cast<int>(p)).body_a,
                                       s.pair(static_cast<int>(p)).body_b);
  JointArray lo{}, hi{};
  joint_limits(tree, lo, hi);
  std::mt19937_64 rng(16);
  std::uniform_real_distribution<Scalar> u(0.0, 1.0);
  std::size_t checks = 0, tight = 0;
  for (int trial = 0; trial < 600; ++trial) {
    JointArray a{}, b{};
    const bool few = trial % 2 == 1;  // every other segment moves only one or two joints
    const std::size_t j1 = static_cast<std::size_t>(trial) % tree.dof,
                      j2 = (j1 + 1 + static_cast<std::size_t>(trial / 7)) % tree.dof;
    for (std::size_t j = 0; j < tree.dof; ++j) {
      a[j] = lo[j] + (hi[j] - lo[j]) * u(rng);
      const bool moves = !few || j == j1 || (trial % 4 == 1 && j == j2);
      b[j] = moves ? std::clamp(a[j] + (u(rng) - 0.5), lo[j], hi[j]) : a[j];
    }
    const auto d0 = clearances(s, a);
    for (const Scalar t : {0.25, 0.5, 1.0}) {
      JointArray q{};
      for (std::size_t j = 0; j < kMaxJoints; ++j) q[j] = a[j] + t * (b[j] - a[j]);
      const auto d = clearances(s, q);
      for (std::size_t p = 0; p < s.pair_count(); ++p) {
        // Separated ends only: the swept check relies on the bound there (an end below tau is a
        // violation whatever the bound), and deep penetration depths are EPA estimates. 1e-5 m
        // below: the distance tolerance of GJK with warm starts.
        if (!std::isfinite(d0[p]) || !std::isfinite(d[p]) || d0[p] < 0.0 || d[p] < 0.0) continue;
        const Scalar change = std::abs(d[p] - d0[p]);
        const Scalar m = bound(coef[p], a, q);
        ASSERT_LE(change, m + 1e-5) << s.pair_name(static_cast<int>(p)) << " trial " << trial
                                    << " t " << t << " d0 " << d0[p] << " d " << d[p];
        ++checks;
        if (m > 1e-3 && change > 0.25 * m) ++tight;
      }
    }
  }
  EXPECT_GT(checks, 10000u);
  EXPECT_GT(tight, 0u) << "the test never came near the bound";
  std::printf("motion bound: %zu checks, %zu within 4x of the bound\n", checks, tight);
}

/// The whole-scene oracle for every query (the swept check before it asked for single pairs).
class WholeSceneOracle final : public ClearanceOracle {
 public:
  explicit WholeSceneOracle(SceneOracle& o) : o_(o) {}
  std::size_t pair_count() const noexcept override { return o_.pair_count(); }
  Scalar d_low(std::size_t p) const noexcept override { return o_.d_low(p); }
  Scalar d_high(std::size_t p) const noexcept override { return o_.d_high(p); }
  const char* pair_name(std::size_t p) const noexcept override { return o_.pair_name(p); }
  bool query(const JointArray& q, std::span<Scalar> out) noexcept override {
    return o_.query(q, out);
  }
  void sweep_coefficients(std::size_t p, JointArray& c) const noexcept override {
    o_.sweep_coefficients(p, c);
  }

 private:
  SceneOracle& o_;
};

// Pair-wise queries, carried bounds and the stop after the first violation are shortcuts: on
// random paths through the reference cell, checked against a dense exact truth (64 poses per
// segment, every pair), the first reported violation or unproven segment never comes after the
// first pose where a pair truly falls below its level tau (d_low, or now - eps inside d_low).
TEST(SweptCheckScene, PairQueriesNeverReportTheFirstViolationLate) {
  geometry::Scene scene = *ref().scene;  // own warm starts
  geometry::Scene truth = *ref().scene;
  scene.set_all_thresholds(0.005, 0.025);
  truth.set_all_thresholds(0.005, 0.025);
  SceneOracle oracle(scene);
  WholeSceneOracle whole(oracle);
  SweptConfig cfg;
  cfg.max_queries = 100000;  // no budget limit: violations only
  cfg.sample_band_m = 0.003;
  cfg.stop_after_violation = true;
  SweptChecker fast(oracle, cfg);
  SweptConfig full_cfg = cfg;
  full_cfg.stop_after_violation = false;
  SweptChecker reference(whole, full_cfg);
  const kinematics::Tree& tree = scene.tree();
  JointArray lo{}, hi{};
  joint_limits(tree, lo, hi);
  std::mt19937_64 rng(15);
  std::uniform_real_distribution<Scalar> u(0.0, 1.0);
  constexpr Scalar kEps = 1e-3;
  std::size_t violating = 0, clear = 0, same_first = 0;
  auto res = std::make_unique<SweptResult>();
  auto ref_res = std::make_unique<SweptResult>();
  for (int trial = 0; trial < 160; ++trial) {
    std::vector<PathPoint> path(8);
    JointArray step{};
    for (std::size_t j = 0; j < tree.dof; ++j) {
      path[0].q_rad[j] = lo[j] + (hi[j] - lo[j]) * u(rng);
      step[j] = (u(rng) - 0.5) * (trial % 2 == 0 ? 0.15 : 0.05);
    }
    for (std::size_t i = 1; i < path.size(); ++i) {
      for (std::size_t j = 0; j < kMaxJoints; ++j)
        path[i].q_rad[j] = std::clamp(path[i - 1].q_rad[j] + step[j], lo[j], hi[j]);
      path[i].sigma = static_cast<Scalar>(i);
    }
    const auto d0 = clearances(truth, path[0].q_rad);
    // The first pose (dense) where a pair is truly below its tau.
    Scalar first_truth = kNoViolation;
    for (std::size_t i = 1; i < path.size() && first_truth == kNoViolation; ++i) {
      for (int k = 1; k <= 64 && first_truth == kNoViolation; ++k) {
        const Scalar t = k / 64.0;
        JointArray q{};
        for (std::size_t j = 0; j < kMaxJoints; ++j)
          q[j] = path[i - 1].q_rad[j] + t * (path[i].q_rad[j] - path[i - 1].q_rad[j]);
        const auto d = clearances(truth, q);
        for (std::size_t p = 0; p < d.size(); ++p) {
          const Scalar tau = d0[p] >= 0.005 ? 0.005 : d0[p] - kEps;
          if (d[p] < tau - 1e-6) first_truth = path[i - 1].sigma + t;
        }
      }
    }
    fast.check(path, *res);
    reference.check(path, *ref_res);
    ASSERT_TRUE(res->ok);
    const Scalar reported = std::min(res->first_violation_sigma, res->first_unproven_sigma);
    const Scalar ref_reported =
        std::min(ref_res->first_violation_sigma, ref_res->first_unproven_sigma);
    if (first_truth < kNoViolation) {
      ++violating;
      ASSERT_LE(reported, first_truth)
          << "trial " << trial << ": the pair-wise sweep reported the first violation late";
    } else {
      ++clear;
    }
    if (reported == ref_reported) ++same_first;
    // Both ways certify the same kind of answer: a violation where the whole-scene sweep sees one.
    EXPECT_EQ(reported < kNoViolation, ref_reported < kNoViolation) << "trial " << trial;
  }
  EXPECT_GT(violating, 20u);
  EXPECT_GT(clear, 20u);
  std::printf(
      "pair-wise sweep: %zu paths with a violation, %zu clear, first report equal to the "
      "whole-scene sweep in %zu\n",
      violating, clear, same_first);
}

// query_pairs (the sweep's pair-wise query) keeps the whole-scene query's rule: exact below
// d_high, a proven lower bound above.
TEST(SceneOracle, PairQueriesAreExactBelowDHighAndLowerBoundsAbove) {
  geometry::Scene scene = *ref().scene;
  geometry::Scene truth = *ref().scene;
  scene.set_all_thresholds(0.005, 0.025);
  SceneOracle oracle(scene);
  JointArray lo{}, hi{};
  joint_limits(scene.tree(), lo, hi);
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<Scalar> u(0.0, 1.0);
  std::array<bool, kMaxPairs> wanted{};
  std::vector<Scalar> got(scene.pair_count());
  std::size_t exact = 0, bounds = 0;
  for (int trial = 0; trial < 300; ++trial) {
    JointArray q{};
    for (std::size_t j = 0; j < scene.tree().dof; ++j) q[j] = lo[j] + (hi[j] - lo[j]) * u(rng);
    for (std::size_t p = 0; p < scene.pair_count(); ++p)
      wanted[p] = (p + static_cast<std::size_t>(trial)) % 3 != 0;
    ASSERT_TRUE(
        oracle.query_pairs(q, std::span<const bool>(wanted.data(), scene.pair_count()), got));
    const auto d = clearances(truth, q);
    for (std::size_t p = 0; p < scene.pair_count(); ++p) {
      if (!wanted[p] || d[p] < 0.0)
        continue;  // overlaps: EPA depths, compared in the geometry tests
      ASSERT_LE(got[p], d[p] + 1e-6) << scene.pair_name(static_cast<int>(p)) << " trial " << trial;
      if (d[p] < 0.025) {
        ASSERT_NEAR(got[p], d[p], 1e-6)
            << scene.pair_name(static_cast<int>(p)) << " trial " << trial;
        ++exact;
      } else {
        ASSERT_GE(got[p], 0.025 - 1e-9)
            << scene.pair_name(static_cast<int>(p)) << " trial " << trial;
        ++bounds;
      }
    }
  }
  EXPECT_GT(exact, 100u);
  EXPECT_GT(bounds, 1000u);
}

}  // namespace
}  // namespace vigil::watchdog
