// EPA penetration depth: the translation certificate, FCL's signed distance as oracle, shipped and
// foreign meshes (Debian's assimp-testmodels) at seeded random poses.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "fcl_oracle.hpp"
#include "test_support.hpp"
#include "vigil/cell/cell_model.hpp"
#include "vigil/geometry/distance.hpp"

namespace vigil::geometry {
namespace {

using testing::random_pose;
using testing::random_shape;

DistanceResult query(const ConvexShape& a, const Iso3& Ta, const ConvexShape& b, const Iso3& Tb) {
  DistanceResult r;
  distance(a, Ta, b, Tb, DistanceRequest{}, r);
  return r;
}

Iso3 shifted(const Iso3& T, const Vec3& d) {
  Iso3 S = T;
  S.translation() += d;
  return S;
}

// FCL's signed distance (enable_signed_distance, libccd's GJK + EPA inside FCL): depth and
// normal; false when FCL reports no penetration. FCL's contact depths (collide with contacts)
// are not usable as an oracle: FCL 0.7 returns negative "depths" for most convex pairs.
bool fcl_penetration(const fcl::CollisionObjectd& a, const fcl::CollisionObjectd& b, Scalar& depth,
                     Vec3& normal) {
  fcl::DistanceRequestd req;
  req.enable_signed_distance = true;
  req.enable_nearest_points = true;
  req.gjk_solver_type = fcl::GST_LIBCCD;
  req.distance_tolerance = 1e-9;
  fcl::DistanceResultd res;
  fcl::distance(&a, &b, req, res);
  if (!(res.min_distance < 0.0)) return false;
  depth = -res.min_distance;
  normal = res.nearest_points[1] - res.nearest_points[0];
  return std::isfinite(depth) && normal.allFinite();
}

struct Tally {
  int overlaps = 0, agree = 0, fcl_off = 0, fcl_missed = 0;
  Scalar worst_gap = 0.0, worst_agree = 0.0;
};

constexpr Scalar kRelEps = 1e-3;  // "(1 - eps) depth does not separate"

// The properties every overlapping result must have; FCL compared where it sees the contact.
void check_overlap(const ConvexShape& a, const Iso3& Ta, const ConvexShape& b, const Iso3& Tb,
                   const fcl::CollisionObjectd* fa, const fcl::CollisionObjectd* fb,
                   const std::string& what, Tally& t, std::mt19937_64& rng) {
  const auto r = query(a, Ta, b, Tb);
  ASSERT_TRUE(std::isfinite(r.distance)) << what;
  if (r.status != DistanceStatus::Overlap) {
    ASSERT_NE(r.status, DistanceStatus::PenetrationFailed)
        << what << " iterations " << r.iterations << " d " << r.distance << " gap " << r.depth_gap;
    return;
  }
  ++t.overlaps;
  const Scalar depth = -r.distance;
  const Vec3 n = r.normal;
  ASSERT_NEAR(n.norm(), 1.0, 1e-9) << what;
  ASSERT_GE(r.depth_gap, 0.0) << what;
  // EPA: 1e-6 of the depth; round cores: GJK's tolerance on the core distance (1e-6, a few
  // times that where curved cores end GJK on a repeated support point).
  ASSERT_LE(r.depth_gap, 2e-8 + 1e-5 * (depth + a.inflation() + b.inflation())) << what;
  t.worst_gap = std::max(t.worst_gap, r.depth_gap);
  // Moving B by depth (+ a hair) along the normal separates the pair (GJK distance > 0) ...
  const auto out = query(a, Ta, b, shifted(Tb, (depth * (1 + 1e-6) + 1e-7) * n));
  ASSERT_EQ(out.status, DistanceStatus::Separated)
      << what << " depth " << depth << " d after " << out.distance << " gap " << r.depth_gap
      << " it " << r.iterations;
  ASSERT_GT(out.distance, 0.0) << what;
  // ... and by (1 - eps) of the certified lower bound (depth - depth_gap) it does not.
  const Scalar lower = depth - r.depth_gap;
  if (depth > 1e-5) {
    const auto in = query(a, Ta, b, shifted(Tb, lower * (1 - kRelEps) * n));
    ASSERT_TRUE(counts_as_collision(in.status))
        << what << " depth " << depth << " left " << to_string(in.status) << " " << in.distance;
  }
  // Minimality, independent of EPA's bookkeeping: (1 - eps) depth along random directions
  // never separates either.
  if (depth > 1e-5) {
    std::normal_distribution<Scalar> g(0.0, 1.0);
    for (int k = 0; k < 4; ++k) {
      const Vec3 u = Vec3(g(rng), g(rng), g(rng)).normalized();
      const auto in = query(a, Ta, b, shifted(Tb, lower * (1 - kRelEps) * u));
      ASSERT_TRUE(counts_as_collision(in.status)) << what << " direction " << u.transpose();
    }
  }
  if (fa == nullptr || fb == nullptr) return;
  Scalar fd = 0;
  Vec3 fn;
  if (!fcl_penetration(*fa, *fb, fd, fn)) {
    ++t.fcl_missed;
    return;
  }
  const Scalar tol = 1e-6 + 1e-4 * depth;
  if (std::abs(fd - depth) <= tol) {
    ++t.agree;
    t.worst_agree = std::max(t.worst_agree, std::abs(fd - depth));
    return;
  }
  // Disagreement. If FCL's depth is smaller, its translation (either sign of its normal) must
  // fail to separate, or ours is not the minimum.
  if (fd < depth * (1 - kRelEps) && fn.norm() > 0.5) {
    const Vec3 u = fn.normalized();
    for (const Scalar sign : {1.0, -1.0}) {
      const auto moved = query(a, Ta, b, shifted(Tb, sign * (fd * (1 + 1e-6) + 1e-7) * u));
      ASSERT_TRUE(counts_as_collision(moved.status))
          << what << ": FCL's smaller depth " << fd << " separates; ours " << depth;
    }
  }
  ++t.fcl_off;
}

void report(const char* name, const Tally& t) {
  std::printf(
      "%s: %d overlaps, %d agree with FCL (worst %.3g m), FCL off %d (ours certified), "
      "FCL saw no contact %d, worst depth gap %.3g m\n",
      name, t.overlaps, t.agree, t.worst_agree, t.fcl_off, t.fcl_missed, t.worst_gap);
}

class PenetrationVsFcl : public ::testing::TestWithParam<std::pair<ShapeKind, ShapeKind>> {};

TEST_P(PenetrationVsFcl, CertifiedAndMatchesFclEpa) {
  const auto [ka, kb] = GetParam();
  std::mt19937_64 rng(500 + 10 * static_cast<int>(ka) + static_cast<int>(kb));
  std::vector<ConvexShape> hulls;
  for (int i = 0; i < 12; ++i) hulls.push_back(testing::random_hull(rng, 8 + 24 * i, 0.3));
  // FCL 0.7's signed distance (libccd EPA) aborts on an internal assertion for spheres,
  // capsules and curved-curved pairs; it is the oracle where a box or hull is involved.
  const auto polytope = [](ShapeKind k) { return k == ShapeKind::Box || k == ShapeKind::Hull; };
  const auto round = [](ShapeKind k) { return k == ShapeKind::Sphere || k == ShapeKind::Capsule; };
  const bool fcl_usable = (polytope(ka) || polytope(kb)) && !round(ka) && !round(kb);
  Tally t;
  for (int i = 0; i < 3000; ++i) {
    const auto a = random_shape(rng, ka, hulls), b = random_shape(rng, kb, hulls);
    const Iso3 Ta = random_pose(rng, 0.25), Tb = random_pose(rng, 0.25);
    const fcl::CollisionObjectd fa(oracle::to_fcl(a), oracle::to_fcl(Ta));
    const fcl::CollisionObjectd fb(oracle::to_fcl(b), oracle::to_fcl(Tb));
    check_overlap(a, Ta, b, Tb, fcl_usable ? &fa : nullptr, fcl_usable ? &fb : nullptr,
                  "pair " + std::to_string(i), t, rng);
    if (::testing::Test::HasFatalFailure()) return;
  }
  report((std::string(to_string(ka)) + "-" + to_string(kb)).c_str(), t);
  EXPECT_GT(t.overlaps, 300);
  if (fcl_usable) {
    EXPECT_GT(t.agree, t.overlaps * 9 / 10);
  }
  // FCL's EPA is off on some curved-shape pairs (its own tolerance); it must stay rare.
  EXPECT_LT(t.fcl_off, t.overlaps / 20 + 2);
}

INSTANTIATE_TEST_SUITE_P(AllKinds, PenetrationVsFcl, ::testing::ValuesIn(testing::all_kind_pairs()),
                         [](const auto& info) { return testing::kind_pair_name(info.param); });

// Hulls of mesh files, scaled to about 0.3 m, at random overlapping poses.
void mesh_battery(const std::vector<std::filesystem::path>& files, const char* name, int poses,
                  Scalar extent) {
  std::vector<ConvexShape> shapes;
  std::vector<std::shared_ptr<fcl::CollisionGeometryd>> fcl_shapes;
  std::vector<std::string> names;
  for (const auto& f : files) {
    auto raw = ConvexShape::from_mesh_file(f);
    if (!raw || !raw->valid()) continue;
    const Scalar size = std::max(raw->size_scale(), Scalar(1e-9));
    auto s = ConvexShape::from_mesh_file(f, Vec3::Constant(0.3 / size));
    if (!s || !s->valid()) continue;
    shapes.push_back(*s);
    fcl_shapes.push_back(oracle::to_fcl(*s));
    names.push_back(f.filename().string());
  }
  ASSERT_GE(shapes.size(), 2u) << name << ": fewer than two usable meshes";
  std::mt19937_64 rng(77);
  std::uniform_int_distribution<std::size_t> pick(0, shapes.size() - 1);
  Tally t;
  for (int i = 0; i < poses; ++i) {
    const std::size_t ia = pick(rng), ib = pick(rng);
    const Iso3 Ta = random_pose(rng, extent), Tb = random_pose(rng, extent);
    const fcl::CollisionObjectd fa(fcl_shapes[ia], oracle::to_fcl(Ta));
    const fcl::CollisionObjectd fb(fcl_shapes[ib], oracle::to_fcl(Tb));
    check_overlap(shapes[ia], Ta, shapes[ib], Tb, &fa, &fb,
                  names[ia] + " vs " + names[ib] + " pose " + std::to_string(i), t, rng);
    if (::testing::Test::HasFatalFailure()) return;
  }
  std::printf("%zu meshes. ", shapes.size());
  report(name, t);
  EXPECT_GT(t.overlaps, poses / 8);
  EXPECT_GT(t.agree, t.overlaps * 9 / 10);
  EXPECT_LT(t.fcl_off, t.overlaps / 20 + 2);
}

TEST(PenetrationMeshes, ShippedReferenceCellMeshes) {
  std::vector<std::filesystem::path> files;
  for (const char* m : {"link1.stl", "link2.stl", "link3.stl", "link4.stl"}) {
    files.push_back(cell::reference_cell_dir() / "meshes" / m);
  }
  mesh_battery(files, "reference cell meshes", 3000, 0.1);
}

// Debian's assimp-testmodels (installed by ./vigil deps): STL and OBJ models of all kinds.
TEST(PenetrationMeshes, AssimpTestModels) {
  const std::filesystem::path root = "/usr/share/assimp/models";
  std::vector<std::filesystem::path> files;
  std::error_code ec;
  for (const char* sub : {"STL", "OBJ"}) {  // not invalid/: those are parser tests
    if (!std::filesystem::is_directory(root / sub, ec)) continue;
    for (const auto& e : std::filesystem::directory_iterator(root / sub, ec)) {
      const std::string ext = e.path().extension().string();
      if (e.is_regular_file() && (ext == ".stl" || ext == ".STL" || ext == ".obj")) {
        files.push_back(e.path());
      }
    }
  }
  if (files.size() < 2) {
    GTEST_SKIP() << "no STL/OBJ models under " << root
                 << " (Debian package assimp-testmodels; ./vigil deps installs it)";
  }
  std::sort(files.begin(), files.end());
  mesh_battery(files, "assimp test models", 4000, 0.2);
}

// depth_upper_bound along any direction: at least EPA's depth, and moving B by it (+ a hair)
// along that direction separates the pair; along EPA's own normal it is the depth.
TEST(PenetrationBound, SupportOverlapBoundsTheDepthAlongAnyDirection) {
  std::mt19937_64 rng(77);
  std::vector<ConvexShape> hulls;
  for (int i = 0; i < 8; ++i) hulls.push_back(testing::random_hull(rng, 8 + 24 * i, 0.3));
  const ShapeKind kinds[] = {ShapeKind::Sphere, ShapeKind::Box, ShapeKind::Capsule,
                             ShapeKind::Cylinder, ShapeKind::Hull};
  std::normal_distribution<Scalar> g(0.0, 1.0);
  int overlaps = 0;
  for (int i = 0; i < 4000; ++i) {
    const auto a = random_shape(rng, kinds[i % 5], hulls);
    const auto b = random_shape(rng, kinds[(i / 5) % 5], hulls);
    const Iso3 Ta = random_pose(rng, 0.25), Tb = random_pose(rng, 0.25);
    const auto r = query(a, Ta, b, Tb);
    if (r.status != DistanceStatus::Overlap) continue;
    ++overlaps;
    const Scalar depth = -r.distance;
    const Scalar at_normal = depth_upper_bound(a, Ta, b, Tb, r.normal);
    ASSERT_NEAR(at_normal, depth, 1e-7 + 1e-5 * depth) << i;
    for (int k = 0; k < 3; ++k) {
      const Vec3 u = Vec3(g(rng), g(rng), g(rng)).normalized();
      const Scalar bound = depth_upper_bound(a, Ta, b, Tb, u);
      ASSERT_GE(bound, depth - r.depth_gap - 1e-9) << i;
      const auto out = query(a, Ta, b, shifted(Tb, (bound * (1 + 1e-6) + 1e-7) * u));
      ASSERT_EQ(out.status, DistanceStatus::Separated) << i << " bound " << bound;
    }
  }
  EXPECT_GT(overlaps, 500);
}

TEST(PenetrationPinned, CoincidentAndFlatCores) {
  // Identical spheres (point cores coincide), crossing capsules (flat core difference),
  // coincident boxes: exact depths, unit normals, certified.
  struct Case {
    ConvexShape a, b;
    Iso3 Tb;
    Scalar depth;
  };
  Iso3 crossed = Iso3::Identity();
  crossed.linear() = Eigen::AngleAxisd(kPi / 2, Vec3::UnitX()).toRotationMatrix();
  const std::vector<Case> cases = {
      {ConvexShape::sphere(0.1), ConvexShape::sphere(0.2), Iso3::Identity(), 0.3},
      {ConvexShape::capsule(0.05, 0.4), ConvexShape::capsule(0.05, 0.4), crossed, 0.1},
      {ConvexShape::box(Vec3(1, 2, 3)), ConvexShape::box(Vec3(1, 2, 3)), Iso3::Identity(), 1.0},
      {ConvexShape::sphere(0.1), ConvexShape::capsule(0.1, 0.5), Iso3::Identity(), 0.2},
  };
  for (const auto& c : cases) {
    const auto r = query(c.a, Iso3::Identity(), c.b, c.Tb);
    EXPECT_EQ(r.status, DistanceStatus::Overlap);
    EXPECT_NEAR(-r.distance, c.depth, 1e-9);
    EXPECT_NEAR(r.normal.norm(), 1.0, 1e-12);
    const auto out = query(c.a, Iso3::Identity(), c.b, shifted(c.Tb, (c.depth + 1e-7) * r.normal));
    EXPECT_EQ(out.status, DistanceStatus::Separated);
  }
}

}  // namespace
}  // namespace vigil::geometry
