// Shapes, hulls, mesh readers and bounding volumes.
#include <gtest/gtest.h>

#include <chrono>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

#include "test_support.hpp"
#include "vigil/core/limits.hpp"
#include "vigil/geometry/bounds.hpp"
#include "vigil/geometry/distance.hpp"
#include "vigil/geometry/shape.hpp"

namespace vigil::geometry {
namespace {

namespace fs = std::filesystem;

fs::path tmp(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("vigil_geom_test_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d / name;
}

void write(const fs::path& p, const std::string& text) {
  std::ofstream f(p, std::ios::binary);
  f << text;
}

void write_binary_stl(const fs::path& p, const std::vector<std::array<Vec3, 3>>& tris,
                      int declared = -1) {
  std::ofstream f(p, std::ios::binary);
  char header[80] = {};
  std::strcpy(header, "solid-looking header of a binary STL");
  f.write(header, 80);
  const std::uint32_t n =
      declared < 0 ? static_cast<std::uint32_t>(tris.size()) : static_cast<std::uint32_t>(declared);
  f.write(reinterpret_cast<const char*>(&n), 4);
  for (const auto& t : tris) {
    float rec[12] = {0, 0, 1};
    for (int k = 0; k < 3; ++k) {
      for (int c = 0; c < 3; ++c)
        rec[3 + 3 * k + c] = static_cast<float>(t[static_cast<std::size_t>(k)][c]);
    }
    f.write(reinterpret_cast<const char*>(rec), 48);
    const std::uint16_t attr = 0;
    f.write(reinterpret_cast<const char*>(&attr), 2);
  }
}

std::vector<std::array<Vec3, 3>> tetra() {
  const Vec3 a(0, 0, 0), b(1, 0, 0), c(0, 1, 0), d(0, 0, 1);
  return {{a, c, b}, {a, b, d}, {a, d, c}, {b, c, d}};
}

TEST(MeshIo, BinaryAsciiStlAndObj) {
  const auto bin = tmp("t.stl");
  write_binary_stl(bin, tetra());
  auto v = load_mesh_vertices(bin);
  ASSERT_TRUE(v) << v.error().message;
  EXPECT_EQ(v->size(), 4u);  // distinct vertices: each corner is in three triangles
  const auto ascii = tmp("a.STL");
  write(ascii,
        "solid t\nfacet normal 0 0 1\n outer loop\n  vertex 0 0 0\n  vertex 1 0 0\n  vertex 0 1 "
        "0\n endloop\nendfacet\n"
        "facet normal 0 0 1\n outer loop\n  vertex 0 0 0\n  vertex 1 0 0\n  vertex 0 0 2\n "
        "endloop\nendfacet\nendsolid t\n");
  auto va = load_mesh_vertices(ascii, Vec3(2, 2, 2));
  ASSERT_TRUE(va) << va.error().message;
  EXPECT_EQ(va->size(), 4u);
  EXPECT_EQ((*va)[3], Vec3(0, 0, 4));  // first-occurrence order kept
  const auto obj = tmp("t.obj");
  write(obj,
        "# tetra\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nvn 0 0 1\nf 1 3 2\nf 1//1 2//1 4//1\nf -4 -1 "
        "-2\n");
  auto vo = load_mesh_vertices(obj);
  ASSERT_TRUE(vo) << vo.error().message;
  EXPECT_EQ(vo->size(), 4u);
  auto h = ConvexShape::from_mesh_file(obj);
  ASSERT_TRUE(h);
  EXPECT_EQ(h->hull_data()->vertices.size(), 4u);
  EXPECT_NEAR(h->hull_data()->volume, 1.0 / 6.0, 1e-12);
}

TEST(MeshIo, HugeCoordinatesAreRefused) {
  // 1e37 m used to be accepted, and a body inside it reported "Touching 0.000 mm".
  auto huge = tetra();
  huge[3][2] = Vec3(0, 0, 1e37);
  const auto f = tmp("huge.stl");
  write_binary_stl(f, huge);
  auto r = load_mesh_vertices(f);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, GeometryError::InvalidShape);
  EXPECT_NE(r.error().message.find("huge.stl:triangle 4 vertex 3"), std::string::npos)
      << r.error().message;
  EXPECT_NE(r.error().message.find(
                "vertex coordinate 1e+37 m (after scaling) above kMaxCoordinateM = 100 m"),
            std::string::npos)
      << r.error().message;
  // Scaling counts: 20000 m is too far, 20000 mm (scale 1e-3) = 20 m is fine.
  const auto o = tmp("far.obj");
  write(o, "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 20000\n");
  EXPECT_FALSE(load_mesh_vertices(o));
  EXPECT_TRUE(load_mesh_vertices(o, Vec3::Constant(1e-3)));
  std::vector<Vec3> pts = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1e37}};
  auto h = ConvexShape::hull(pts, 0.0);
  ASSERT_FALSE(h);
  EXPECT_EQ(h.error().code, GeometryError::InvalidShape);
}

TEST(MeshIo, CountsAreCheckedBeforeTheHull) {
  // A binary STL declaring more than kMaxMeshTriangles is refused from the header, before
  // any vertex is read or qhull runs (1 M triangles used to take 103 s and 2.3 GB in qhull;
  // that file, 50 MB, is now refused from its size by kMaxMeshFileBytes).
  const auto f = tmp("million.stl");
  {
    const std::uint32_t n = kMaxMeshTriangles + 1;
    std::string bytes(84 + std::size_t{n} * 50u, '\0');
    std::memcpy(bytes.data() + 80, &n, 4);
    write(f, bytes);
  }
  const auto t0 = std::chrono::steady_clock::now();
  auto r = load_mesh_vertices(f);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, GeometryError::TooManyVertices);
  EXPECT_NE(r.error().message.find("million.stl:header: more than kMaxMeshTriangles = 200000"),
            std::string::npos)
      << r.error().message;
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(10));
  // Distinct OBJ vertices above kMaxMeshVertices: refused while reading.
  std::string obj;
  for (std::size_t i = 0; i <= kMaxMeshVertices; ++i) obj += "v " + std::to_string(i) + " 0 0\n";
  write(tmp("many.obj"), obj);
  r = load_mesh_vertices(tmp("many.obj"), Vec3::Constant(1e-4));
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("kMaxMeshVertices = 100000"), std::string::npos)
      << r.error().message;
  std::vector<Vec3> many(kMaxMeshVertices + 1, Vec3::Zero());
  auto h = ConvexShape::hull(many, 0.0);
  ASSERT_FALSE(h);
  EXPECT_EQ(h.error().code, GeometryError::TooManyVertices);
}

TEST(MeshIo, DevicesAndFoldersAreRefused) {
  auto r = load_mesh_vertices("/dev/zero");
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, GeometryError::FileNotFound);
  EXPECT_NE(r.error().message.find("character device"), std::string::npos) << r.error().message;
  r = load_mesh_vertices(std::filesystem::temp_directory_path());
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("directory"), std::string::npos) << r.error().message;
}

TEST(MeshIo, ErrorsNameFileAndLine) {
  const auto a = tmp("bad.stl");
  write(a, "solid t\nfacet normal 0 0 1\n outer loop\n  vertex 0 0 x\n");
  auto r = load_mesh_vertices(a);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, GeometryError::MeshParse);
  EXPECT_NE(r.error().message.find("bad.stl:line 4"), std::string::npos) << r.error().message;

  write(a, "solid t\nfacet normal 0 0 1\n outer loop\n  vertex 0 0 0\n  vertex 0 1 0\n endloop\n");
  r = load_mesh_vertices(a);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("line 6"), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find("2 vertices"), std::string::npos) << r.error().message;

  const auto b = tmp("trunc.stl");
  write_binary_stl(b, tetra(), 10);  // declares 10, holds 4
  r = load_mesh_vertices(b);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("declares 10 triangles"), std::string::npos)
      << r.error().message;

  auto nan_tris = tetra();
  nan_tris[2][1] = Vec3(std::nan(""), 0, 0);
  write_binary_stl(b, nan_tris);
  r = load_mesh_vertices(b);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("triangle 3"), std::string::npos) << r.error().message;

  const auto o = tmp("bad.obj");
  write(o, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n");
  r = load_mesh_vertices(o);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("bad.obj:line 4"), std::string::npos) << r.error().message;
  write(o, "v 0 0\n");
  r = load_mesh_vertices(o);
  ASSERT_FALSE(r);
  EXPECT_NE(r.error().message.find("line 1"), std::string::npos);

  r = load_mesh_vertices(tmp("none.stl"));
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, GeometryError::FileNotFound);
  write(tmp("x.ply"), "ply\n");
  r = load_mesh_vertices(tmp("x.ply"));
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, GeometryError::UnknownFormat);
  write(o, "# nothing\n");
  r = load_mesh_vertices(o);
  ASSERT_FALSE(r);
  EXPECT_EQ(r.error().code, GeometryError::MeshEmpty);

  // Flat point set: qhull refuses, the message says so.
  std::vector<Vec3> flat = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {0.5, 0.5, 0}};
  auto h = ConvexShape::hull(flat);
  ASSERT_FALSE(h);
  EXPECT_EQ(h.error().code, GeometryError::HullFailed);
  EXPECT_FALSE(ConvexShape::hull(std::vector<Vec3>{{0, 0, 0}}));
  for (int e = 0; e <= static_cast<int>(GeometryError::StartPoseInCollision); ++e) {
    EXPECT_STRNE(to_string(static_cast<GeometryError>(e)), "unknown");
  }
}

TEST(Hull, HillClimbingEqualsBruteForce) {
  std::mt19937_64 rng(31);
  std::normal_distribution<Scalar> g(0.0, 1.0);
  for (int n : {40, 200, 1500, 4000}) {
    const auto h = testing::random_hull(rng, n, 0.3);
    ASSERT_EQ(h.kind(), ShapeKind::Hull);
    const auto& hd = *h.hull_data();
    EXPECT_GT(hd.vertices.size(), kHillClimbMinVertices);
    EXPECT_EQ(hd.neighbour_offset.size(), hd.vertices.size() + 1);
    // Euler: a triangulated sphere has E = 3V - 6 edges (each stored twice).
    EXPECT_EQ(hd.neighbours.size(), 2 * (3 * hd.vertices.size() - 6));
    int hint = 0;
    for (int i = 0; i < 5000; ++i) {
      const Vec3 d(g(rng), g(rng), g(rng));
      const Vec3 s = h.support_core(d, hint);
      const Vec3 b = testing::brute_support(h, d);
      ASSERT_NEAR(s.dot(d), b.dot(d), 1e-12) << n << " " << i;
      if (i % 7 == 0) hint = static_cast<int>(rng() % hd.vertices.size());  // cold starts too
    }
  }
}

TEST(Hull, FiveThousandTriangleMeshBecomesItsHull) {
  // A dense UV sphere, about 5000 triangles, as binary STL: the hull keeps the surface
  // vertices and encloses every triangle.
  std::vector<std::array<Vec3, 3>> tris;
  const int nu = 50, nv = 50;
  auto p = [&](int i, int j) {
    const Scalar th = kPi * i / nv, ph = 2 * kPi * j / nu;
    return Vec3(0.1 * std::sin(th) * std::cos(ph), 0.15 * std::sin(th) * std::sin(ph),
                0.2 * std::cos(th));
  };
  for (int i = 0; i < nv; ++i) {
    for (int j = 0; j < nu; ++j) {
      tris.push_back({p(i, j), p(i + 1, j), p(i + 1, j + 1)});
      tris.push_back({p(i, j), p(i + 1, j + 1), p(i, j + 1)});
    }
  }
  ASSERT_EQ(tris.size(), 5000u);
  const auto f = tmp("sphere.stl");
  write_binary_stl(f, tris);
  auto h = ConvexShape::from_mesh_file(f);
  ASSERT_TRUE(h) << h.error().message;
  const auto& hd = *h->hull_data();
  EXPECT_LT(hd.vertices.size(), kMaxHullVertices);
  EXPECT_GT(hd.vertices.size(), 2000u);
  for (const auto& t : tris) {
    for (const auto& v : t) {
      EXPECT_LE(testing::surface_residual(*h, Iso3::Identity(), v), 1e-6);
    }
  }
}

TEST(Shapes, SupportOfPrimitivesIsOnTheSurfaceAndMaximal) {
  std::mt19937_64 rng(32);
  std::normal_distribution<Scalar> g(0.0, 1.0);
  const std::vector<ConvexShape> shapes = {ConvexShape::sphere(0.2),
                                           ConvexShape::box(Vec3(0.1, 0.2, 0.3)),
                                           ConvexShape::cylinder(0.1, 0.4),
                                           ConvexShape::capsule(0.05, 0.3),
                                           ConvexShape::cone(0.2, 0.0, 0.3),
                                           ConvexShape::cone(0.2, 0.1, 0.3),
                                           ConvexShape::box(Vec3(0.1, 0.2, 0.3), 0.01)};
  for (const auto& s : shapes) {
    ASSERT_TRUE(s.valid());
    const auto pts = s.core_points(256);
    for (int i = 0; i < 2000; ++i) {
      const Vec3 d(g(rng), g(rng), g(rng));
      int hint = 0;
      const Vec3 sp = s.support(d, hint);
      EXPECT_NEAR(testing::surface_residual(s, Iso3::Identity(), sp), 0.0, 1e-12)
          << to_string(s.kind());
      // No sampled point of the shape lies farther along d.
      const Scalar dn = d.norm();
      for (const Vec3& p : pts) {
        ASSERT_LE(p.dot(d) + s.inflation() * dn, sp.dot(d) + 1e-12) << to_string(s.kind());
      }
    }
  }
  EXPECT_FALSE(ConvexShape::sphere(-1).valid());
  EXPECT_FALSE(ConvexShape::cylinder(0.1, std::nan("")).valid());
  EXPECT_FALSE(ConvexShape::capsule(-0.1, 1).valid());
}

TEST(Bounds, SphereAabbObbEncloseTheShape) {
  std::mt19937_64 rng(33);
  std::normal_distribution<Scalar> g(0.0, 1.0);
  std::vector<ConvexShape> shapes = {
      ConvexShape::sphere(0.2, 0.01), ConvexShape::box(Vec3(0.1, 0.2, 0.3)),
      ConvexShape::cylinder(0.1, 0.4), ConvexShape::capsule(0.05, 0.3),
      ConvexShape::cone(0.2, 0.05, 0.3)};
  for (int i = 0; i < 5; ++i) {
    auto pts = testing::random_cloud(rng, 300, 0.3);
    const Iso3 T = testing::random_pose(rng, 2.0);  // hull far from its frame origin
    for (auto& p : pts) p = T * p;
    shapes.push_back(*ConvexShape::hull(pts, 0.005));
  }
  for (const auto& s : shapes) {
    const auto b = compute_bounds(s);
    for (int i = 0; i < 3000; ++i) {
      Vec3 d(g(rng), g(rng), g(rng));
      int hint = 0;
      const Vec3 p = s.support(d, hint);  // extreme points of the inflated shape
      EXPECT_LE((p - b.sphere.centre).norm(), b.sphere.radius + 1e-9) << to_string(s.kind());
      EXPECT_TRUE((p.array() >= b.aabb.min.array() - 1e-9).all() &&
                  (p.array() <= b.aabb.max.array() + 1e-9).all());
      const Vec3 q = b.obb.R.transpose() * (p - b.obb.centre);
      EXPECT_TRUE((q.cwiseAbs().array() <= b.obb.half.array() + 1e-9).all()) << to_string(s.kind());
    }
  }
}

TEST(Bounds, ObbLowerBoundNeverExceedsTheDistance) {
  std::mt19937_64 rng(34);
  std::uniform_real_distribution<Scalar> u(0.05, 0.5);
  int positive = 0;
  for (int i = 0; i < 10000; ++i) {
    Obb a, b;
    a.half = Vec3(u(rng), u(rng), u(rng));
    b.half = Vec3(u(rng), u(rng), u(rng));
    const Iso3 Ta = testing::random_pose(rng, 1.0), Tb = testing::random_pose(rng, 1.0);
    const Obb wa = transform(Ta, a), wb = transform(Tb, b);
    const Scalar lb = obb_distance_lower_bound(wa, wb);
    ASSERT_GE(lb, 0.0);
    // Against the exact box-box distance (GJK, itself checked against FCL and certificates).
    const auto ba = ConvexShape::box(2 * a.half), bb = ConvexShape::box(2 * b.half);
    DistanceResult r;
    distance(ba, Ta, bb, Tb, {}, r);
    ASSERT_LE(lb, std::max(r.distance, 0.0) + 1e-9) << i;
    if (lb > 0.0) ++positive;
  }
  EXPECT_GT(positive, 3000);
}

}  // namespace
}  // namespace vigil::geometry
