// Generated scale cells (scale_cell.hpp): deterministic, the counts asked for, obstacles out of
// every arm's reach, per-robot scenes that hold exactly the robot's pairs, errors named.
#include <gtest/gtest.h>

#include <limits>
#include <memory>
#include <random>
#include <set>
#include <utility>

#include "scale_cell.hpp"
#include "vigil/cell/cell_model.hpp"

namespace vigil::geometry::scale {
namespace {

const cell::CellModel& reference() {
  static const cell::CellModel c = [] {
    auto r = cell::load_cell(cell::reference_cell_dir());
    if (!r) ADD_FAILURE() << r.error().message;
    return r ? std::move(*r) : cell::CellModel{};
  }();
  return c;
}

std::vector<JointArray> random_q(const kinematics::Tree& tree, int n, unsigned seed) {
  return random_configurations(tree, n, seed);
}

TEST(ScaleCell, SameSpecSameCellAndTheCountsAskedFor) {
  for (std::size_t bodies : {25u, 100u, 400u}) {
    auto a = make_scale_cell(reference(), {bodies, 1, 1});
    auto b = make_scale_cell(reference(), {bodies, 1, 1});
    ASSERT_TRUE(a) << a.error();
    ASSERT_TRUE(b) << b.error();
    EXPECT_EQ(a->scene.body_count(), bodies);
    ASSERT_EQ(a->scene.pair_count(), b->scene.pair_count());
    for (std::size_t i = 0; i < a->scene.body_count(); ++i) {
      const auto& x = a->scene.body(static_cast<int>(i));
      const auto& y = b->scene.body(static_cast<int>(i));
      EXPECT_EQ(x.name, y.name);
      EXPECT_TRUE(x.T_link_body.isApprox(y.T_link_body, 0.0)) << x.name;
    }
    for (std::size_t p = 0; p < a->scene.pair_count(); ++p) {
      EXPECT_EQ(a->scene.pair(static_cast<int>(p)).body_a,
                b->scene.pair(static_cast<int>(p)).body_a);
      EXPECT_EQ(a->scene.pair(static_cast<int>(p)).body_b,
                b->scene.pair(static_cast<int>(p)).body_b);
    }
    auto other = make_scale_cell(reference(), {bodies, 1, 2});
    ASSERT_TRUE(other) << other.error();
    if (bodies > 25) {
      EXPECT_FALSE(
          other->scene.body(static_cast<int>(bodies - 1))
              .T_link_body.isApprox(a->scene.body(static_cast<int>(bodies - 1)).T_link_body, 1e-9))
          << "another seed places the obstacles elsewhere";
    }
  }
}

// Every generated obstacle stays clear of every arm at random configurations within the joint
// limits (the keep-out radius holds): each robot's own scene of the 4-robot, 400-body cell.
TEST(ScaleCell, ObstaclesOutOfReachOfEveryArm) {
  ClearanceRequest req;
  req.per_pair = true;
  req.skip_beyond = 0.02;  // exact only where the bounds come within 2 cm
  auto res = std::make_unique<ClearanceResult>();
  for (int r = 1; r <= kMaxScaleRobots; ++r) {
    auto c = make_scale_cell(reference(), {400, kMaxScaleRobots, 1}, r);
    ASSERT_TRUE(c) << c.error();
    std::size_t checked = 0;
    for (const JointArray& q : random_q(c->scene.tree(), 100, 5)) {
      c->scene.clearance(q, req, *res);
      for (std::size_t p = 0; p < c->scene.pair_count(); ++p) {
        const ScenePair& sp = c->scene.pair(static_cast<int>(p));
        if (c->scene.body(sp.body_b).name.rfind("gen/", 0) != 0) continue;
        ++checked;
        ASSERT_GT(res->pairs[p].distance, 0.02) << c->scene.pair_name(static_cast<int>(p));
      }
    }
    EXPECT_GT(checked, 100u * 3000u) << "robot " << r;
  }
}

// The per-robot scenes hold exactly the pairs with a moving body of their robot, together every
// pair of the whole cell, with the same thresholds and the same distances.
TEST(ScaleCell, RobotScenesHoldExactlyTheirPairs) {
  auto c = make_scale_cell(reference(), {100, 4, 1});
  ASSERT_TRUE(c) << c.error();
  ASSERT_TRUE(c->scene.set_link_pair_thresholds("probe", "table_top", 0.02, 0.05).ok());
  std::set<std::pair<int, int>> covered;
  const auto qs = random_q(c->scene.tree(), 20, 9);
  ClearanceRequest req;
  req.per_pair = true;
  auto full = std::make_unique<ClearanceResult>();
  auto part = std::make_unique<ClearanceResult>();
  for (int r = 1; r <= 4; ++r) {
    auto rc = make_scale_cell(reference(), {100, 4, 1}, r);
    ASSERT_TRUE(rc) << rc.error();
    Scene& s = rc->scene;
    ASSERT_EQ(s.body_count(), c->scene.body_count());
    if (r == 1) {
      ASSERT_TRUE(s.set_link_pair_thresholds("probe", "table_top", 0.02, 0.05).ok());
    }
    for (std::size_t p = 0; p < s.pair_count(); ++p) {
      const ScenePair& sp = s.pair(static_cast<int>(p));
      EXPECT_EQ(s.body(sp.body_a).name, c->scene.body(sp.body_a).name);
      const bool mine = (s.body(sp.body_a).moving && rc->robot_of_body[sp.body_a] == r) ||
                        (s.body(sp.body_b).moving && rc->robot_of_body[sp.body_b] == r);
      EXPECT_TRUE(mine) << s.pair_name(static_cast<int>(p));
      const int fp = c->scene.find_pair(sp.body_a, sp.body_b);
      ASSERT_GE(fp, 0) << s.pair_name(static_cast<int>(p));
      EXPECT_EQ(sp.d_low, c->scene.pair(fp).d_low);
      EXPECT_EQ(sp.d_high, c->scene.pair(fp).d_high);
      covered.emplace(sp.body_a, sp.body_b);
    }
    // Same geometry, same tree: the same distances as the whole scene, pair by pair.
    for (const JointArray& q : qs) {
      c->scene.clearance(q, req, *full);
      s.clearance(q, req, *part);
      for (std::size_t p = 0; p < s.pair_count(); ++p) {
        const ScenePair& sp = s.pair(static_cast<int>(p));
        const auto fp = static_cast<std::size_t>(c->scene.find_pair(sp.body_a, sp.body_b));
        // Warm starts differ (other queries before): both within GJK's relative tolerance.
        ASSERT_NEAR(part->pairs[p].distance, full->pairs[fp].distance,
                    1e-9 + 4e-6 * std::abs(full->pairs[fp].distance))
            << s.pair_name(static_cast<int>(p));
      }
    }
  }
  EXPECT_EQ(covered.size(), c->scene.pair_count()) << "every pair is some robot's";
}

// The scene's promises hold at scale against every pair computed exactly and cold: the minimum
// and its pair, exact below d_high, a lower bound otherwise, under_low exactly the pairs below
// d_low (the broadphase must not change what the scene reports).
TEST(ScaleCell, ClearanceMatchesEveryPairComputedExactly) {
  auto c = make_scale_cell(reference(), {400, 1, 3});
  ASSERT_TRUE(c) << c.error();
  Scene& s = c->scene;
  s.set_all_thresholds(0.01, 0.3);  // wide d_high: many exact pairs near the arm
  ClearanceRequest req;
  auto res = std::make_unique<ClearanceResult>();
  kinematics::LinkPoses P;
  std::size_t bounds = 0, exact = 0;
  for (const JointArray& q : random_q(s.tree(), 60, 17)) {
    s.clearance(q, req, *res);
    s.tree().forward(q, P);
    Scalar best = std::numeric_limits<Scalar>::infinity();
    std::vector<Scalar> truth(s.pair_count());
    std::set<int> under(res->under_low.begin(), res->under_low.end());
    for (std::size_t p = 0; p < s.pair_count(); ++p) {
      const ScenePair& sp = s.pair(static_cast<int>(p));
      const SceneBody& a = s.body(sp.body_a);
      const SceneBody& b = s.body(sp.body_b);
      DistanceResult r;
      distance(a.shape, P[static_cast<std::size_t>(a.link)] * a.T_link_body, b.shape,
               P[static_cast<std::size_t>(b.link)] * b.T_link_body, {}, r);
      truth[p] = counts_as_collision(r.status) ? std::min(r.distance, 0.0) : r.distance;
      best = std::min(best, truth[p]);
      const Scalar tol = 1e-9 + 2e-6 * std::abs(truth[p]);
      const PairDistance& pd = res->pairs[p];
      // Exact below d_high, but for overlapping pairs that cannot be the deepest: those keep
      // status Overlap and a lower bound (the default request computes no depth for them).
      if (truth[p] < sp.d_high && !(pd.status == DistanceStatus::Overlap && truth[p] < 0.0)) {
        ASSERT_TRUE(pd.exact) << s.pair_name(static_cast<int>(p));
      }
      if (pd.exact) {
        ASSERT_NEAR(pd.distance, truth[p], tol) << s.pair_name(static_cast<int>(p));
        ++exact;
      } else {
        ASSERT_LE(pd.distance, truth[p] + tol) << s.pair_name(static_cast<int>(p));
        ++bounds;
      }
      ASSERT_EQ(under.count(static_cast<int>(p)) == 1, truth[p] < sp.d_low)
          << s.pair_name(static_cast<int>(p));
    }
    ASSERT_NEAR(res->min_distance, best, 1e-9 + 2e-6 * std::abs(best));
    ASSERT_NEAR(truth[static_cast<std::size_t>(res->closest_pair)], best,
                2e-9 + 4e-6 * std::abs(best));
  }
  EXPECT_GT(bounds, 60u * 4000u) << "most pairs are culled";
  EXPECT_GT(exact, 60u * 5u);
}

// World-fixed bodies are placed again only when their link's pose changes: a query at other
// link poses (the world frame moved) reports what a scene that never saw the first poses reports.
TEST(ScaleCell, FixedBodiesFollowTheirLinkPose) {
  auto c = make_scale_cell(reference(), {100, 1, 4});
  ASSERT_TRUE(c) << c.error();
  const Scene fresh = c->scene;  // no query yet
  kinematics::LinkPoses P, moved;
  c->scene.tree().forward(reference().home, P);
  moved = P;
  Iso3 shift = Iso3::Identity();
  shift.translation() = Vec3(0.7, -0.2, 0.0);
  for (std::size_t l = 0; l < c->cell.links.size(); ++l)
    moved[l] = shift * P[l];  // world moved under the cell
  moved[1] = P[1];            // ... but not the pedestal: its pairs change
  ClearanceRequest req;
  auto a = std::make_unique<ClearanceResult>();
  auto b = std::make_unique<ClearanceResult>();
  for (const auto* poses : {&P, &moved, &P}) {
    Scene other = fresh;
    c->scene.reset_warm_starts();  // both cold: the same work, bit for bit
    c->scene.clearance_at(*poses, req, *a);
    other.clearance_at(*poses, req, *b);
    ASSERT_EQ(a->closest_pair, b->closest_pair);
    ASSERT_EQ(a->min_distance, b->min_distance);
    ASSERT_EQ(a->exact_queries, b->exact_queries);
    for (std::size_t p = 0; p < c->scene.pair_count(); ++p) {
      ASSERT_EQ(a->pairs[p].distance, b->pairs[p].distance)
          << c->scene.pair_name(static_cast<int>(p));
      ASSERT_EQ(a->pairs[p].status, b->pairs[p].status) << c->scene.pair_name(static_cast<int>(p));
    }
  }
  EXPECT_NE(a->pairs[0].distance, 0.0);
}

TEST(ScaleCell, ErrorsNameTheLimit) {
  auto none = make_scale_cell(reference(), {100, 0, 1});
  ASSERT_FALSE(none);
  EXPECT_NE(none.error().find("robots 0"), std::string::npos) << none.error();
  auto five = make_scale_cell(reference(), {100, kMaxScaleRobots + 1, 1});
  ASSERT_FALSE(five);
  auto few = make_scale_cell(reference(), {10, 1, 1});
  ASSERT_FALSE(few);
  EXPECT_NE(few.error().find("reference cell alone has 23"), std::string::npos) << few.error();
  auto many = make_scale_cell(reference(), {kMaxBodies + 1, 1, 1});
  ASSERT_FALSE(many);
  EXPECT_NE(many.error().find("kMaxBodies"), std::string::npos) << many.error();
  // Four arms among 400 bodies in ONE scene need about 16000 pairs; each robot's own fits.
  auto over = make_scale_cell(reference(), {400, 4, 1});
  ASSERT_FALSE(over);
  EXPECT_NE(over.error().find("kMaxPairs"), std::string::npos) << over.error();
  auto own = make_scale_cell(reference(), {400, 4, 1}, 2);
  ASSERT_TRUE(own) << own.error();
  auto bad = make_scale_cell(reference(), {400, 2, 1}, 3);
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.error().find("robot 3"), std::string::npos) << bad.error();
}

}  // namespace
}  // namespace vigil::geometry::scale
