// Forward kinematics against hand-computed DH poses, IK round trips, singular and unreachable
// poses, Jacobian against finite differences, Tree FK against the DH chain.
#include <cmath>
#include <cstdlib>
#include <random>

#include <gtest/gtest.h>

#include "vigil/harness/alloc_counter.hpp"
#include "vigil/kinematics/arm.hpp"
#include "vigil/kinematics/tree.hpp"

namespace vigil::kinematics {
namespace {

ArmJoints deg(Scalar a, Scalar b, Scalar c, Scalar d, Scalar e, Scalar f) {
  return {deg2rad(a), deg2rad(b), deg2rad(c), deg2rad(d), deg2rad(e), deg2rad(f)};
}

Mat3 Ry(Scalar a) { return Eigen::AngleAxis<Scalar>(a, Vec3::UnitY()).toRotationMatrix(); }
Mat3 Rz(Scalar a) { return Eigen::AngleAxis<Scalar>(a, Vec3::UnitZ()).toRotationMatrix(); }

void expect_pose(const Iso3& T, const Vec3& p, const Mat3& R, const char* what) {
  EXPECT_LT((T.translation() - p).norm(), 1e-12) << what << ": p = " << T.translation().transpose();
  EXPECT_LT((T.linear() - R).norm(), 1e-12) << what << ":\n" << T.linear();
}

// Cell-like mounting: base raised and turned, tool offset and tilted (exercises both transforms).
ArmKinematics mounted_arm() {
  ArmKinematics k;
  k.T_world_base = Iso3::Identity();
  k.T_world_base.translate(Vec3(0.1, -0.2, 0.3));
  k.T_world_base.rotate(Eigen::AngleAxis<Scalar>(0.4, Vec3::UnitZ()));
  k.T_flange_tool = Iso3::Identity();
  k.T_flange_tool.translate(Vec3(0.03, 0.0, 0.19));
  k.T_flange_tool.rotate(Eigen::AngleAxis<Scalar>(0.2, Vec3::UnitY()));
  return k;
}

ArmJoints random_q(std::mt19937_64& rng, const ArmKinematics& k) {
  ArmJoints q;
  for (std::size_t i = 0; i < kArmJoints; ++i) {
    std::uniform_real_distribution<Scalar> u(k.q_min[i], k.q_max[i]);
    q[i] = u(rng);
  }
  return q;
}

Scalar wrapped_diff(const ArmJoints& a, const ArmJoints& b) {
  Scalar m = 0.0;
  for (std::size_t i = 0; i < kArmJoints; ++i)
    m = std::max(m, std::abs(std::remainder(a[i] - b[i], 2 * kPi)));
  return m;
}

TEST(ArmFk, HandComputedDhPoses) {
  const ArmKinematics k;  // base = world, tool = flange
  const Scalar a1 = 0.075, a2 = 0.270, a3 = 0.090, d1 = 0.335, d4 = 0.295, d6 = 0.080;
  // Zero pose: upper arm along +x, elbow offset back by a3, forearm and flange straight up.
  expect_pose(k.flange_pose(deg(0, 0, 0, 0, 0, 0)), Vec3(a1 + a2 - a3, 0, d1 + d4 + d6),
              Mat3::Identity(), "zero");
  // J1 +90: the whole arm turned to +y.
  expect_pose(k.flange_pose(deg(90, 0, 0, 0, 0, 0)), Vec3(0, a1 + a2 - a3, d1 + d4 + d6),
              Rz(kPi / 2), "J1 90");
  // Ready pose: upper arm up, forearm horizontal forward, flange facing +x.
  expect_pose(k.flange_pose(deg(0, -90, 180, 0, 0, 0)), Vec3(a1 + d4 + d6, 0, d1 + a2 + a3),
              Ry(kPi / 2), "ready");
  // Elbow +90 from zero: forearm forward, offset a3 now points up.
  expect_pose(k.flange_pose(deg(0, 0, 90, 0, 0, 0)), Vec3(a1 + a2 + d4 + d6, 0, d1 + a3),
              Ry(kPi / 2), "J3 90");
  // Wrist bend J5 +90: flange axis turns from +z to +x about the wrist centre.
  expect_pose(k.flange_pose(deg(0, 0, 0, 0, 90, 0)), Vec3(a1 + a2 - a3 + d6, 0, d1 + d4),
              Ry(kPi / 2), "J5 90");
  // J4 +90 then J5 +90: flange axis along +y.
  expect_pose(k.flange_pose(deg(0, 0, 0, 90, 90, 0)), Vec3(a1 + a2 - a3, d6, d1 + d4),
              Rz(kPi / 2) * Ry(kPi / 2), "J4 90 J5 90");
  // J6 only turns the flange about its own axis.
  expect_pose(k.flange_pose(deg(0, 0, 0, 0, 0, 30)), Vec3(a1 + a2 - a3, 0, d1 + d4 + d6),
              Rz(deg2rad(30)), "J6 30");
  // Frames: DH frame 4 origin is the wrist centre.
  EXPECT_LT(
      (k.frame(deg(0, 0, 0, 0, 0, 0), 4).translation() - Vec3(a1 + a2 - a3, 0, d1 + d4)).norm(),
      1e-12);
  EXPECT_LT((k.frame(deg(0, 0, 0, 0, 0, 0), 0).translation()).norm(), 1e-15);
}

TEST(ArmFk, ToolAndBaseTransformsCompose) {
  const ArmKinematics k = mounted_arm();
  const ArmJoints q = deg(10, -60, 140, 20, 50, -30);
  const Iso3 expected = k.T_world_base * k.base_flange(q) * k.T_flange_tool;
  EXPECT_LT((k.tool_pose(q).matrix() - expected.matrix()).norm(), 1e-14);
  EXPECT_LT((k.frame(q, 6).matrix() - k.flange_pose(q).matrix()).norm(), 1e-14);
}

TEST(ArmIk, RoundTripRandomPoses) {
  const ArmKinematics k = mounted_arm();
  std::mt19937_64 rng(20261212);
  int checked = 0, found_original = 0, away = 0;
  Scalar worst_p = 0.0, worst_r = 0.0;
  for (int n = 0; n < 6000; ++n) {
    const ArmJoints q = random_q(rng, k);
    const Iso3 T = k.tool_pose(q);
    const IkSolutions sol = k.solve(T);
    ASSERT_TRUE(sol.status == IkStatus::Ok || sol.status == IkStatus::Singular)
        << to_string(sol.status);
    ASSERT_GE(sol.q.size(), 1u);
    for (const ArmJoints& s : sol.q) {
      ASSERT_TRUE(k.within_limits(s));
      Scalar ep = 0, er = 0;
      ArmKinematics::pose_error(k.tool_pose(s), T, ep, er);
      ASSERT_LT(ep, 1e-6);
      ASSERT_LT(er, 1e-6);
      worst_p = std::max(worst_p, ep);
      worst_r = std::max(worst_r, er);
      ++checked;
    }
    // Away from singularities the original configuration must be one of the solutions.
    const Vec3 wc = k.frame(q, 4).translation() - k.T_world_base.translation();
    const Vec3 wc_base = k.T_world_base.linear().transpose() * wc;
    const Scalar elbow = std::abs(std::sin(q[2] + kPi - (-std::atan2(0.295, 0.090))));
    if (std::abs(std::sin(q[4])) > 1e-3 && std::hypot(wc_base.x(), wc_base.y()) > 1e-3 &&
        elbow > 1e-3) {
      ++away;
      bool hit = false;
      for (const ArmJoints& s : sol.q) hit = hit || wrapped_diff(s, q) < 1e-6;
      EXPECT_TRUE(hit) << "original q not among " << sol.q.size() << " solutions at sample " << n;
      if (hit) ++found_original;
      // The nearest solution to the original, seeded with it, is the original itself.
      ArmJoints near{};
      IkStatus st{};
      ASSERT_TRUE(k.solve_nearest(T, q, near, &st));
      for (std::size_t i = 0; i < kArmJoints; ++i)
        ASSERT_NEAR(near[i], q[i], 1e-6) << "joint " << i;
    }
  }
  EXPECT_GT(away, 5000);
  EXPECT_EQ(found_original, away);
  RecordProperty("solutions_checked", checked);
  std::printf("checked %d solutions, worst position %.3g m, rotation %.3g rad\n", checked, worst_p,
              worst_r);
}

TEST(ArmIk, EightSolutionsForAGenericPose) {
  ArmKinematics k;
  // Open the limits so that every geometric branch counts (J2, J3 over a full turn).
  for (std::size_t i = 0; i < kArmJoints; ++i) {
    k.q_min[i] = -2 * kPi;
    k.q_max[i] = 2 * kPi;
  }
  const ArmJoints q = deg(20, -100, 200, 30, 40, 50);  // wrist centre near J1: all 8 real
  const IkSolutions sol = k.solve(k.tool_pose(q));
  ASSERT_EQ(sol.status, IkStatus::Ok);
  EXPECT_EQ(sol.q.size(), 8u);
  for (std::size_t i = 0; i < sol.q.size(); ++i) {
    for (std::size_t j = i + 1; j < sol.q.size(); ++j)
      EXPECT_GT(wrapped_diff(sol.q[i], sol.q[j]), 1e-3);
  }
}

TEST(ArmIk, WristSingularGivesSingularWithFiniteSolutions) {
  const ArmKinematics k = mounted_arm();
  const ArmJoints q = deg(15, -80, 150, 35, 0, -20);
  const Iso3 T = k.tool_pose(q);
  const IkSolutions sol = k.solve(T);
  ASSERT_EQ(sol.status, IkStatus::Singular);
  ASSERT_GE(sol.q.size(), 1u);
  for (const ArmJoints& s : sol.q) {
    for (Scalar v : s) EXPECT_TRUE(std::isfinite(v));
    Scalar ep = 0, er = 0;
    ArmKinematics::pose_error(k.tool_pose(s), T, ep, er);
    EXPECT_LT(ep, 1e-6);
    EXPECT_LT(er, 1e-6);
  }
  // solve() fixes q4 to 0; solve_nearest keeps the seed's q4 and so returns q itself.
  bool q4_zero = false;
  for (const ArmJoints& s : sol.q) q4_zero = q4_zero || std::abs(s[3]) < 1e-9;
  EXPECT_TRUE(q4_zero);
  ArmJoints near{};
  IkStatus st{};
  ASSERT_TRUE(k.solve_nearest(T, q, near, &st));
  EXPECT_EQ(st, IkStatus::Singular);
  for (std::size_t i = 0; i < kArmJoints; ++i) EXPECT_NEAR(near[i], q[i], 1e-6) << "joint " << i;
}

TEST(ArmIk, ShoulderSingularGivesSingularWithFiniteSolutions) {
  const ArmKinematics k;
  // Wrist centre on the J1 axis, 0.6 m above the base.
  Iso3 T = Iso3::Identity();
  T.translation() = Vec3(0.0, 0.0, 0.6 + 0.080);
  const IkSolutions sol = k.solve(T);
  ASSERT_EQ(sol.status, IkStatus::Singular);
  ASSERT_GE(sol.q.size(), 1u);
  for (const ArmJoints& s : sol.q) {
    for (Scalar v : s) EXPECT_TRUE(std::isfinite(v));
    Scalar ep = 0, er = 0;
    ArmKinematics::pose_error(k.tool_pose(s), T, ep, er);
    EXPECT_LT(ep, 1e-6);
    EXPECT_LT(er, 1e-6);
  }
  // The free J1 angle follows the seed.
  ArmJoints seed = sol.q[0];
  seed[0] = 0.7;
  ArmJoints near{};
  ASSERT_TRUE(k.solve_nearest(T, seed, near));
  EXPECT_NEAR(near[0], 0.7, 1e-6);
}

// Poses approaching each singularity: always solutions, all finite and exact, never NaN.
TEST(ArmIk, NearSingularPosesStayFiniteAndAccurate) {
  const ArmKinematics k = mounted_arm();
  std::mt19937_64 rng(11);
  const Scalar elbow_stretched = kPi - std::atan2(0.295, 0.090);  // q3 where the elbow is straight
  int cases = 0;
  for (Scalar eps : {0.0, 1e-12, 1e-9, 1e-8, 1e-7, 1e-6, 1e-5, 1e-3}) {
    for (int kind = 0; kind < 3; ++kind) {
      for (int n = 0; n < 40; ++n) {
        ArmJoints q = random_q(rng, k);
        if (kind == 0) q[4] = (n % 2 ? eps : -eps);                    // wrist
        if (kind == 1) q[2] = elbow_stretched + (n % 2 ? eps : -eps);  // elbow
        const Iso3 T = k.tool_pose(q);
        const IkSolutions sol = k.solve(T);
        ASSERT_TRUE(sol.status == IkStatus::Ok || sol.status == IkStatus::Singular)
            << to_string(sol.status) << " kind " << kind << " eps " << eps;
        ASSERT_FALSE(sol.q.empty());
        for (const ArmJoints& s : sol.q) {
          for (Scalar v : s) ASSERT_TRUE(std::isfinite(v));
          Scalar ep = 0, er = 0;
          ArmKinematics::pose_error(k.tool_pose(s), T, ep, er);
          ASSERT_LT(ep, 1e-6) << "kind " << kind << " eps " << eps;
          ASSERT_LT(er, 1e-6) << "kind " << kind << " eps " << eps;
        }
        ArmJoints near{};
        ASSERT_TRUE(k.solve_nearest(T, q, near));
        Scalar ep = 0, er = 0;
        ArmKinematics::pose_error(k.tool_pose(near), T, ep, er);
        ASSERT_LT(ep, 1e-6);
        ASSERT_LT(er, 1e-6);
        ++cases;
      }
    }
    // Shoulder: wrist centre eps away from the J1 axis (base frame = world here).
    ArmKinematics plain;
    Iso3 T = Iso3::Identity();
    T.translation() = Vec3(eps, 0.3 * eps, 0.6 + 0.080);
    const IkSolutions sol = plain.solve(T);
    ASSERT_TRUE(sol.status == IkStatus::Ok || sol.status == IkStatus::Singular)
        << to_string(sol.status);
    for (const ArmJoints& s : sol.q) {
      Scalar ep = 0, er = 0;
      ArmKinematics::pose_error(plain.tool_pose(s), T, ep, er);
      ASSERT_LT(ep, 1e-6) << "shoulder eps " << eps;
      ASSERT_LT(er, 1e-6);
    }
  }
  EXPECT_GT(cases, 900);
}

TEST(ArmIk, UnreachablePosesGiveUnreachableWithoutNaN) {
  const ArmKinematics k = mounted_arm();
  for (const Vec3& p : {Vec3(5, 0, 0), Vec3(0, 0, 3), Vec3(-2, 1, -1), Vec3(1e6, 1e6, 1e6)}) {
    Iso3 T = Iso3::Identity();
    T.translation() = p;
    const IkSolutions sol = k.solve(T);
    EXPECT_EQ(sol.status, IkStatus::Unreachable);
    EXPECT_TRUE(sol.q.empty());
    ArmJoints out{};
    IkStatus st = IkStatus::Ok;
    EXPECT_FALSE(k.solve_nearest(T, ArmJoints{}, out, &st));
    EXPECT_EQ(st, IkStatus::Unreachable);
    for (Scalar v : out) EXPECT_TRUE(std::isfinite(v));
  }
  Iso3 bad = Iso3::Identity();
  bad.translation() = Vec3(std::nan(""), 0, 0);
  EXPECT_EQ(k.solve(bad).status, IkStatus::Unreachable);
  bad.translation() = Vec3(0.3, 0, 0.5);
  bad.linear()(0, 0) = std::numeric_limits<Scalar>::infinity();
  EXPECT_EQ(k.solve(bad).status, IkStatus::Unreachable);
}

TEST(ArmIk, ReachableOnlyOutsideLimitsGivesOutOfLimits) {
  ArmKinematics k;
  const ArmJoints q0 = deg(0, -90, 180, 0, 30, 0);
  for (std::size_t i = 0; i < kArmJoints; ++i) {
    k.q_min[i] = q0[i] - 0.05;
    k.q_max[i] = q0[i] + 0.05;
  }
  const IkSolutions sol = k.solve(k.tool_pose(deg(60, -60, 150, 40, 70, 20)));
  EXPECT_EQ(sol.status, IkStatus::OutOfLimits);
  EXPECT_TRUE(sol.q.empty());
  ArmJoints out{};
  IkStatus st = IkStatus::Ok;
  EXPECT_FALSE(k.solve_nearest(k.tool_pose(deg(60, -60, 150, 40, 70, 20)), q0, out, &st));
  EXPECT_EQ(st, IkStatus::OutOfLimits);
  EXPECT_EQ(k.solve(k.tool_pose(q0)).status, IkStatus::Ok);
}

TEST(ArmIk, NearestPicksTwoPiCopyOfJ6NearSeed) {
  const ArmKinematics k;
  const ArmJoints q = deg(5, -70, 160, 10, 45, 300);  // J6 beyond +180: the 2*pi copy is -60
  const IkSolutions sol = k.solve(k.tool_pose(q));
  ASSERT_EQ(sol.status, IkStatus::Ok);
  bool has_small_copy = false;
  for (const ArmJoints& s : sol.q)
    has_small_copy = has_small_copy || std::abs(s[5] - deg2rad(-60)) < 1e-6;
  EXPECT_TRUE(has_small_copy);  // solve() reports the copy with the smallest |q|
  ArmJoints near{};
  ASSERT_TRUE(k.solve_nearest(k.tool_pose(q), q, near));
  EXPECT_NEAR(near[5], deg2rad(300), 1e-6);
}

TEST(ArmJacobian, MatchesFiniteDifferences) {
  const ArmKinematics k = mounted_arm();
  std::mt19937_64 rng(7);
  for (int n = 0; n < 200; ++n) {
    const ArmJoints q = random_q(rng, k);
    const auto J = k.jacobian(q);
    const Scalar h = 1e-6;
    for (std::size_t i = 0; i < kArmJoints; ++i) {
      ArmJoints qp = q, qm = q;
      qp[i] += h;
      qm[i] -= h;
      const Iso3 Tp = k.tool_pose(qp), Tm = k.tool_pose(qm);
      const Vec3 v = (Tp.translation() - Tm.translation()) / (2 * h);
      const Eigen::AngleAxis<Scalar> aa(Tp.linear() * Tm.linear().transpose());
      const Vec3 w = aa.axis() * aa.angle() / (2 * h);
      const auto col = static_cast<Eigen::Index>(i);
      EXPECT_LT((J.block<3, 1>(0, col) - v).norm(), 1e-6) << "sample " << n << " joint " << i;
      EXPECT_LT((J.block<3, 1>(3, col) - w).norm(), 1e-6) << "sample " << n << " joint " << i;
    }
  }
}

TEST(ArmJacobian, ManipulabilityVanishesAtWristSingularity) {
  const ArmKinematics k;
  EXPECT_LT(k.manipulability(deg(0, -90, 180, 0, 0, 0)), 1e-12);
  EXPECT_GT(k.manipulability(deg(0, -90, 180, 0, 45, 0)), 1e-4);
}

// A Tree built like the URDF of the reference cell (link frames L_i = F_{i-1} Rz(theta_i)).
Tree dh_tree(const ArmKinematics& k) {
  Tree t;
  const DhParams& p = k.dh;
  const std::array<Scalar, kArmJoints> a{p.a1, p.a2, p.a3, 0, 0, 0}, d{p.d1, 0, 0, p.d4, 0, p.d6};
  TreeJoint base;
  base.type = JointType::Fixed;
  base.parent_link = 0;
  base.child_link = 1;
  base.T_parent_joint = k.T_world_base;
  EXPECT_TRUE(t.joints.push_back(base));
  Iso3 prev_tail = Iso3::Identity();  // Tz(d) Tx(a) Rx(alpha) of the previous DH link
  for (std::size_t i = 0; i < kArmJoints; ++i) {
    TreeJoint j;
    j.type = JointType::Revolute;
    j.parent_link = static_cast<std::int16_t>(i + 1);
    j.child_link = static_cast<std::int16_t>(i + 2);
    j.q_index = static_cast<std::int16_t>(i);
    j.T_parent_joint = prev_tail * Eigen::AngleAxis<Scalar>(p.theta_offset[i], Vec3::UnitZ());
    if (i == kArmJoints - 1) {  // last link frame is the flange: Tz(d6) commutes with Rz(q6)
      j.T_parent_joint = prev_tail * Eigen::Translation<Scalar, 3>(0, 0, d[i]) *
                         Eigen::AngleAxis<Scalar>(p.theta_offset[i], Vec3::UnitZ());
    }
    EXPECT_TRUE(t.joints.push_back(j));
    prev_tail = Eigen::Translation<Scalar, 3>(0, 0, d[i]) *
                Eigen::Translation<Scalar, 3>(a[i], 0, 0) *
                Eigen::AngleAxis<Scalar>(kDhAlpha[i], Vec3::UnitX());
  }
  TreeJoint tool;
  tool.type = JointType::Fixed;
  tool.parent_link = 7;
  tool.child_link = 8;
  tool.T_parent_joint = k.T_flange_tool;
  EXPECT_TRUE(t.joints.push_back(tool));
  t.link_count = 9;
  t.dof = 6;
  return t;
}

TEST(Tree, MatchesArmFkAtRandomConfigurations) {
  const ArmKinematics k = mounted_arm();
  const Tree t = dh_tree(k);
  std::mt19937_64 rng(99);
  LinkPoses poses;
  for (int n = 0; n < 500; ++n) {
    const ArmJoints q = random_q(rng, k);
    JointArray qa{};
    std::copy(q.begin(), q.end(), qa.begin());
    t.forward(qa, poses);
    EXPECT_LT((poses[8].matrix() - k.tool_pose(q).matrix()).norm(), 1e-9);
    EXPECT_LT((poses[7].matrix() - k.flange_pose(q).matrix()).norm(), 1e-9);
  }
}

TEST(Tree, PrismaticAndFixedJoints) {
  Tree t;
  TreeJoint slide;
  slide.type = JointType::Prismatic;
  slide.parent_link = 0;
  slide.child_link = 1;
  slide.q_index = 0;
  slide.T_parent_joint.translate(Vec3(1, 0, 0));
  slide.axis = Vec3::UnitY();
  ASSERT_TRUE(t.joints.push_back(slide));
  TreeJoint spin;
  spin.type = JointType::Revolute;
  spin.parent_link = 1;
  spin.child_link = 2;
  spin.q_index = 1;
  spin.axis = Vec3::UnitZ();
  ASSERT_TRUE(t.joints.push_back(spin));
  TreeJoint arm;
  arm.type = JointType::Fixed;
  arm.parent_link = 2;
  arm.child_link = 3;
  arm.T_parent_joint.translate(Vec3(0.5, 0, 0));
  ASSERT_TRUE(t.joints.push_back(arm));
  t.link_count = 4;
  t.dof = 2;
  JointArray q{};
  q[0] = 0.25;
  q[1] = kPi / 2;
  LinkPoses poses;
  t.forward(q, poses);
  EXPECT_LT((poses[1].translation() - Vec3(1, 0.25, 0)).norm(), 1e-15);
  EXPECT_LT((poses[3].translation() - Vec3(1, 0.75, 0)).norm(), 1e-12);
  q[0] = std::nan("");  // never propagates NaN: treated as 0
  t.forward(q, poses);
  EXPECT_TRUE(poses[3].matrix().allFinite());
}

TEST(ArmKinematics, NoHeapAllocationInRealTimeCalls) {
  const ArmKinematics k = mounted_arm();
  std::mt19937_64 rng(5);
  std::vector<ArmJoints> qs;
  for (int i = 0; i < 200; ++i) qs.push_back(random_q(rng, k));
  Tree t = dh_tree(k);
  LinkPoses poses;
  ASSERT_TRUE(alloc::hook_installed());
  Scalar sink = 0;
  alloc::ThreadAllocations allocations;
  for (const ArmJoints& q : qs) {
    const Iso3 T = k.tool_pose(q);
    const IkSolutions s = k.solve(T);
    ArmJoints out{};
    if (k.solve_nearest(T, q, out)) sink += out[0];
    sink += static_cast<Scalar>(s.q.size()) + k.jacobian(q)(0, 0) + k.manipulability(q);
    JointArray qa{};
    std::copy(q.begin(), q.end(), qa.begin());
    t.forward(qa, poses);
    sink += poses[8](0, 3);
  }
  EXPECT_EQ(allocations.count(), 0u);
  EXPECT_TRUE(std::isfinite(sink));
  // The hook does count (so the zero above means something; every form: test_alloc_hook).
  const std::uint64_t probe_before = allocations.count();
  void* raw = ::operator new(sizeof(ArmJoints));  // a direct call is never elided
  ::operator delete(raw);
  EXPECT_EQ(allocations.count() - probe_before, 1u);
}

TEST(IkStatusNames, AllNamed) {
  EXPECT_STREQ(to_string(IkStatus::Ok), "Ok");
  EXPECT_STREQ(to_string(IkStatus::Unreachable), "Unreachable");
  EXPECT_STREQ(to_string(IkStatus::Singular), "Singular");
  EXPECT_STREQ(to_string(IkStatus::OutOfLimits), "OutOfLimits");
}

}  // namespace
}  // namespace vigil::kinematics
