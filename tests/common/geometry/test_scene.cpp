// Scene clearance: pair list, culling vs brute force, thresholds, fail safe, no heap; the
// reference cell against FCL.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <random>
#include <set>

#include "fcl_oracle.hpp"
#include "test_support.hpp"
#include "vigil/cell/cell_model.hpp"
#include "vigil/cell/scene_from_cell.hpp"
#include "vigil/geometry/scene.hpp"
#include "vigil/geometry/start_pose.hpp"
#include "vigil/harness/alloc_counter.hpp"

namespace vigil::geometry {
namespace {

using kinematics::JointType;
using kinematics::TreeJoint;

Iso3 at(const Vec3& p) {
  Iso3 T = Iso3::Identity();
  T.translation() = p;
  return T;
}

// world(0) -> l1 (revolute z) -> l2 (revolute y at 0.5 m) -> tool (fixed), obstacle (fixed on
// world), post (fixed on obstacle).
cell::CellModel toy_cell() {
  cell::CellModel c;
  c.name = "toy";
  auto add = [&](JointType t, int parent, int child, int q, const Iso3& T, const Vec3& axis) {
    TreeJoint j;
    j.type = t;
    j.parent_link = static_cast<std::int16_t>(parent);
    j.child_link = static_cast<std::int16_t>(child);
    j.q_index = static_cast<std::int16_t>(q);
    j.T_parent_joint = T;
    j.axis = axis;
    j.lower = -kPi;
    j.upper = kPi;
    (void)c.tree.joints.push_back(j);
  };
  add(JointType::Revolute, 0, 1, 0, at(Vec3(0, 0, 0.2)), Vec3::UnitZ());
  add(JointType::Revolute, 1, 2, 1, at(Vec3(0, 0, 0.5)), Vec3::UnitY());
  add(JointType::Fixed, 2, 3, -1, at(Vec3(0.6, 0, 0)), Vec3::UnitZ());
  add(JointType::Fixed, 0, 4, -1, at(Vec3(0.8, 0.0, 0.3)), Vec3::UnitZ());
  add(JointType::Fixed, 4, 5, -1, at(Vec3(0.0, 0.5, 0.0)), Vec3::UnitZ());
  c.tree.link_count = 6;
  c.tree.dof = 2;
  c.links.resize(6);
  const char* names[] = {"world", "l1", "l2", "tool", "obstacle", "post"};
  for (int i = 0; i < 6; ++i) c.links[static_cast<std::size_t>(i)].name = names[i];
  auto shape = [](cell::ShapeKind k, const Iso3& T, Scalar r, Scalar len, const Vec3& size) {
    cell::ShapeSpec s;
    s.kind = k;
    s.T_link_shape = T;
    s.radius = r;
    s.length = len;
    s.size = size;
    return s;
  };
  c.links[1].collision.push_back(
      shape(cell::ShapeKind::Cylinder, at(Vec3(0, 0, 0.25)), 0.08, 0.5, Vec3::Zero()));
  c.links[2].collision.push_back(
      shape(cell::ShapeKind::Box, at(Vec3(0.3, 0, 0)), 0, 0, Vec3(0.6, 0.1, 0.1)));
  c.links[2].collision.push_back(
      shape(cell::ShapeKind::Sphere, at(Vec3(0.6, 0, 0)), 0.06, 0, Vec3::Zero()));
  c.links[3].collision.push_back(
      shape(cell::ShapeKind::Cylinder, at(Vec3(0.05, 0, 0)), 0.03, 0.1, Vec3::Zero()));
  c.links[4].collision.push_back(
      shape(cell::ShapeKind::Box, Iso3::Identity(), 0, 0, Vec3(0.2, 0.2, 0.6)));
  c.links[5].collision.push_back(
      shape(cell::ShapeKind::Cylinder, Iso3::Identity(), 0.1, 0.4, Vec3::Zero()));
  c.disabled_pairs.emplace_back(3, 1);  // tool vs l1, as an SRDF would
  return c;
}

// Brute force: exact distance of every pair.
std::vector<DistanceResult> brute_force(const Scene& s, const kinematics::LinkPoses& P) {
  std::vector<DistanceResult> out;
  for (const auto& p : s.pairs()) {
    const auto& a = s.body(p.body_a);
    const auto& b = s.body(p.body_b);
    DistanceResult r;
    distance(a.shape, P[static_cast<std::size_t>(a.link)] * a.T_link_body, b.shape,
             P[static_cast<std::size_t>(b.link)] * b.T_link_body, {}, r);
    out.push_back(r);
  }
  return out;
}

TEST(SceneBuild, PairListSkipsSameLinkAdjacentDisabledAndRigid) {
  auto scene = cell::scene_from_cell(toy_cell());
  ASSERT_TRUE(scene) << scene.error().message;
  EXPECT_EQ(scene->body_count(), 6u);
  std::set<std::pair<int, int>> links;
  for (const auto& p : scene->pairs()) {
    links.emplace(std::min(p.link_a, p.link_b), std::max(p.link_a, p.link_b));
    EXPECT_NE(p.link_a, p.link_b);
  }
  EXPECT_FALSE(links.count({1, 2})) << "adjacent";
  EXPECT_FALSE(links.count({1, 3})) << "SRDF-disabled";
  EXPECT_FALSE(links.count({2, 3})) << "rigidly connected (fixed joint)";
  EXPECT_FALSE(links.count({4, 5})) << "both fixed to the world";
  EXPECT_TRUE(links.count({1, 4}));
  EXPECT_TRUE(links.count({2, 4}));
  EXPECT_TRUE(links.count({3, 5}));
  EXPECT_TRUE(links.count({3, 4}));
  // Swept-check data: bounding sphere in the link frame encloses the body.
  for (const auto& b : scene->bodies()) {
    for (const Vec3& c : b.shape.core_points(64)) {
      const Vec3 p = b.T_link_body * c;
      EXPECT_LE((p - b.sphere_link.centre).norm(),
                b.sphere_link.radius - b.shape.inflation() + 1e-12);
    }
  }
  EXPECT_FALSE(scene->body(0).moving == false);
  EXPECT_FALSE(scene->body(4).moving);
}

TEST(SceneQuery, MatchesBruteForceAndKeepsItsPromises) {
  auto scene = cell::scene_from_cell(toy_cell());
  ASSERT_TRUE(scene);
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<Scalar> u(-kPi, kPi);
  ClearanceRequest req;
  req.all_depths = true;  // every pair below d_high exact, overlapping ones too
  ClearanceResult res;
  int culled = 0;
  for (int i = 0; i < 3000; ++i) {
    JointArray q{};
    q[0] = u(rng);
    q[1] = u(rng);
    scene->clearance(q, req, res);
    kinematics::LinkPoses P;
    scene->tree().forward(q, P);
    const auto all = brute_force(*scene, P);
    Scalar best = std::numeric_limits<Scalar>::infinity();
    for (const auto& r : all)
      best = std::min(best, counts_as_collision(r.status) ? std::min(r.distance, 0.0) : r.distance);
    // Warm-started vs cold GJK: both within the relative tolerance of the true distance.
    const Scalar tol = 1e-9 + 2e-6 * std::abs(best) + 2e-6 * 0.1;
    ASSERT_NEAR(res.min_distance, best, tol) << i;
    ASSERT_TRUE(res.min_exact);
    ASSERT_GE(res.closest_pair, 0);
    ASSERT_NEAR(all[static_cast<std::size_t>(res.closest_pair)].distance, best, 2 * tol);
    if (best > 1e-6) {
      ASSERT_NEAR((res.point_a - res.point_b).norm(), res.min_distance, 1e-9);
    }
    std::set<int> under;
    for (auto k : res.under_low) under.insert(k);
    for (std::size_t k = 0; k < all.size(); ++k) {
      const auto& pd = res.pairs[k];
      // Exact when below d_high; a valid lower bound otherwise.
      if (all[k].distance < scene->pair(static_cast<int>(k)).d_high) {
        ASSERT_TRUE(pd.exact) << i << " pair " << k;
      }
      if (pd.exact) {
        ASSERT_NEAR(
            pd.distance,
            std::min(all[k].distance, counts_as_collision(all[k].status) ? 0.0 : all[k].distance),
            tol);
      } else {
        ASSERT_LE(pd.distance, all[k].distance + tol) << i << " pair " << k;
        ++culled;
      }
      ASSERT_EQ(under.count(static_cast<int>(k)) == 1,
                all[k].distance < scene->pair(static_cast<int>(k)).d_low ||
                    counts_as_collision(all[k].status))
          << i << " pair " << k;
    }
    ASSERT_EQ(res.collision, best < 0.0 && res.closest_status != DistanceStatus::Touching);
  }
  EXPECT_GT(culled, 1000) << "bounding volumes should cull most far pairs";
}

TEST(SceneQuery, PerPairSkipBeyondAndStopBelow) {
  auto scene = cell::scene_from_cell(toy_cell());
  ASSERT_TRUE(scene);
  JointArray q{};
  q[0] = 0.0;
  q[1] = 0.3;
  ClearanceRequest all;
  all.per_pair = true;
  ClearanceResult res;
  scene->clearance(q, all, res);
  for (std::size_t k = 0; k < scene->pair_count(); ++k) EXPECT_TRUE(res.pairs[k].exact);
  ClearanceRequest skip;
  skip.per_pair = true;
  skip.skip_beyond = 0.05;
  ClearanceResult rs;
  scene->clearance(q, skip, rs);
  for (std::size_t k = 0; k < scene->pair_count(); ++k) {
    if (res.pairs[k].distance > 0.5) {
      EXPECT_FALSE(rs.pairs[k].exact);
    }
    EXPECT_LE(rs.pairs[k].distance, res.pairs[k].distance + 1e-12);
  }
  // Threshold query: stops at the first pair under 10 m (the first exact one).
  ClearanceRequest stop;
  stop.stop_below = 10.0;
  ClearanceResult rt;
  scene->clearance(q, stop, rt);
  EXPECT_TRUE(rt.early_exit);
  EXPECT_EQ(rt.exact_queries, 1);
}

TEST(SceneQuery, FailedQueryCountsAsCollision) {
  auto scene = cell::scene_from_cell(toy_cell());
  ASSERT_TRUE(scene);
  ClearanceRequest req;
  req.distance.max_iterations = 1;
  req.distance.rel_tolerance = 0.0;
  req.distance.abs_tolerance = 0.0;
  ClearanceResult res;
  JointArray q{};
  q[1] = 0.4;
  scene->clearance(q, req, res);
  EXPECT_TRUE(res.collision);
  EXPECT_LE(res.min_distance, 0.0);
  EXPECT_FALSE(res.under_low.empty());
  EXPECT_TRUE(counts_as_collision(res.closest_status));
}

TEST(SceneQuery, StartPoseInCollisionNamesThePair) {
  cell::CellModel c = toy_cell();
  c.tree.joints[3].T_parent_joint = at(Vec3(0.5, 0.0, 0.6));  // the obstacle into l2's way
  auto scene = cell::scene_from_cell(c);
  ASSERT_TRUE(scene);
  ClearanceRequest req;
  ClearanceResult res;
  // A free pose and an overlapping one, found with the query the check runs.
  JointArray free_q{}, hit_q{};
  bool have_free = false, have_hit = false;
  for (int i = -30; i <= 30 && !(have_free && have_hit); ++i) {
    JointArray q{};
    q[1] = 0.05 * i;
    scene->clearance(q, req, res);
    const bool hit = res.collision || res.min_distance < 0.0;
    if (hit && !have_hit) {
      hit_q = q;
      have_hit = true;
    }
    if (!hit && !have_free) {
      free_q = q;
      have_free = true;
    }
  }
  ASSERT_TRUE(have_free && have_hit);
  EXPECT_TRUE(check_start_pose(*scene, free_q).ok());
  const auto st = check_start_pose(*scene, hit_q);
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.error().code, GeometryError::StartPoseInCollision);
  EXPECT_NE(st.error().message.find("<->"), std::string::npos) << st.error().message;
  EXPECT_STREQ(to_string(st.error().code), "StartPoseInCollision");
}

TEST(SceneQuery, LinkPosesAndJointValuesAgreeAndNoHeap) {
  auto scene = cell::scene_from_cell(toy_cell());
  ASSERT_TRUE(scene);
  ClearanceRequest req;
  ClearanceResult a, b;
  std::mt19937_64 rng(22);
  std::uniform_real_distribution<Scalar> u(-kPi, kPi);
  kinematics::LinkPoses P;
  ASSERT_TRUE(alloc::hook_installed());
  alloc::ThreadAllocations allocations;
  for (int i = 0; i < 500; ++i) {
    JointArray q{};
    q[0] = u(rng);
    q[1] = u(rng);
    scene->clearance(q, req, a);
    scene->tree().forward(q, P);
    scene->clearance_at(P, req, b);
    if (std::abs(a.min_distance - b.min_distance) > 1e-6 * (1.0 + std::abs(a.min_distance))) {
      ADD_FAILURE() << "clearance and clearance_at differ at " << i;
      break;
    }
  }
  EXPECT_EQ(allocations.count(), 0u) << "the query path allocated";
}

TEST(SceneThresholds, SetAndRejectBadValues) {
  auto scene = cell::scene_from_cell(toy_cell());
  ASSERT_TRUE(scene);
  EXPECT_TRUE(scene->set_link_pair_thresholds("tool", "obstacle", 0.02, 0.05));
  bool seen = false;
  for (const auto& p : scene->pairs()) {
    if ((p.link_a == 3 && p.link_b == 4) || (p.link_a == 4 && p.link_b == 3)) {
      EXPECT_EQ(p.d_low, 0.02);
      EXPECT_EQ(p.d_high, 0.05);
      seen = true;
    }
  }
  EXPECT_TRUE(seen);
  auto bad = scene->set_link_pair_thresholds("tool", "nothing", 0.02, 0.05);
  ASSERT_FALSE(bad);
  EXPECT_EQ(bad.error().code, GeometryError::UnknownPair);
  EXPECT_NE(bad.error().message.find("nothing"), std::string::npos);
  auto inverted = scene->set_pair_thresholds(0, 0.05, 0.01);
  ASSERT_FALSE(inverted);
  EXPECT_EQ(inverted.error().code, GeometryError::BadThresholds);
  auto nan_links = scene->set_link_pair_thresholds("tool", "obstacle", std::nan(""), 0.05);
  ASSERT_FALSE(nan_links);
  EXPECT_EQ(nan_links.error().code, GeometryError::BadThresholds);
  EXPECT_NE(nan_links.error().message.find("tool"), std::string::npos);
  EXPECT_FALSE(scene->set_pair_thresholds(10000, 0.01, 0.05));
  EXPECT_TRUE(scene->set_pair_thresholds(0, 0.01, 0.05));
  EXPECT_EQ(scene->find_pair(scene->pair(0).body_b, scene->pair(0).body_a), 0);
  EXPECT_NE(scene->pair_name(0).find("<->"), std::string::npos);
}

TEST(SceneBuild, ErrorsNameTheLink) {
  auto c = toy_cell();
  cell::ShapeSpec m;
  m.kind = cell::ShapeKind::Mesh;
  m.mesh_file = "/nonexistent/arm.stl";
  m.name = "arm_mesh";
  c.links[2].collision.push_back(m);
  auto s = cell::scene_from_cell(c);
  ASSERT_FALSE(s);
  EXPECT_EQ(s.error().code, GeometryError::FileNotFound);
  EXPECT_NE(s.error().message.find("l2/arm_mesh"), std::string::npos) << s.error().message;
  EXPECT_NE(s.error().message.find("/nonexistent/arm.stl"), std::string::npos);
  auto c2 = toy_cell();
  c2.links[1].collision[0].radius = -1.0;
  auto s2 = cell::scene_from_cell(c2);
  ASSERT_FALSE(s2);
  EXPECT_EQ(s2.error().code, GeometryError::InvalidShape);
  Scene manual;
  for (std::size_t i = 0; i < kMaxBodies; ++i) {
    ASSERT_TRUE(manual.add_body("b" + std::to_string(i), 0, ConvexShape::sphere(0.1)));
  }
  auto over = manual.add_body("extra", 0, ConvexShape::sphere(0.1));
  ASSERT_FALSE(over);
  EXPECT_EQ(over.error().code, GeometryError::TooManyBodies);
  EXPECT_FALSE(manual.add_pair(0, 0));
  Scene fresh;
  EXPECT_EQ(fresh.add_body("bad link", -1, ConvexShape::sphere(0.1)).error().code,
            GeometryError::BadLink);
}

// ---- The reference cell ----

class ReferenceCell : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    auto c = cell::load_cell(cell::reference_cell_dir());
    ASSERT_TRUE(c) << c.error().message;
    cell_ = new cell::CellModel(std::move(*c));
  }
  static void TearDownTestSuite() {
    delete cell_;
    cell_ = nullptr;
  }
  static JointArray random_q(std::mt19937_64& rng) {
    JointArray q{};
    for (const auto& j : cell_->tree.joints) {
      if (j.q_index < 0) continue;
      const Scalar lo = std::isfinite(j.lower) ? j.lower : -kPi;
      const Scalar hi = std::isfinite(j.upper) ? j.upper : kPi;
      q[static_cast<std::size_t>(j.q_index)] = std::uniform_real_distribution<Scalar>(lo, hi)(rng);
    }
    return q;
  }
  static cell::CellModel* cell_;
};
cell::CellModel* ReferenceCell::cell_ = nullptr;

TEST_F(ReferenceCell, MeshesBecomeHullsAndPairsFollowTheSrdf) {
  auto scene = cell::scene_from_cell(*cell_);
  ASSERT_TRUE(scene) << scene.error().message;
  int hulls = 0;
  for (const auto& b : scene->bodies()) {
    if (b.shape.kind() == ShapeKind::Hull) {
      ++hulls;
      EXPECT_GT(b.shape.hull_data()->vertices.size(), 32u) << b.name;
      EXPECT_LE(b.shape.hull_data()->vertices.size(), kMaxHullVertices);
    }
  }
  EXPECT_EQ(hulls, 4);
  for (const auto& p : scene->pairs()) {
    EXPECT_FALSE(cell_->collision_disabled(p.link_a, p.link_b))
        << scene->pair_name(&p - scene->pairs().data());
  }
  std::printf("reference cell: %zu bodies, %zu pairs\n", scene->body_count(), scene->pair_count());
}

TEST_F(ReferenceCell, ClearanceAgreesWithBruteForceAndFcl) {
  auto scene = cell::scene_from_cell(*cell_);
  ASSERT_TRUE(scene);
  std::vector<std::shared_ptr<fcl::CollisionGeometryd>> geoms;
  for (const auto& b : scene->bodies()) geoms.push_back(oracle::to_fcl(b.shape));
  std::mt19937_64 rng(23);
  ClearanceRequest req;
  ClearanceResult res;
  int fcl_checked = 0;
  for (int i = 0; i < 300; ++i) {
    const JointArray q = random_q(rng);
    scene->clearance(q, req, res);
    kinematics::LinkPoses P;
    scene->tree().forward(q, P);
    const auto all = brute_force(*scene, P);
    Scalar best = std::numeric_limits<Scalar>::infinity();
    std::size_t best_k = 0;
    for (std::size_t k = 0; k < all.size(); ++k) {
      const Scalar d =
          counts_as_collision(all[k].status) ? std::min(all[k].distance, 0.0) : all[k].distance;
      if (d < best) {
        best = d;
        best_k = k;
      }
    }
    ASSERT_NEAR(res.min_distance, best, 1e-9 + 2e-6 * (std::abs(best) + 0.2)) << i;
    // The minimum pair against FCL (fcl::Convex hulls, same poses).
    if (best > 1e-4) {
      const auto& p = scene->pair(static_cast<int>(best_k));
      const auto& a = scene->body(p.body_a);
      const auto& b = scene->body(p.body_b);
      fcl::CollisionObjectd oa(geoms[p.body_a],
                               oracle::to_fcl(P[static_cast<std::size_t>(a.link)] * a.T_link_body));
      fcl::CollisionObjectd ob(geoms[p.body_b],
                               oracle::to_fcl(P[static_cast<std::size_t>(b.link)] * b.T_link_body));
      const double d = oracle::fcl_distance(oa, ob);
      if (std::abs(best - d) > 1e-6 + 1e-5 * d) {
        // FCL off (its known GJK misses): ours must then be certified and below FCL.
        const Iso3 Ta = P[static_cast<std::size_t>(a.link)] * a.T_link_body;
        const Iso3 Tb = P[static_cast<std::size_t>(b.link)] * b.T_link_body;
        const auto& r = all[best_k];
        const auto cert = testing::certify(a.shape, Ta, b.shape, Tb, r.point_a, r.point_b, r.normal,
                                           1e-6 + 2e-6 * best);
        EXPECT_NEAR(cert.upper, best, 1e-7) << scene->pair_name(static_cast<int>(best_k));
        EXPECT_LT(best, d);
      }
      ++fcl_checked;
    }
  }
  EXPECT_GT(fcl_checked, 50);
}

// The default request computes EPA depths only for the overlapping pairs that can be the
// deepest: the same minimum, closest pair, collision flag and under-d_low set as with every depth
// computed, and for the other overlapping pairs a lower bound of their (negative) distance.
TEST_F(ReferenceCell, OnlyTheDeepestOverlapNeedsItsDepth) {
  auto deepest = cell::scene_from_cell(*cell_);
  auto every = cell::scene_from_cell(*cell_);
  ASSERT_TRUE(deepest && every);
  std::mt19937_64 rng(29);
  ClearanceRequest all_req;
  all_req.all_depths = true;
  ClearanceResult res, all;
  int bounded = 0, overlapping = 0;
  for (int i = 0; i < 2000; ++i) {
    const JointArray q = random_q(rng);
    deepest->clearance(q, {}, res);
    every->clearance(q, all_req, all);
    const Scalar tol = 1e-9 + 2e-6 * (std::abs(all.min_distance) + 0.2);
    ASSERT_NEAR(res.min_distance, all.min_distance, tol) << i;
    ASSERT_EQ(res.min_exact, all.min_exact) << i;
    ASSERT_EQ(res.collision, all.collision) << i;
    ASSERT_EQ(std::set<int>(res.under_low.begin(), res.under_low.end()),
              std::set<int>(all.under_low.begin(), all.under_low.end()))
        << i;
    if (res.closest_pair != all.closest_pair) {
      // Two pairs equally deep: either is the closest.
      ASSERT_NEAR(all.pairs[static_cast<std::size_t>(res.closest_pair)].distance, all.min_distance,
                  tol)
          << i;
    }
    for (std::size_t k = 0; k < deepest->pair_count(); ++k) {
      const PairDistance& d = res.pairs[k];
      const PairDistance& e = all.pairs[k];
      if (d.exact) {
        ASSERT_NEAR(d.distance, e.distance, tol) << i << " " << deepest->pair_name(int(k));
        continue;
      }
      ASSERT_LE(d.distance, e.distance + tol) << i << " " << deepest->pair_name(int(k));
      if (e.status == DistanceStatus::Overlap) {
        ASSERT_EQ(d.status, DistanceStatus::Overlap) << i;
        ++bounded;
      }
    }
    overlapping += all.collision ? 1 : 0;
  }
  std::printf("%d configurations in collision, %d overlapping pairs left with a bound\n",
              overlapping, bounded);
  EXPECT_GT(overlapping, 100);
  EXPECT_GT(bounded, 100) << "the default request should skip most non-deepest depths";
}

TEST_F(ReferenceCell, RandomMeshBodiesPairwiseAgainstFcl) {
  // Every hull body of the cell against every other, random relative poses.
  auto scene = cell::scene_from_cell(*cell_);
  ASSERT_TRUE(scene);
  std::vector<int> hulls;
  for (std::size_t i = 0; i < scene->body_count(); ++i) {
    if (scene->body(static_cast<int>(i)).shape.kind() == ShapeKind::Hull)
      hulls.push_back(static_cast<int>(i));
  }
  std::mt19937_64 rng(24);
  int checked = 0;
  for (int i = 0; i < 2000; ++i) {
    const auto& a = scene->body(hulls[static_cast<std::size_t>(i) % hulls.size()]).shape;
    const auto& b =
        scene->body(hulls[(static_cast<std::size_t>(i) / hulls.size()) % hulls.size()]).shape;
    const Iso3 Ta = testing::random_pose(rng, 0.4), Tb = testing::random_pose(rng, 0.4);
    DistanceResult r;
    distance(a, Ta, b, Tb, {}, r);
    ASSERT_TRUE(std::isfinite(r.distance));
    if (r.status != DistanceStatus::Separated) continue;
    const auto cert = testing::certify(a, Ta, b, Tb, r.point_a, r.point_b, r.normal, 1e-6);
    ASSERT_NEAR(cert.upper, r.distance, 1e-7) << i;
    ASSERT_GE(cert.lower, r.distance - (1e-7 + 2e-6 * r.distance)) << i;
    ++checked;
  }
  EXPECT_GT(checked, 200);
}

}  // namespace
}  // namespace vigil::geometry
