// GJK/EPA distance against analytic results and FCL over seeded random pairs; pinned cases.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

#include "fcl_oracle.hpp"
#include "test_support.hpp"
#include "vigil/geometry/distance.hpp"

namespace vigil::geometry {
namespace {

using testing::random_pose;
using testing::random_shape;
using testing::surface_residual;

constexpr int kPairs = 10000;

DistanceResult query(const ConvexShape& a, const Iso3& Ta, const ConvexShape& b, const Iso3& Tb,
                     DistanceRequest req = {}) {
  DistanceResult r;
  distance(a, Ta, b, Tb, req, r);
  return r;
}

void expect_finite(const DistanceResult& r) {
  EXPECT_TRUE(std::isfinite(r.distance)) << to_string(r.status);
  EXPECT_TRUE(r.point_a.allFinite());
  EXPECT_TRUE(r.point_b.allFinite());
  EXPECT_TRUE(r.normal.allFinite());
}

Iso3 at(const Vec3& p) {
  Iso3 T = Iso3::Identity();
  T.translation() = p;
  return T;
}

// Ericson 5.1.9: closest points of segments p1q1 and p2q2.
Scalar segment_distance(const Vec3& p1, const Vec3& q1, const Vec3& p2, const Vec3& q2) {
  const Vec3 d1 = q1 - p1, d2 = q2 - p2, r = p1 - p2;
  const Scalar a = d1.dot(d1), e = d2.dot(d2), f = d2.dot(r);
  Scalar s = 0, t = 0;
  const Scalar c = d1.dot(r), b = d1.dot(d2), denom = a * e - b * b;
  s = denom > 1e-15 ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
  t = (b * s + f) / e;
  if (t < 0) {
    t = 0;
    s = std::clamp(-c / a, 0.0, 1.0);
  } else if (t > 1) {
    t = 1;
    s = std::clamp((b - c) / a, 0.0, 1.0);
  }
  return ((p1 + d1 * s) - (p2 + d2 * t)).norm();
}

TEST(DistanceAnalytic, SphereSphere) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<Scalar> u(0.01, 0.5);
  for (int i = 0; i < kPairs; ++i) {
    const Scalar ra = u(rng), rb = u(rng);
    const Iso3 Ta = random_pose(rng, 1.0), Tb = random_pose(rng, 1.0);
    const auto a = ConvexShape::sphere(ra), b = ConvexShape::sphere(rb);
    const auto r = query(a, Ta, b, Tb);
    const Scalar expected = (Ta.translation() - Tb.translation()).norm() - ra - rb;
    ASSERT_NEAR(r.distance, expected, 1e-9) << "pair " << i;
    expect_finite(r);
    if (expected > 1e-9) {
      ASSERT_EQ(r.status, DistanceStatus::Separated);
      EXPECT_NEAR(surface_residual(a, Ta, r.point_a), 0.0, 1e-9);
      EXPECT_NEAR(surface_residual(b, Tb, r.point_b), 0.0, 1e-9);
      EXPECT_NEAR((r.point_a - r.point_b).norm(), r.distance, 1e-9);
    } else if (expected < -1e-9) {
      EXPECT_TRUE(counts_as_collision(r.status));
    }
  }
}

TEST(DistanceAnalytic, SphereBox) {
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<Scalar> u(0.01, 0.5);
  int checked = 0;
  for (int i = 0; i < kPairs; ++i) {
    const Scalar r0 = u(rng);
    const Vec3 size(u(rng), u(rng), u(rng));
    const Iso3 Ta = random_pose(rng, 1.0), Tb = random_pose(rng, 1.0);
    const auto a = ConvexShape::sphere(r0), b = ConvexShape::box(size);
    const Vec3 c = Tb.inverse() * Ta.translation();
    const Vec3 half = 0.5 * size;
    const Vec3 clamped = c.cwiseMax(-half).cwiseMin(half);
    if ((c - clamped).norm() < 1e-9) continue;  // centre inside: penetration, tested elsewhere
    ++checked;
    const Scalar expected = (c - clamped).norm() - r0;
    const auto r = query(a, Ta, b, Tb);
    ASSERT_NEAR(r.distance, expected, 1e-9) << "pair " << i;
    expect_finite(r);
    const auto rs = query(b, Tb, a, Ta);
    ASSERT_NEAR(rs.distance, r.distance, 1e-9) << "symmetry, pair " << i;
  }
  EXPECT_GT(checked, kPairs / 2);
}

TEST(DistanceAnalytic, CapsuleCapsule) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<Scalar> u(0.01, 0.4);
  for (int i = 0; i < kPairs; ++i) {
    const Scalar ra = u(rng), rb = u(rng), la = u(rng), lb = u(rng);
    const Iso3 Ta = random_pose(rng, 0.8), Tb = random_pose(rng, 0.8);
    const auto a = ConvexShape::capsule(ra, la), b = ConvexShape::capsule(rb, lb);
    const Scalar seg = segment_distance(Ta * Vec3(0, 0, -la / 2), Ta * Vec3(0, 0, la / 2),
                                        Tb * Vec3(0, 0, -lb / 2), Tb * Vec3(0, 0, lb / 2));
    const Scalar expected = seg - ra - rb;
    const auto r = query(a, Ta, b, Tb);
    expect_finite(r);
    if (seg > 1e-6) {
      ASSERT_NEAR(r.distance, expected, 1e-8) << "pair " << i;
    } else {
      EXPECT_TRUE(counts_as_collision(r.status));
    }
    if (expected > 1e-8) {
      EXPECT_NEAR(surface_residual(a, Ta, r.point_a), 0.0, 1e-8);
      EXPECT_NEAR(surface_residual(b, Tb, r.point_b), 0.0, 1e-8);
    }
  }
}

TEST(DistanceAnalytic, AlignedBoxes) {
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<Scalar> u(0.01, 0.6), p(-0.8, 0.8);
  int overlaps = 0;
  for (int i = 0; i < kPairs; ++i) {
    const Vec3 sa(u(rng), u(rng), u(rng)), sb(u(rng), u(rng), u(rng));
    const Vec3 ca(p(rng), p(rng), p(rng)), cb(p(rng), p(rng), p(rng));
    const Vec3 gap = (ca - cb).cwiseAbs() - 0.5 * (sa + sb);
    const auto a = ConvexShape::box(sa), b = ConvexShape::box(sb);
    const auto r = query(a, at(ca), b, at(cb));
    expect_finite(r);
    if (gap.maxCoeff() > 1e-9) {
      const Scalar expected = gap.cwiseMax(0.0).norm();
      ASSERT_NEAR(r.distance, expected, 1e-9) << "pair " << i;
    } else if (gap.maxCoeff() < -1e-9) {
      ++overlaps;
      ASSERT_EQ(r.status, DistanceStatus::Overlap) << "pair " << i;
      // EPA's depth is the minimum translation: the smallest axis overlap of aligned boxes;
      // moving B by it along the normal makes them touch.
      ASSERT_NEAR(-r.distance, -gap.maxCoeff(), 1e-9) << "pair " << i;
      const auto moved = query(a, at(ca), b, at(cb + (1e-6 - r.distance) * r.normal));
      ASSERT_GE(moved.distance, 0.0) << "pair " << i;
      ASSERT_LE(moved.distance, 2e-6) << "pair " << i;
    }
  }
  EXPECT_GT(overlaps, 100);
}

// Every combination of shape kinds against FCL (GJK, GST_INDEP).
class DistanceVsFcl : public ::testing::TestWithParam<std::pair<ShapeKind, ShapeKind>> {};

TEST_P(DistanceVsFcl, RandomPairs) {
  const auto [ka, kb] = GetParam();
  std::mt19937_64 rng(100 + 10 * static_cast<int>(ka) + static_cast<int>(kb));
  std::vector<ConvexShape> hulls;
  for (int i = 0; i < 24; ++i) hulls.push_back(testing::random_hull(rng, 8 + 12 * i, 0.3));
  std::vector<std::shared_ptr<fcl::CollisionGeometryd>> fcl_hulls;
  for (const auto& h : hulls) fcl_hulls.push_back(oracle::to_fcl(h));
  const auto fcl_of = [&](const ConvexShape& s) {
    if (s.kind() == ShapeKind::Hull) {
      for (std::size_t i = 0; i < hulls.size(); ++i) {
        if (hulls[i].hull_data() == s.hull_data()) return fcl_hulls[i];
      }
    }
    return oracle::to_fcl(s);
  };
  int separated = 0, overlapping = 0, fcl_off = 0;
  Scalar worst = 0.0;
  for (int i = 0; i < kPairs; ++i) {
    const auto a = random_shape(rng, ka, hulls), b = random_shape(rng, kb, hulls);
    const Iso3 Ta = random_pose(rng, 0.7), Tb = random_pose(rng, 0.7);
    const auto r = query(a, Ta, b, Tb);
    expect_finite(r);
    fcl::CollisionObjectd oa(fcl_of(a), oracle::to_fcl(Ta)), ob(fcl_of(b), oracle::to_fcl(Tb));
    const double d_fcl = oracle::fcl_distance(oa, ob);
    if (d_fcl > 1e-5 && r.status == DistanceStatus::Overlap) {
      // FCL's GJK misses some near-contact overlaps of curved shapes. Certify ours with a point
      // inside both shapes (the middle of the EPA witnesses, inside both for most pairs) or
      // with a second, independent solver (libccd's MPR through FCL) that sees the overlap.
      const Vec3 mid = 0.5 * (r.point_a + r.point_b);
      const bool common_point =
          surface_residual(a, Ta, mid) <= 1e-9 && surface_residual(b, Tb, mid) <= 1e-9;
      ASSERT_TRUE(common_point || oracle::fcl_collide(oa, ob, fcl::GST_LIBCCD))
          << "pair " << i << " fcl " << d_fcl << " ours " << r.distance;
      ++fcl_off;
    } else if (d_fcl > 1e-5) {
      ++separated;
      ASSERT_EQ(r.status, DistanceStatus::Separated)
          << "pair " << i << " " << to_string(r.status) << " d=" << r.distance << " fcl=" << d_fcl
          << "\nA " << a.params().transpose() << "\n"
          << Ta.matrix() << "\nB " << b.params().transpose() << "\n"
          << Tb.matrix();
      // Witness points on the surfaces, their distance the reported one; the normal's
      // separating plane proves the lower bound (optimality certificate, independent of GJK).
      // Curved rims: witnesses are chords of support points, inside by ~ tolerance x distance.
      const auto cert =
          testing::certify(a, Ta, b, Tb, r.point_a, r.point_b, r.normal, 1e-6 + 2e-6 * r.distance);
      ASSERT_NEAR(cert.upper, r.distance, 1e-7)
          << "pair " << i << " residuals " << surface_residual(a, Ta, r.point_a) << " "
          << surface_residual(b, Tb, r.point_b);
      ASSERT_GE(cert.lower,
                r.distance - (1e-7 + 2e-6 * (r.distance + a.inflation() + b.inflation())))
          << "pair " << i;
      const Scalar tol = 1e-6 + 1e-5 * d_fcl;
      if (std::abs(r.distance - d_fcl) > tol) {
        // Disagreement: ours is certified above (within tolerance); FCL is the one off.
        ASSERT_LT(r.distance, d_fcl) << to_string(ka) << "-" << to_string(kb) << " pair " << i;
        ++fcl_off;
      } else {
        worst = std::max(worst, std::abs(r.distance - d_fcl));
      }
      // Symmetry (each direction converges to the relative tolerance).
      const auto rs = query(b, Tb, a, Ta);
      // The tolerance is relative to the core distance (radii excluded).
      const Scalar core = r.distance + a.inflation() + b.inflation();
      ASSERT_NEAR(rs.distance, r.distance, 1e-9 + 2e-6 * core) << "pair " << i;
    } else if (oracle::fcl_collide(oa, ob)) {
      // Deep enough that FCL is sure: we must report a collision, never a clearance.
      ++overlapping;
      if (r.distance > 1e-6) {
        // FCL collide has its own tolerance near contact; only a clear miss is a failure.
        ASSERT_LT(r.distance, 1e-4) << "pair " << i << " status " << to_string(r.status);
      }
    }
  }
  RecordProperty("separated", separated);
  RecordProperty("overlapping", overlapping);
  EXPECT_GT(separated, kPairs / 5);
  // FCL's own GJK misses sometimes (boxes, thin shapes); it must stay rare.
  EXPECT_LT(fcl_off, kPairs / 50);
  std::printf(
      "%s-%s: %d separated (worst |ours - fcl| %.3g m where they agree; FCL off, ours "
      "certified: %d), %d overlapping\n",
      to_string(ka), to_string(kb), separated, worst, fcl_off, overlapping);
}

INSTANTIATE_TEST_SUITE_P(AllKinds, DistanceVsFcl, ::testing::ValuesIn(testing::all_kind_pairs()),
                         [](const auto& info) { return testing::kind_pair_name(info.param); });

TEST(DistanceProperties, NonNegativeWhenSeparatedAndNeverNan) {
  std::mt19937_64 rng(7);
  std::vector<ConvexShape> hulls;
  for (int i = 0; i < 8; ++i) hulls.push_back(testing::random_hull(rng, 40 + 60 * i, 0.3));
  const ShapeKind ks[] = {ShapeKind::Sphere,  ShapeKind::Box,  ShapeKind::Cylinder,
                          ShapeKind::Capsule, ShapeKind::Cone, ShapeKind::Hull};
  for (int i = 0; i < kPairs; ++i) {
    const auto a = random_shape(rng, ks[i % 6], hulls),
               b = random_shape(rng, ks[(i / 6) % 6], hulls);
    const Iso3 Ta = random_pose(rng, 0.5), Tb = random_pose(rng, 0.5);
    const auto r = query(a, Ta, b, Tb);
    expect_finite(r);
    if (r.status == DistanceStatus::Separated) {
      ASSERT_GT(r.distance, 0.0);
    }
    if (r.status == DistanceStatus::Overlap) {
      ASSERT_LT(r.distance, 0.0);
    }
  }
}

TEST(DistanceProperties, WarmStartGivesTheSameAnswer) {
  std::mt19937_64 rng(8);
  const auto a = testing::random_hull(rng, 600, 0.3), b = testing::random_hull(rng, 900, 0.3);
  GjkCache cache;
  Iso3 Ta = Iso3::Identity(), Tb = at(Vec3(0.8, 0, 0));
  for (int i = 0; i < 2000; ++i) {
    Tb = Tb * Eigen::AngleAxisd(0.01, Vec3(0.3, 0.5, 0.8).normalized());
    Tb.translation() = Vec3(0.7 + 0.2 * std::sin(0.01 * i), 0.1 * std::cos(0.02 * i), 0.0);
    DistanceResult warm, cold;
    distance(a, Ta, b, Tb, {}, warm, &cache);
    distance(a, Ta, b, Tb, {}, cold, nullptr);
    ASSERT_EQ(warm.status, cold.status) << i;
    ASSERT_NEAR(warm.distance, cold.distance, 1e-6 * std::max(1.0, cold.distance)) << i;
  }
}

TEST(DistanceThreshold, EarlyExitIsALowerBound) {
  std::mt19937_64 rng(9);
  std::vector<ConvexShape> hulls;
  for (int i = 0; i < 8; ++i) hulls.push_back(testing::random_hull(rng, 100, 0.2));
  int early = 0;
  for (int i = 0; i < kPairs; ++i) {
    const auto a = random_shape(rng, ShapeKind::Hull, hulls),
               b = random_shape(rng, ShapeKind::Box, hulls);
    const Iso3 Ta = random_pose(rng, 1.0), Tb = random_pose(rng, 1.0);
    DistanceRequest req;
    req.threshold = 0.2;
    const auto fast = query(a, Ta, b, Tb, req);
    const auto exact = query(a, Ta, b, Tb);
    if (fast.status == DistanceStatus::BeyondThreshold) {
      ++early;
      ASSERT_GT(exact.distance, 0.2 - 1e-9);
      ASSERT_LE(fast.distance, exact.distance + 1e-9);
      ASSERT_GE(fast.distance, 0.2);
      EXPECT_LE(fast.iterations, exact.iterations);
    } else {
      ASSERT_NEAR(fast.distance, exact.distance, 1e-9);
    }
    ASSERT_EQ(closer_than(a, Ta, b, Tb, 0.2), exact.distance < 0.2) << i;
  }
  EXPECT_GT(early, kPairs / 4);
}

// ---- Pinned failure cases of convex collision libraries (docs/reference-data.md) ----

TEST(DistancePinned, BoxesFarApartAlongOneAxis) {
  const auto a = ConvexShape::box(Vec3(1, 1, 1)), b = ConvexShape::box(Vec3(1, 1, 1));
  for (int axis = 0; axis < 3; ++axis) {
    Vec3 c = Vec3::Zero();
    c[axis] = 4.0;
    const auto r = query(a, Iso3::Identity(), b, at(c));
    EXPECT_EQ(r.status, DistanceStatus::Separated);
    EXPECT_NEAR(r.distance, 3.0, 1e-12) << "not sqrt(10)";
    // Also with a 90 degree turn (same box), and the warm-started repeat.
    Iso3 T = at(c);
    T.linear() = Eigen::AngleAxisd(kPi / 2, Vec3::UnitZ()).toRotationMatrix();
    GjkCache cache;
    for (int k = 0; k < 3; ++k) {
      DistanceResult rr;
      distance(a, Iso3::Identity(), b, T, {}, rr, &cache);
      EXPECT_NEAR(rr.distance, 3.0, 1e-12);
    }
  }
}

TEST(DistancePinned, ThinBoxVsRotatedBoxHasFiniteWitnesses) {
  const auto thin = ConvexShape::box(Vec3(1.0, 1.0, 1e-5));
  const auto b = ConvexShape::box(Vec3(0.2, 0.2, 0.2));
  std::mt19937_64 rng(11);
  for (int i = 0; i < 1000; ++i) {
    Iso3 T = random_pose(rng, 0.3);
    T.translation().z() = 0.2 + 0.1 * (i % 7);
    const auto r = query(thin, Iso3::Identity(), b, T);
    expect_finite(r);
    // The slab covers |x|,|y| <= 0.5 and every corner of b projects inside it: the distance is
    // the lowest corner's height above the slab's top face.
    Scalar low = std::numeric_limits<Scalar>::infinity();
    for (const Vec3& c : b.core_points()) low = std::min(low, (T * c).z());
    ASSERT_NEAR(r.distance, low - 0.5e-5, 1e-9) << i;
    EXPECT_NEAR(testing::surface_residual(thin, Iso3::Identity(), r.point_a), 0.0, 1e-9);
  }
}

TEST(DistancePinned, KissingAndSlightlyRotatedBoxesAtSubEpsilonSeparation) {
  const auto a = ConvexShape::box(Vec3(1, 1, 1)), b = ConvexShape::box(Vec3(1, 1, 1));
  for (Scalar gap : {1e-12, 1e-10, 0.0, -1e-12, -1e-10}) {
    for (Scalar angle : {0.0, 1e-9, 1e-6, 1e-3}) {
      Iso3 T = at(Vec3(0.3, -0.2, 1.0 + gap));
      T.linear() = Eigen::AngleAxisd(angle, Vec3(1, 1, 0).normalized()).toRotationMatrix();
      const auto r = query(a, Iso3::Identity(), b, T);
      expect_finite(r);
      EXPECT_NE(r.status, DistanceStatus::PenetrationFailed) << gap << " " << angle;
      EXPECT_NE(r.status, DistanceStatus::IterationLimit) << gap << " " << angle;
      if (angle == 0.0) {
        // GJK and the penetration stage agree: contact within 1e-9, no phantom clearance.
        EXPECT_NEAR(r.distance, gap > 0 ? gap : 0.0, 1e-9) << gap;
      } else {
        // Rotated: a corner dips below the face: the pair overlaps by at most 1 mm.
        EXPECT_LE(r.distance, 1e-9);
        EXPECT_GE(r.distance, -1e-3);
      }
    }
  }
}

TEST(DistancePinned, IterationLimitIsNotSeparated) {
  std::mt19937_64 rng(12);
  const auto a = testing::random_hull(rng, 500, 0.3), b = testing::random_hull(rng, 500, 0.3);
  DistanceRequest req;
  req.max_iterations = 2;
  req.rel_tolerance = 1e-15;
  req.abs_tolerance = 0.0;
  int limited = 0;
  for (int i = 0; i < 200; ++i) {
    const auto r = query(a, random_pose(rng, 0.1), b, at(Vec3(0.9, 0, 0)), req);
    expect_finite(r);
    if (r.status == DistanceStatus::IterationLimit) {
      ++limited;
      EXPECT_TRUE(counts_as_collision(r.status));
    }
  }
  EXPECT_GT(limited, 100);
  EXPECT_TRUE(closer_than(a, Iso3::Identity(), b, Iso3::Identity(), 0.0));
}

TEST(DistancePinned, StackedCubesFaceToFace) {
  const auto a = ConvexShape::box(Vec3(1, 1, 1)), b = ConvexShape::box(Vec3(1, 1, 1));
  for (Scalar overlap : {0.1, 0.5, 1e-6}) {
    const auto r = query(a, Iso3::Identity(), b, at(Vec3(0, 0, 1.0 - overlap)));
    expect_finite(r);
    EXPECT_EQ(r.status, DistanceStatus::Overlap) << overlap;
    EXPECT_NEAR(r.distance, -overlap, 1e-6) << "depth 0 is the known bug";
    EXPECT_NEAR(std::abs(r.normal.z()), 1.0, 1e-6) << "NaN direction is the known bug";
  }
  // Exactly coincident cubes: deepest case, still finite.
  const auto r = query(a, Iso3::Identity(), b, Iso3::Identity());
  expect_finite(r);
  EXPECT_EQ(r.status, DistanceStatus::Overlap);
  EXPECT_NEAR(r.distance, -1.0, 1e-6);
}

TEST(DistancePinned, TouchingBoxesHaveAFiniteDirection) {
  const auto a = ConvexShape::box(Vec3(1, 1, 1)), b = ConvexShape::box(Vec3(1, 1, 1));
  for (const Vec3& c :
       {Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(1, 1, 0), Vec3(1, 1, 1), Vec3(0.5, 0, 1)}) {
    const auto r = query(a, Iso3::Identity(), b, at(c));
    expect_finite(r);
    EXPECT_EQ(r.status, DistanceStatus::Touching);
    EXPECT_EQ(r.distance, 0.0);
    EXPECT_NEAR(r.normal.norm(), 1.0, 1e-9);
  }
}

TEST(DistancePinned, CylinderPenetrationTerminates) {
  const auto a = ConvexShape::cylinder(0.2, 0.5), b = ConvexShape::cylinder(0.2, 0.5);
  std::mt19937_64 rng(13);
  // Coincident, coaxial, tilted and tiny-offset cylinders: every query returns, finite.
  std::vector<Iso3> poses = {Iso3::Identity(), at(Vec3(0, 0, 1e-12)), at(Vec3(1e-9, 0, 0.3))};
  for (int i = 0; i < 500; ++i) poses.push_back(random_pose(rng, 0.05));
  for (const auto& T : poses) {
    const auto r = query(a, Iso3::Identity(), b, T);
    expect_finite(r);
    EXPECT_TRUE(counts_as_collision(r.status)) << to_string(r.status);
    EXPECT_LT(r.distance, 0.0);
    EXPECT_GE(r.distance, -1.0);  // no deeper than A - B extends (height 1.0)
  }
}

TEST(DistancePinned, NearlyParallelNearlyTouchingBoxes) {
  const auto a = ConvexShape::box(Vec3(1, 1, 1)), b = ConvexShape::box(Vec3(1, 1, 1));
  for (Scalar theta : {1e-6, 1e-4, 1e-2}) {
    for (Scalar gap : {1e-6, 1e-4, 1e-3}) {
      const Scalar lift = 0.5 * (std::cos(theta) + std::sin(theta));
      Iso3 T = at(Vec3(0, 0, 0.5 + lift + gap));
      T.linear() = Eigen::AngleAxisd(theta, Vec3::UnitX()).toRotationMatrix();
      DistanceRequest loose;
      loose.rel_tolerance = 1e-3;  // loose tolerance must not spoil a tiny distance
      const auto r = query(a, Iso3::Identity(), b, T, loose);
      EXPECT_NEAR(r.distance, gap, 1e-3 * gap + 1e-12) << theta << " " << gap;
      const auto exact = query(a, Iso3::Identity(), b, T);
      EXPECT_NEAR(exact.distance, gap, 1e-6 * gap + 1e-12) << theta << " " << gap;
    }
  }
}

TEST(DistancePinned, VertexVertexTouchingIsFinite) {
  const std::vector<Vec3> pa = {{0, 0, 0}, {-1, 0, 0}, {0, -1, 0}, {0, 0, -1}};
  const std::vector<Vec3> pb = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  const auto a = *ConvexShape::hull(pa), b = *ConvexShape::hull(pb);
  const auto r = query(a, Iso3::Identity(), b, Iso3::Identity());
  expect_finite(r);
  EXPECT_EQ(r.status, DistanceStatus::Touching);
  EXPECT_EQ(r.distance, 0.0);
  const auto s = query(a, Iso3::Identity(), b, at(Vec3(1e-3, 1e-3, 1e-3)));
  EXPECT_NEAR(s.distance, std::sqrt(3.0) * 1e-3, 1e-12);
  // Box corners touching.
  const auto c = ConvexShape::box(Vec3(1, 1, 1));
  const auto t = query(c, Iso3::Identity(), c, at(Vec3(1, 1, 1)));
  expect_finite(t);
  EXPECT_EQ(t.distance, 0.0);
}

TEST(DistancePinned, LargeCoordinateOffsetsKeepPrecision) {
  std::mt19937_64 rng(14);
  std::vector<ConvexShape> hulls;
  for (int i = 0; i < 4; ++i) hulls.push_back(testing::random_hull(rng, 80, 0.3));
  const ShapeKind ks[] = {ShapeKind::Box, ShapeKind::Cylinder, ShapeKind::Capsule, ShapeKind::Hull};
  for (int i = 0; i < 2000; ++i) {
    const auto a = random_shape(rng, ks[i % 4], hulls),
               b = random_shape(rng, ks[(i / 4) % 4], hulls);
    const Iso3 Ta = random_pose(rng, 0.6), Tb = random_pose(rng, 0.6);
    const Vec3 off(1e5, -1e5, 1e5);
    Iso3 Ta2 = Ta, Tb2 = Tb;
    Ta2.translation() += off;
    Tb2.translation() += off;
    const auto r0 = query(a, Ta, b, Tb), r1 = query(a, Ta2, b, Tb2);
    if (r0.status == DistanceStatus::Separated) {
      ASSERT_NEAR(r1.distance, r0.distance, 1e-9 + 2e-6 * r0.distance) << i;
      // Witnesses may legitimately differ on parallel faces: certify them instead.
      const auto cert = testing::certify(a, Ta2, b, Tb2, r1.point_a, r1.point_b, r1.normal, 1e-6);
      ASSERT_NEAR(cert.upper, r1.distance, 1e-8) << i;
      const Scalar core = r1.distance + a.inflation() + b.inflation();
      ASSERT_GE(cert.lower, r1.distance - (1e-9 + 2e-6 * core)) << i;
    }
  }
}

TEST(DistancePinned, SizeRatio25) {
  const auto big = ConvexShape::box(Vec3(5, 5, 5));
  const auto small = ConvexShape::sphere(0.1);  // 25x smaller diameter... ratio 25 in size
  const auto tiny_box = ConvexShape::box(Vec3(0.2, 0.2, 0.2));
  std::mt19937_64 rng(15);
  std::uniform_real_distribution<Scalar> u(-3.0, 3.0);
  for (int i = 0; i < 2000; ++i) {
    const Vec3 c(u(rng), u(rng), u(rng));
    const Vec3 cl = c.cwiseMax(Vec3::Constant(-2.5)).cwiseMin(Vec3::Constant(2.5));
    const Scalar out = (c - cl).norm();
    const auto r = query(big, Iso3::Identity(), small, at(c));
    if (out > 1e-9) {
      ASSERT_NEAR(r.distance, out - 0.1, 1e-9) << i;
    } else {
      ASSERT_TRUE(counts_as_collision(r.status));
    }
    Iso3 T = random_pose(rng, 0.0);
    T.translation() = c;
    const auto rb = query(big, Iso3::Identity(), tiny_box, T);
    if (rb.status == DistanceStatus::Separated) {
      // FCL gets some of these wrong (the known failure); the certificate decides.
      const auto cert =
          testing::certify(big, Iso3::Identity(), tiny_box, T, rb.point_a, rb.point_b, rb.normal);
      ASSERT_NEAR(cert.upper, rb.distance, 1e-9) << i;
      ASSERT_GE(cert.lower, rb.distance - 1e-6) << i;
    }
  }
}

TEST(DistanceErrors, InvalidInputIsACollision) {
  const auto a = ConvexShape::sphere(0.1);
  Iso3 bad = Iso3::Identity();
  bad.translation().x() = std::nan("");
  const auto r = query(a, Iso3::Identity(), a, bad);
  EXPECT_EQ(r.status, DistanceStatus::InvalidInput);
  EXPECT_TRUE(counts_as_collision(r.status));
  EXPECT_TRUE(std::isfinite(r.distance));
  const auto neg = ConvexShape::box(Vec3(-1, 1, 1));
  EXPECT_FALSE(neg.valid());
  EXPECT_EQ(query(neg, Iso3::Identity(), a, at(Vec3(5, 0, 0))).status,
            DistanceStatus::InvalidInput);
  for (auto s :
       {DistanceStatus::NotRun, DistanceStatus::Separated, DistanceStatus::Touching,
        DistanceStatus::BeyondThreshold, DistanceStatus::Overlap, DistanceStatus::PenetrationFailed,
        DistanceStatus::IterationLimit, DistanceStatus::InvalidInput}) {
    EXPECT_STRNE(to_string(s), "unknown");
  }
}

TEST(DistanceMargin, MarginShiftsTheDistance) {
  std::mt19937_64 rng(16);
  for (int i = 0; i < 1000; ++i) {
    const Vec3 size(0.2, 0.3, 0.4);
    const auto a = ConvexShape::box(size), am = ConvexShape::box(size, 0.01);
    const auto b = ConvexShape::cylinder(0.1, 0.3), bm = ConvexShape::cylinder(0.1, 0.3, 0.02);
    const Iso3 Ta = random_pose(rng, 0.8), Tb = random_pose(rng, 0.8);
    const auto r = query(a, Ta, b, Tb), rm = query(am, Ta, bm, Tb);
    if (r.distance > 0.03 + 1e-6) {
      ASSERT_NEAR(rm.distance, r.distance - 0.03, 1e-9) << i;
    }
  }
}

}  // namespace
}  // namespace vigil::geometry
