// The reference cell loads as designed (links, joints, arm model, SRDF pairs, home pose,
// probe-forearm clearance checked with FCL as an independent oracle), and every CellError is
// provoked by a fixture in tests/data/cell/.
#include <unistd.h>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <memory>
#include <random>
#include <set>

#include <fcl/fcl.h>
#include <gtest/gtest.h>

#include "vigil/cell/cell_model.hpp"
#include "vigil/core/data_dir.hpp"
#include "vigil/test/source_dir.hpp"

namespace vigil::cell {
namespace {

const std::filesystem::path kData = vigil::test::source_dir() / "tests/data/cell";
const std::filesystem::path kReference = vigil::test::source_dir() / "common/cell/reference";

const CellModel& reference() {
  static const CellModel cell = [] {
    auto r = load_cell(kReference);
    if (!r) {
      std::fprintf(stderr, "reference cell: %s\n", r.error().message.c_str());
      std::abort();
    }
    return std::move(r).value();
  }();
  return cell;
}

int idx(const CellModel& c, const char* name) {
  const int i = c.link_index(name);
  EXPECT_GE(i, 0) << name;
  return i;
}

ArmJoints arm_of(const JointArray& q) {
  ArmJoints a{};
  std::copy_n(q.begin(), kArmJoints, a.begin());
  return a;
}

// ---- FCL oracle: collision objects for a link's shapes at given link poses ----------------

using FclObjects = std::vector<std::unique_ptr<fcl::CollisionObjectd>>;

std::shared_ptr<fcl::CollisionGeometryd> read_stl(const std::filesystem::path& file,
                                                  const Vec3& scale) {
  std::ifstream in(file, std::ios::binary);
  char header[80];
  std::uint32_t n = 0;
  in.read(header, 80);
  in.read(reinterpret_cast<char*>(&n), 4);
  std::vector<fcl::Vector3d> pts;
  std::vector<fcl::Triangle> tris;
  for (std::uint32_t i = 0; i < n && in; ++i) {
    float d[12];
    std::uint16_t attr;
    in.read(reinterpret_cast<char*>(d), sizeof d);
    in.read(reinterpret_cast<char*>(&attr), 2);
    for (int k = 0; k < 3; ++k) {
      pts.emplace_back(d[3 + 3 * k] * scale.x(), d[4 + 3 * k] * scale.y(),
                       d[5 + 3 * k] * scale.z());
    }
    tris.emplace_back(pts.size() - 3, pts.size() - 2, pts.size() - 1);
  }
  auto model = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
  model->beginModel();
  model->addSubModel(pts, tris);
  model->endModel();
  return model;
}

FclObjects fcl_objects(const CellModel& c, int link, const Iso3& T_world_link) {
  FclObjects out;
  for (const ShapeSpec& s : c.links[static_cast<std::size_t>(link)].collision) {
    std::shared_ptr<fcl::CollisionGeometryd> g;
    switch (s.kind) {
      case ShapeKind::Box:
        g = std::make_shared<fcl::Boxd>(s.size.x(), s.size.y(), s.size.z());
        break;
      case ShapeKind::Cylinder:
        g = std::make_shared<fcl::Cylinderd>(s.radius, s.length);
        break;
      case ShapeKind::Sphere:
        g = std::make_shared<fcl::Sphered>(s.radius);
        break;
      case ShapeKind::Mesh:
        g = read_stl(s.mesh_file, s.mesh_scale);
        break;
      default:
        ADD_FAILURE() << "unexpected shape kind";
        continue;
    }
    const Iso3 T = T_world_link * s.T_link_shape;
    out.push_back(std::make_unique<fcl::CollisionObjectd>(g, fcl::Transform3d(T.matrix())));
  }
  return out;
}

// Minimum distance between two links (negative or 0 when in contact).
double link_distance(const CellModel& c, const kinematics::LinkPoses& P, int a, int b) {
  const FclObjects oa = fcl_objects(c, a, P[static_cast<std::size_t>(a)]);
  const FclObjects ob = fcl_objects(c, b, P[static_cast<std::size_t>(b)]);
  double best = 1e9;
  for (const auto& x : oa) {
    for (const auto& y : ob) {
      fcl::CollisionRequestd creq;
      fcl::CollisionResultd cres;
      if (fcl::collide(x.get(), y.get(), creq, cres) > 0) return 0.0;
      fcl::DistanceRequestd req;
      fcl::DistanceResultd res;
      fcl::distance(x.get(), y.get(), req, res);
      best = std::min(best, res.min_distance);
    }
  }
  return best;
}

// ---- reference cell ------------------------------------------------------------------------

TEST(ReferenceCell, LoadsWithSevenDofAndExpectedLinks) {
  const CellModel& c = reference();
  EXPECT_EQ(c.tree.dof, 7u);
  EXPECT_EQ(c.joint_names, (std::vector<std::string>{"joint1", "joint2", "joint3", "joint4",
                                                     "joint5", "joint6", "table_joint"}));
  EXPECT_EQ(c.table_q_index, 6);
  for (const char* n :
       {"world", "pedestal", "base_link", "link1", "link2", "link3", "link4", "link5", "link6",
        "probe", "tcp", "rotary_base", "table_top", "part", "cnc", "work_table"}) {
    EXPECT_GE(c.link_index(n), 0) << n;
  }
  EXPECT_EQ(c.link_index("no_such_link"), -1);
  EXPECT_EQ(c.links.size(), c.tree.link_count);
  EXPECT_EQ(c.links[0].name, "world");
  EXPECT_EQ(c.tool_link, idx(c, "probe"));
  EXPECT_TRUE(c.urdf_file.is_absolute());
  EXPECT_TRUE(c.srdf_file.is_absolute());
  // Topological order: every joint's parent comes before its child.
  for (const auto& j : c.tree.joints) EXPECT_LT(j.parent_link, j.child_link);
  // Meshes on the big links, absolute paths, about 5000 triangles each.
  for (const char* n : {"link1", "link2", "link3", "link4"}) {
    const auto& shapes = c.links[static_cast<std::size_t>(idx(c, n))].collision;
    ASSERT_EQ(shapes.size(), 1u) << n;
    ASSERT_EQ(shapes[0].kind, ShapeKind::Mesh) << n;
    EXPECT_TRUE(shapes[0].mesh_file.is_absolute());
    std::ifstream in(shapes[0].mesh_file, std::ios::binary);
    char header[80];
    std::uint32_t tris = 0;
    in.read(header, 80);
    in.read(reinterpret_cast<char*>(&tris), 4);
    EXPECT_GT(tris, 4500u) << n;
    EXPECT_LT(tris, 5500u) << n;
    EXPECT_EQ(std::filesystem::file_size(shapes[0].mesh_file), 84u + 50u * tris) << n;
  }
  // Rotary table: two stacked cylinders, the part turns with the top.
  EXPECT_EQ(c.links[static_cast<std::size_t>(idx(c, "rotary_base"))].collision[0].kind,
            ShapeKind::Cylinder);
  EXPECT_EQ(c.links[static_cast<std::size_t>(idx(c, "table_top"))].collision[0].kind,
            ShapeKind::Cylinder);
  const auto& tj = c.tree.joints[static_cast<std::size_t>(idx(c, "table_top") - 1)];
  EXPECT_EQ(tj.type, kinematics::JointType::Revolute);
  EXPECT_EQ(tj.q_index, 6);
  EXPECT_NEAR(tj.velocity_limit, deg2rad(90), 1e-12);
  EXPECT_NEAR(tj.upper, 2 * kPi, 1e-12);
}

TEST(ReferenceCell, ArmModelMatchesFacts) {
  const auto& arm = reference().arm;
  EXPECT_NEAR(arm.dh.a1, 0.075, 1e-12);
  EXPECT_NEAR(arm.dh.a2, 0.270, 1e-12);
  EXPECT_NEAR(arm.dh.a3, 0.090, 1e-12);
  EXPECT_NEAR(arm.dh.d1, 0.335, 1e-12);
  EXPECT_NEAR(arm.dh.d4, 0.295, 1e-12);
  EXPECT_NEAR(arm.dh.d6, 0.080, 1e-12);
  const std::array<double, 6> lo{-170, -190, -29, -190, -120, -360},
      hi{170, 45, 256, 190, 120, 360};
  const std::array<double, 6> v{328, 300, 375, 375, 375, 600};
  for (std::size_t i = 0; i < kArmJoints; ++i) {
    EXPECT_NEAR(arm.q_min[i], deg2rad(lo[i]), 1e-12) << i;
    EXPECT_NEAR(arm.q_max[i], deg2rad(hi[i]), 1e-12) << i;
    EXPECT_NEAR(arm.qd_max[i], deg2rad(v[i]), 1e-9) << i;
  }
  EXPECT_LT((arm.T_world_base.matrix() - Iso3::Identity().matrix()).norm(), 1e-12);
  EXPECT_LT((arm.T_flange_tool.translation() - Vec3(0, 0, 0.14)).norm(), 1e-12);
}

TEST(ReferenceCell, UrdfTreeMatchesArmKinematics) {
  const CellModel& c = reference();
  std::mt19937_64 rng(3);
  kinematics::LinkPoses P;
  const int tcp = idx(c, "tcp"), flange = idx(c, "link6");
  for (int n = 0; n < 2000; ++n) {
    JointArray q{};
    for (std::size_t i = 0; i < kArmJoints; ++i) {
      q[i] = std::uniform_real_distribution<Scalar>(c.arm.q_min[i], c.arm.q_max[i])(rng);
    }
    q[6] = std::uniform_real_distribution<Scalar>(-kPi, kPi)(rng);
    c.tree.forward(q, P);
    EXPECT_LT(
        (P[static_cast<std::size_t>(tcp)].matrix() - c.arm.tool_pose(arm_of(q)).matrix()).norm(),
        1e-9);
    EXPECT_LT((P[static_cast<std::size_t>(flange)].matrix() - c.arm.flange_pose(arm_of(q)).matrix())
                  .norm(),
              1e-9);
    // The part turns with the table about the table axis at (0.42, 0).
    const Vec3 part = P[static_cast<std::size_t>(idx(c, "part"))].translation();
    EXPECT_LT((part - Vec3(0.42, 0, 0.22)).norm(), 1e-12);
    const Mat3 R = P[static_cast<std::size_t>(idx(c, "part"))].linear();
    EXPECT_NEAR(std::atan2(R(1, 0), R(0, 0)), std::remainder(q[6], 2 * kPi), 1e-9);
  }
}

TEST(ReferenceCell, DisabledPairsFromSrdf) {
  const CellModel& c = reference();
  EXPECT_GT(c.disabled_pairs.size(), 20u);
  auto dis = [&](const char* a, const char* b) {
    return c.collision_disabled(idx(c, a), idx(c, b));
  };
  EXPECT_TRUE(dis("cnc", "work_table"));
  EXPECT_TRUE(dis("work_table", "cnc"));
  EXPECT_TRUE(dis("base_link", "link1"));
  EXPECT_TRUE(dis("link1", "cnc"));
  EXPECT_TRUE(dis("probe", "link5"));
  EXPECT_TRUE(dis("link6", "probe"));  // adjacent
  EXPECT_TRUE(c.adjacent(idx(c, "link3"), idx(c, "link4")));
  EXPECT_FALSE(c.adjacent(idx(c, "link3"), idx(c, "link5")));
  // Pairs that can collide stay enabled.
  for (auto [a, b] : std::vector<std::pair<const char*, const char*>>{{"probe", "link3"},
                                                                      {"probe", "link4"},
                                                                      {"probe", "table_top"},
                                                                      {"probe", "part"},
                                                                      {"probe", "rotary_base"},
                                                                      {"probe", "cnc"},
                                                                      {"probe", "work_table"},
                                                                      {"link6", "link4"},
                                                                      {"link4", "cnc"},
                                                                      {"link3", "part"},
                                                                      {"link5", "table_top"},
                                                                      {"probe", "link2"},
                                                                      {"link3", "link1"},
                                                                      {"probe", "pedestal"}}) {
    EXPECT_FALSE(dis(a, b)) << a << " vs " << b;
  }
}

TEST(ReferenceCell, HomePoseInLimitsAndCollisionFree) {
  const CellModel& c = reference();
  const ArmJoints home = arm_of(c.home);
  EXPECT_TRUE(c.arm.within_limits(home));
  for (std::size_t i = 0; i < kArmJoints; ++i) {
    EXPECT_GT(home[i] - c.arm.q_min[i], deg2rad(20)) << "joint " << i << " near its lower limit";
    EXPECT_GT(c.arm.q_max[i] - home[i], deg2rad(20)) << "joint " << i << " near its upper limit";
  }
  // Above the table: TCP over the part top, probe pointing down, well away from the wrist
  // singularity.
  const Iso3 tcp = c.arm.tool_pose(home);
  EXPECT_NEAR(tcp.translation().x(), 0.37, 1e-9);
  EXPECT_GT(tcp.translation().z(), 0.34 + 0.1);
  EXPECT_NEAR(tcp.linear().col(2).z(), -1.0, 1e-9);
  EXPECT_GT(c.arm.manipulability(home), 1e-3);
  kinematics::LinkPoses P;
  c.tree.forward(c.home, P);
  for (std::size_t a = 0; a < c.links.size(); ++a) {
    for (std::size_t b = a + 1; b < c.links.size(); ++b) {
      if (c.links[a].collision.empty() || c.links[b].collision.empty()) continue;
      if (c.collision_disabled(static_cast<int>(a), static_cast<int>(b))) continue;
      EXPECT_GT(link_distance(c, P, static_cast<int>(a), static_cast<int>(b)), 0.02)
          << c.links[a].name << " vs " << c.links[b].name;
    }
  }
}

// Distance from a point to a box (full extents `size`) or a z-aligned cylinder, in their frames.
double point_box(const Vec3& p, const Vec3& size) {
  const Vec3 d = p.cwiseAbs() - 0.5 * size;
  return d.cwiseMax(0.0).norm() + std::min(d.maxCoeff(), 0.0);
}
double point_cylinder(const Vec3& p, double r, double len) {
  const double dr = std::hypot(p.x(), p.y()) - r, dz = std::abs(p.z()) - 0.5 * len;
  return std::hypot(std::max(dr, 0.0), std::max(dz, 0.0)) + std::min(std::max(dr, dz), 0.0);
}

std::vector<Vec3> stl_vertices(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  char header[80];
  std::uint32_t n = 0;
  in.read(header, 80);
  in.read(reinterpret_cast<char*>(&n), 4);
  std::vector<Vec3> v;
  for (std::uint32_t i = 0; i < n && in; ++i) {
    float d[12];
    std::uint16_t attr;
    in.read(reinterpret_cast<char*>(d), sizeof d);
    in.read(reinterpret_cast<char*>(&attr), 2);
    for (int k = 0; k < 3; ++k) v.emplace_back(d[3 + 3 * k], d[4 + 3 * k], d[5 + 3 * k]);
  }
  return v;
}

// Distance from the forearm mesh vertices to the probe primitives (a sampled upper bound of
// the true clearance; the mesh is fine enough for a ~1 mm check).
double probe_forearm_vertices(const CellModel& c, const kinematics::LinkPoses& P,
                              const std::vector<Vec3>& forearm) {
  const int probe = c.link_index("probe"), link4 = c.link_index("link4");
  double best = 1e9;
  for (const ShapeSpec& s : c.links[static_cast<std::size_t>(probe)].collision) {
    const Iso3 T = (P[static_cast<std::size_t>(probe)] * s.T_link_shape).inverse() *
                   P[static_cast<std::size_t>(link4)];
    for (const Vec3& v : forearm) {
      const Vec3 p = T * v;
      best = std::min(best, s.kind == ShapeKind::Box ? point_box(p, s.size)
                                                     : point_cylinder(p, s.radius, s.length));
    }
  }
  return best;
}

// Paper Fig. 3: the probe can come about 10 mm from the forearm when the wrist bends.
TEST(ReferenceCell, ProbeComesAboutTenMillimetresFromForearm) {
  const CellModel& c = reference();
  const int probe = idx(c, "probe"), link4 = idx(c, "link4"), link6 = idx(c, "link6");
  const auto forearm =
      stl_vertices(c.links[static_cast<std::size_t>(link4)].collision[0].mesh_file);
  kinematics::LinkPoses P;
  double best = 1e9, best_q5 = 0, best_q6 = 0;
  for (double q5 = -120; q5 <= 120; q5 += 5) {
    for (double q6 = -180; q6 < 180; q6 += 10) {
      JointArray q = c.home;
      q[4] = deg2rad(q5);
      q[5] = deg2rad(q6);
      c.tree.forward(q, P);
      const double d = probe_forearm_vertices(c, P, forearm);
      if (d < best) {
        best = d;
        best_q5 = q5;
        best_q6 = q6;
      }
    }
  }
  JointArray q = c.home;
  q[4] = deg2rad(best_q5);
  q[5] = deg2rad(best_q6);
  c.tree.forward(q, P);
  const double oracle = link_distance(c, P, probe, link4);  // FCL, full mesh
  const double flange = link_distance(c, P, link6, link4);
  std::printf(
      "probe-forearm minimum %.4f m (FCL %.4f m) at q5 %.0f q6 %.0f deg; flange-forearm there %.4f "
      "m\n",
      best, oracle, best_q5, best_q6, flange);
  EXPECT_NEAR(oracle, best, 0.0015);
  EXPECT_GT(oracle, 0.007);
  EXPECT_LT(oracle, 0.013);
  EXPECT_GT(flange, 0.0);
  EXPECT_GT(std::abs(best_q5), 90.0);  // only with the wrist strongly bent
  // Just past the J5 limit the probe would hit the forearm (the limit is what keeps them apart).
  q[4] = deg2rad(best_q5 > 0 ? 135.0 : -135.0);
  c.tree.forward(q, P);
  EXPECT_LT(probe_forearm_vertices(c, P, forearm), 0.0);
}

std::vector<float> stl_floats(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<float> out;
  for (std::size_t off = 84; off + 50 <= bytes.size(); off += 50) {
    for (int k = 0; k < 12; ++k) {
      float f;
      std::memcpy(&f, bytes.data() + off + 4 * static_cast<std::size_t>(k), 4);
      out.push_back(f);
    }
  }
  return out;
}

TEST(ReferenceCell, CommittedMeshesMatchTheGenerator) {
  const std::filesystem::path tmp =
      std::filesystem::temp_directory_path() / ("vigil_cellgen_" + std::to_string(::getpid()));
  std::filesystem::create_directories(tmp);
  const std::string cmd = std::string(VIGIL_CELLGEN) + " " + tmp.string() + " > /dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  for (const char* n : {"link1.stl", "link2.stl", "link3.stl", "link4.stl"}) {
    const auto fresh = stl_floats(tmp / n), committed = stl_floats(kReference / "meshes" / n);
    ASSERT_EQ(fresh.size(), committed.size()) << n;
    ASSERT_FALSE(fresh.empty()) << n;
    float worst = 0.0F;
    for (std::size_t i = 0; i < fresh.size(); ++i)
      worst = std::max(worst, std::abs(fresh[i] - committed[i]));
    EXPECT_LT(worst, 1e-6F) << n << ": regenerate with vigil-cellgen (docs/cell.md)";
  }
  std::filesystem::remove_all(tmp);
}

TEST(ReferenceCell, DirOverrideByEnvironment) {
  ::setenv("VIGIL_CELL_DIR", "/tmp/some_cell", 1);
  EXPECT_EQ(reference_cell_dir(), std::filesystem::path("/tmp/some_cell"));
  ::unsetenv("VIGIL_CELL_DIR");
  // Default: the data folder beside the executable; in the build tree a link to the sources.
  EXPECT_EQ(reference_cell_dir(), vigil::core::data_dir_candidate().path / "cell/reference");
  EXPECT_TRUE(std::filesystem::equivalent(reference_cell_dir(), kReference));
  EXPECT_TRUE(std::filesystem::exists(reference_cell_dir() / "cell.urdf"));
}

TEST(ReferenceCell, MissingDataFolderIsNamedWhenTheCellIsLoaded) {
  ::setenv("VIGIL_DATA_DIR", "/nonexistent/share/vigil", 1);
  auto r = load_cell(reference_cell_dir());
  ::unsetenv("VIGIL_DATA_DIR");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, CellError::FileNotFound);
  EXPECT_NE(r.error().message.find(
                "no reference cell: Vigil's data folder /nonexistent/share/vigil (VIGIL_DATA_DIR) "
                "does not exist"),
            std::string::npos)
      << r.error().message;
}

// ---- fixtures: each CellError ----------------------------------------------------------------

Error<CellError> load_error(const std::string& urdf, const std::string& srdf = "") {
  auto r = load_cell(kData / urdf, srdf.empty() ? std::filesystem::path() : kData / srdf);
  EXPECT_FALSE(r.ok()) << urdf << " " << srdf << " loaded";
  if (r.ok()) return {};
  return r.error();
}

TEST(CellFixtures, GoodArmLoads) {
  auto r = load_cell(kData / "good_arm.urdf", kData / "good_arm.srdf");
  ASSERT_TRUE(r.ok()) << r.error().message;
  const CellModel& c = r.value();
  EXPECT_EQ(c.tree.dof, 7u);
  EXPECT_EQ(c.table_q_index, 6);  // the only non-arm movable joint (prismatic "slide")
  EXPECT_EQ(c.joint_names[6], "slide");
  EXPECT_NEAR(c.home[4], 1.0, 1e-15);
  EXPECT_TRUE(c.collision_disabled(c.link_index("base_link"), c.link_index("link2")));
  kinematics::LinkPoses P;
  JointArray q{};
  q[6] = 0.25;
  c.tree.forward(q, P);
  EXPECT_LT(
      (P[static_cast<std::size_t>(c.link_index("slider"))].translation() - Vec3(1, 0.25, 0)).norm(),
      1e-12);
  // Loading by file finds the sibling .srdf.
  auto by_file = load_cell(kData / "good_arm.urdf");
  ASSERT_TRUE(by_file.ok()) << by_file.error().message;
  EXPECT_EQ(by_file.value().srdf_file.filename(), "good_arm.srdf");
}

TEST(CellFixtures, MissingFiles) {
  auto e = load_error("no_such.urdf");
  EXPECT_EQ(e.code, CellError::FileNotFound);
  EXPECT_NE(e.message.find("no_such.urdf"), std::string::npos) << e.message;
  e = load_error("good_arm.urdf", "no_such.srdf");
  EXPECT_EQ(e.code, CellError::FileNotFound);
  EXPECT_NE(e.message.find("no_such.srdf"), std::string::npos) << e.message;
  auto r = load_cell(kData / "no_such_folder");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, CellError::FileNotFound);
}

TEST(CellFixtures, CycleNoLinksAndTwoRootsNameTheLine) {
  auto e = load_error("cycle.urdf");
  EXPECT_EQ(e.code, CellError::UrdfParse);
  EXPECT_NE(e.message.find("cycle.urdf:9: joint 'ca' closes a cycle"), std::string::npos)
      << e.message;
  e = load_error("no_links.urdf");
  EXPECT_EQ(e.code, CellError::UrdfParse);
  EXPECT_NE(e.message.find("no_links.urdf:3: <robot> has no <link>"), std::string::npos)
      << e.message;
  e = load_error("two_roots.urdf");
  EXPECT_NE(e.message.find("two_roots.urdf:6: the link tree needs exactly one root link, found 2"),
            std::string::npos)
      << e.message;
}

TEST(CellFixtures, OriginsBeyondTheCoordinateLimit) {
  const auto e = load_error("far_origin.urdf", "good_arm.srdf");
  EXPECT_EQ(e.code, CellError::UrdfStructure);
  EXPECT_NE(e.message.find("far_origin.urdf:8: joint 'joint1' origin is more than kMaxCoordinateM"),
            std::string::npos)
      << e.message;
}

TEST(CellFixtures, DirectoryOrDeviceAsUrdf) {
  auto r = load_cell("/dev/zero", {});
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, CellError::FileNotFound);
  EXPECT_NE(r.error().message.find("character device"), std::string::npos) << r.error().message;
  r = load_cell(kData / "good_arm.urdf", "/dev/urandom");
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, CellError::FileNotFound);
}

TEST(CellFixtures, MalformedXmlNamesFileAndLine) {
  const auto e = load_error("malformed.urdf");
  EXPECT_EQ(e.code, CellError::UrdfParse);
  EXPECT_NE(e.message.find("malformed.urdf:7:"), std::string::npos) << e.message;
}

TEST(CellFixtures, UrdfdomRejectionIsUrdfParse) {
  const auto e = load_error("bad_parent.urdf");
  EXPECT_EQ(e.code, CellError::UrdfParse);
  EXPECT_NE(e.message.find("bad_parent.urdf"), std::string::npos) << e.message;
  EXPECT_NE(e.message.find("no_such_link"), std::string::npos) << e.message;
}

TEST(CellFixtures, MissingMeshNamesTheFile) {
  auto e = load_error("missing_mesh.urdf");
  EXPECT_EQ(e.code, CellError::MeshNotFound);
  EXPECT_NE(e.message.find("no_such_link1.stl"), std::string::npos) << e.message;
  EXPECT_NE(e.message.find("missing_mesh.urdf:"), std::string::npos) << e.message;
  e = load_error("package_mesh.urdf");
  EXPECT_EQ(e.code, CellError::MeshNotFound);
  EXPECT_NE(e.message.find("package://"), std::string::npos) << e.message;
}

TEST(CellFixtures, PlanarAndFloatingJointsAreUrdfStructure) {
  auto e = load_error("planar_joint.urdf");
  EXPECT_EQ(e.code, CellError::UrdfStructure);
  EXPECT_NE(e.message.find("sled_joint"), std::string::npos) << e.message;
  EXPECT_NE(e.message.find("planar"), std::string::npos) << e.message;
  EXPECT_NE(e.message.find("planar_joint.urdf:"), std::string::npos) << e.message;
  e = load_error("floating_joint.urdf");
  EXPECT_EQ(e.code, CellError::UrdfStructure);
  EXPECT_NE(e.message.find("floating"), std::string::npos) << e.message;
}

TEST(CellFixtures, ChainThatIsNotTheDhModelIsUrdfStructure) {
  for (const char* f : {"not_dh.urdf", "flipped_axis.urdf"}) {
    const auto e = load_error(f);
    EXPECT_EQ(e.code, CellError::UrdfStructure) << f;
    EXPECT_NE(e.message.find("arm chain is not a Viper-class DH chain"), std::string::npos)
        << e.message;
  }
  auto e = load_error("prismatic_in_arm.urdf");
  EXPECT_EQ(e.code, CellError::UrdfStructure);
  EXPECT_NE(e.message.find("joint4"), std::string::npos) << e.message;
  e = load_error("good_arm.urdf", "bad_chain.srdf");  // chain to link3: only 3 joints
  EXPECT_EQ(e.code, CellError::UrdfStructure);
  EXPECT_NE(e.message.find("3 movable joints"), std::string::npos) << e.message;
}

TEST(CellFixtures, BadSrdf) {
  auto e = load_error("good_arm.urdf", "malformed.srdf");
  EXPECT_EQ(e.code, CellError::SrdfParse);
  EXPECT_NE(e.message.find("malformed.srdf:4:"), std::string::npos) << e.message;
  e = load_error("good_arm.urdf", "unknown_link.srdf");
  EXPECT_EQ(e.code, CellError::SrdfParse);
  EXPECT_NE(e.message.find("no_such_link"), std::string::npos) << e.message;
  EXPECT_NE(e.message.find("unknown_link.srdf:4:"), std::string::npos) << e.message;
  e = load_error("good_arm.urdf", "home_out_of_limits.srdf");
  EXPECT_EQ(e.code, CellError::SrdfParse);
  EXPECT_NE(e.message.find("joint5"), std::string::npos) << e.message;
  e = load_error("good_arm.urdf", "home_unknown_joint.srdf");
  EXPECT_EQ(e.code, CellError::SrdfParse);
  EXPECT_NE(e.message.find("joint9"), std::string::npos) << e.message;
}

// Corrupted variants of a good URDF: always a clean error (or a clean load), never a crash.
TEST(CellFixtures, CorruptedUrdfNeverCrashes) {
  std::ifstream in(kData / "good_arm.urdf");
  const std::string good((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::filesystem::path tmp =
      std::filesystem::temp_directory_path() / ("vigil_corrupt_" + std::to_string(::getpid()));
  std::filesystem::create_directories(tmp);
  std::vector<std::pair<std::string, std::string>> edits = {
      {"xyz=\"0.075 0 0.335\"", "xyz=\"abc 0 0.335\""},
      {"xyz=\"0.075 0 0.335\"", "xyz=\"0.075 0\""},
      {"radius=\"0.1\"", "radius=\"-1\""},
      {"radius=\"0.1\"", "radius=\"1e999\""},
      {"<box size=\"0.3 0.1 0.1\"/>", "<box size=\"0.3 0.1\"/>"},
      {"<link name=\"link3\"/>", "<link name=\"link2\"/>"},
      {"<child link=\"link4\"/>", "<child link=\"link2\"/>"},
      {"lower=\"-2.9\"", "lower=\"nan\""},
      {"velocity=\"5\"", "velocity=\"-5\""},
      {"<axis xyz=\"0 0 1\"/><limit lower=\"-2.9\"", "<axis xyz=\"0 0 0\"/><limit lower=\"-2.9\""},
      {"rpy=\"-1.5707963267948966 0 0\"", "rpy=\"x y z\""},
      {"<robot name=\"fixture\">", "<robot>"},
      {"<parent link=\"link3\"/>", "<parent link=\"link5\"/>"},  // cycle link4 -> link5 -> link4
  };
  std::mt19937 rng(17);
  for (int n = 0; n < 40; ++n) {  // truncations at seeded positions
    edits.emplace_back(
        "", good.substr(0, std::uniform_int_distribution<std::size_t>(0, good.size() - 10)(rng)));
  }
  int errors = 0;
  for (std::size_t i = 0; i < edits.size(); ++i) {
    std::string text = good;
    if (edits[i].first.empty()) {
      text = edits[i].second;
    } else {
      const auto at = text.find(edits[i].first);
      ASSERT_NE(at, std::string::npos) << edits[i].first;
      text.replace(at, edits[i].first.size(), edits[i].second);
    }
    const auto file = tmp / ("variant_" + std::to_string(i) + ".urdf");
    std::ofstream(file) << text;
    auto r = load_cell(file, {});
    if (!r.ok()) {
      ++errors;
      EXPECT_FALSE(r.error().message.empty());
      EXPECT_NE(r.error().message.find(file.filename().string()), std::string::npos)
          << r.error().message;
    } else {
      // Whatever loads must still be a consistent model (FK finite everywhere).
      kinematics::LinkPoses P;
      r.value().tree.forward(JointArray{}, P);
      for (std::size_t l = 0; l < r.value().tree.link_count; ++l)
        EXPECT_TRUE(P[l].matrix().allFinite());
    }
  }
  EXPECT_EQ(errors, static_cast<int>(edits.size()));  // every variant is invalid
  std::filesystem::remove_all(tmp);
}

TEST(CellErrorNames, AllNamed) {
  EXPECT_STREQ(to_string(CellError::FileNotFound), "FileNotFound");
  EXPECT_STREQ(to_string(CellError::UrdfParse), "UrdfParse");
  EXPECT_STREQ(to_string(CellError::UrdfStructure), "UrdfStructure");
  EXPECT_STREQ(to_string(CellError::SrdfParse), "SrdfParse");
  EXPECT_STREQ(to_string(CellError::MeshNotFound), "MeshNotFound");
}

// The jog-probe-link4 scenario's cell (scenarios/cells/probe-connector/) must stay the reference
// cell plus one collision element on the probe: same links, joints, limits, shapes, SRDF pairs.
TEST(ReferenceCell, ProbeConnectorVariantDiffersOnlyInTheProbe) {
  const CellModel& ref = reference();
  auto var = load_cell(kReference / "scenarios/cells/probe-connector");
  ASSERT_TRUE(var.ok()) << var.error().message;
  ASSERT_EQ(var->links.size(), ref.links.size());
  EXPECT_EQ(var->joint_names, ref.joint_names);
  EXPECT_EQ(var->disabled_pairs, ref.disabled_pairs);
  EXPECT_EQ(var->table_q_index, ref.table_q_index);
  EXPECT_EQ(var->tool_link, ref.tool_link);
  for (std::size_t j = 0; j < kArmJoints; ++j) {
    EXPECT_EQ(var->arm.q_min[j], ref.arm.q_min[j]);
    EXPECT_EQ(var->arm.q_max[j], ref.arm.q_max[j]);
  }
  for (std::size_t i = 0; i < kMaxJoints; ++i) EXPECT_EQ(var->home[i], ref.home[i]);
  // Same kinematics: the tool pose agrees at a few poses.
  for (const double q5 : {-90.0, 0.0, 74.0, 113.0}) {
    ArmJoints q{};
    for (std::size_t j = 0; j < kArmJoints; ++j) q[j] = ref.home[j];
    q[4] = deg2rad(q5);
    EXPECT_TRUE(var->arm.tool_pose(q).isApprox(ref.arm.tool_pose(q), 1e-12)) << q5;
  }
  auto same_mesh = [](const ShapeSpec& a, const ShapeSpec& b) {
    if (a.mesh_file.empty() || b.mesh_file.empty())
      return a.mesh_file.empty() && b.mesh_file.empty();
    std::error_code ec;
    return std::filesystem::equivalent(a.mesh_file, b.mesh_file, ec);
  };
  auto same_shape = [&](const ShapeSpec& a, const ShapeSpec& b) {
    return a.kind == b.kind && a.name == b.name && a.T_link_shape.isApprox(b.T_link_shape, 1e-12) &&
           a.radius == b.radius && a.length == b.length && a.size == b.size && same_mesh(a, b);
  };
  for (std::size_t l = 0; l < ref.links.size(); ++l) {
    const LinkSpec& a = ref.links[l];
    const LinkSpec& b = var->links[l];
    ASSERT_EQ(a.name, b.name);
    std::vector<ShapeSpec> extra;
    for (const ShapeSpec& s : b.collision) {
      bool found = false;
      for (const ShapeSpec& r : a.collision) found = found || same_shape(r, s);
      if (!found) extra.push_back(s);
    }
    if (a.name == "probe") {
      ASSERT_EQ(extra.size(), 1u);
      EXPECT_EQ(extra[0].name, "probe_connector");
      EXPECT_EQ(b.collision.size(), a.collision.size() + 1);
    } else {
      EXPECT_TRUE(extra.empty()) << a.name;
      EXPECT_EQ(b.collision.size(), a.collision.size()) << a.name;
    }
  }
}

// ---- the loader's steps, one error each: variants of good_arm.urdf/.srdf ------------------

// Loads good_arm.urdf/.srdf with one text replaced in each (empty `from`: unchanged), written as
// variant.urdf/variant.srdf in a fresh folder.
class CellVariant : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("vigil_cell_variant_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  static std::string edited(const std::filesystem::path& file, const std::string& from,
                            const std::string& to) {
    std::ifstream in(file);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (from.empty()) return text;
    const auto at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) text.replace(at, from.size(), to);
    return text;
  }

  Result<CellModel, Error<CellError>> load(const std::string& urdf_from, const std::string& urdf_to,
                                           const std::string& srdf_from = "",
                                           const std::string& srdf_to = "") {
    std::ofstream(dir_ / "variant.urdf") << edited(kData / "good_arm.urdf", urdf_from, urdf_to);
    std::ofstream(dir_ / "variant.srdf") << edited(kData / "good_arm.srdf", srdf_from, srdf_to);
    return load_cell(dir_ / "variant.urdf", dir_ / "variant.srdf");
  }

  // The load fails with `code` and a message holding `text`.
  void expect_error(const std::string& urdf_from, const std::string& urdf_to, CellError code,
                    const std::string& text, const std::string& srdf_from = "",
                    const std::string& srdf_to = "") {
    auto r = load(urdf_from, urdf_to, srdf_from, srdf_to);
    ASSERT_FALSE(r.ok()) << urdf_to << srdf_to << " loaded";
    EXPECT_EQ(r.error().code, code) << r.error().message;
    EXPECT_NE(r.error().message.find(text), std::string::npos) << r.error().message;
  }

  std::filesystem::path dir_;
};

TEST_F(CellVariant, PreParseNamesLinksAndJointsWithTheirLines) {
  expect_error("<link name=\"link3\"/>", "<link/>", CellError::UrdfParse,
               "variant.urdf:13: <link> without a name");
  expect_error("<link name=\"link5\"/>", "<link name=\"link3\"/>", CellError::UrdfParse,
               "variant.urdf:19: duplicate link 'link3' (first on line 13)");
  expect_error("<joint name=\"joint3\" type=\"revolute\">", "<joint type=\"revolute\">",
               CellError::UrdfParse, "variant.urdf:14: <joint> without a name");
  expect_error("<joint name=\"joint3\"", "<joint name=\"joint2\"", CellError::UrdfParse,
               "variant.urdf:14: duplicate joint 'joint2'");
  expect_error("<child link=\"link3\"/>", "<child/>", CellError::UrdfParse,
               "variant.urdf:14: joint 'joint3' needs <parent link=...> and <child link=...>");
  expect_error("<child link=\"link3\"/>", "<child link=\"nowhere\"/>", CellError::UrdfParse,
               "variant.urdf:14: joint 'joint3' names unknown link 'nowhere'");
  expect_error("<child link=\"link4\"/>", "<child link=\"link2\"/>", CellError::UrdfParse,
               "variant.urdf:17: link 'link2' has two parent joints ('joint2' and 'joint4')");
  expect_error("name=\"joint3\" type=\"revolute\"", "name=\"joint3\" type=\"hinge\"",
               CellError::UrdfParse, "variant.urdf:14: joint 'joint3' has unknown type 'hinge'");
  // A cycle beside a proper root: link4 -> link5 -> link4.
  expect_error("<parent link=\"link3\"/>", "<parent link=\"link5\"/>", CellError::UrdfParse,
               "variant.urdf:16: link 'link4' is in a cycle of joints, not below the root");
}

TEST_F(CellVariant, JointLimitsAndAxes) {
  expect_error("<axis xyz=\"0 0 1\"/><limit lower=\"-0.5\"",
               "<axis xyz=\"0 0 0\"/><limit lower=\"-0.5\"", CellError::UrdfStructure,
               "variant.urdf:14: joint 'joint3' has a zero axis");
  expect_error("lower=\"-0.5\" upper=\"4.4\"", "lower=\"4.4\" upper=\"-0.5\"",
               CellError::UrdfStructure,
               "variant.urdf:14: joint 'joint3' needs finite limits with lower <= upper");
  expect_error("upper=\"4.4\" velocity=\"6\"", "upper=\"4.4\" velocity=\"0\"",
               CellError::UrdfStructure,
               "variant.urdf:14: joint 'joint3' needs <limit velocity=\"...\"> above 0");
}

TEST_F(CellVariant, CollisionShapeSizes) {
  expect_error("<sphere radius=\"0.05\"/>", "<sphere radius=\"0\"/>", CellError::UrdfStructure,
               "variant.urdf:29: link 'slider' collision '' has a non-positive or non-finite size");
  expect_error("<box size=\"0.3 0.1 0.1\"/>", "<box size=\"300 0.1 0.1\"/>",
               CellError::UrdfStructure,
               "variant.urdf:10: link 'link2' collision '' size or origin above kMaxCoordinateM");
}

TEST_F(CellVariant, ArmChainFromTheSrdf) {
  expect_error("", "", CellError::SrdfParse,
               "variant.srdf:3: group 'arm' needs <chain base_link=\"...\" tip_link=\"...\"/>",
               "<chain base_link=\"base_link\" tip_link=\"tcp\"/>", "");
  expect_error("", "", CellError::UrdfStructure,
               "variant.srdf:3: arm chain base_link -> nowhere names a link the URDF does not have",
               "tip_link=\"tcp\"", "tip_link=\"nowhere\"");
  expect_error("", "", CellError::UrdfStructure,
               "variant.srdf:3: link 'tcp' is not below 'slider' in the URDF tree",
               "base_link=\"base_link\"", "base_link=\"slider\"");
  // Without a group "arm", the default chain base_link -> tcp is named as such.
  expect_error("<link name=\"tcp\"/>", "<link name=\"tip\"/>", CellError::UrdfParse,
               "variant.urdf:28: joint 'probe_tcp' names unknown link 'tcp'",
               "<group name=\"arm\"><chain base_link=\"base_link\" tip_link=\"tcp\"/></group>", "");
  const std::string tcp =
      "<link name=\"tcp\"/>\n  <joint name=\"probe_tcp\" type=\"fixed\"><parent "
      "link=\"probe\"/><child link=\"tcp\"/>";
  const std::string tip =
      "<link name=\"tip\"/>\n  <joint name=\"probe_tcp\" type=\"fixed\"><parent "
      "link=\"probe\"/><child link=\"tip\"/>";
  expect_error(tcp, tip, CellError::UrdfStructure,
               "(default arm chain base_link -> tcp): arm chain base_link -> tcp names a link",
               "<group name=\"arm\"><chain base_link=\"base_link\" tip_link=\"tcp\"/></group>", "");
}

TEST_F(CellVariant, SrdfEntriesNeedTheirAttributes) {
  expect_error("", "", CellError::SrdfParse,
               "variant.srdf:8: disable_collisions needs link1 and link2", " link2=\"link2\"", "");
  expect_error("", "", CellError::SrdfParse,
               "variant.srdf:5: group_state 'home' joint needs a name and a numeric value",
               "value=\"0.1\"", "value=\"x\"");
}

TEST_F(CellVariant, ToolLinkIsTheNearestShapeAboveTheTip) {
  auto r = load("", "");
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->tool_link, r->link_index("probe"));  // tcp has no shape, probe has one
  // Without the probe's shape the tool is the flange (link6, itself without shapes).
  r = load(
      "<link name=\"probe\"><collision><geometry><box size=\"0.05 0.05 0.08\"/></geometry>"
      "</collision></link>",
      "<link name=\"probe\"/>");
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->tool_link, r->link_index("link6"));
}

TEST_F(CellVariant, MovableJointsAfterTheArmAndTheTable) {
  // A joint named table_joint is the table even when it is not the first one after the arm.
  const std::string extra =
      "  <link name=\"turntable\"/>\n"
      "  <joint name=\"table_joint\" type=\"continuous\"><parent link=\"world\"/>"
      "<child link=\"turntable\"/><axis xyz=\"0 0 1\"/><limit velocity=\"1\" "
      "effort=\"0\"/></joint>\n"
      "</robot>";
  auto r = load("</robot>", extra);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->tree.dof, 8u);
  EXPECT_EQ(r->joint_names[6], "slide");
  EXPECT_EQ(r->joint_names[7], "table_joint");
  EXPECT_EQ(r->table_q_index, 7);
  // One more movable joint is above kMaxJoints = 8: the error names the first one too many (q
  // indices follow the tree order; urdfdom orders a link's children by joint name).
  const std::string more = extra.substr(0, extra.size() - 8) +
                           "  <link name=\"lift\"/>\n"
                           "  <joint name=\"z_lift\" type=\"prismatic\"><parent link=\"world\"/>"
                           "<child link=\"lift\"/><axis xyz=\"0 0 1\"/>"
                           "<limit lower=\"0\" upper=\"1\" velocity=\"1\" effort=\"0\"/></joint>\n"
                           "</robot>";
  expect_error("</robot>", more, CellError::UrdfStructure,
               "variant.urdf:35: more than 8 movable joints");
}

}  // namespace
}  // namespace vigil::cell
