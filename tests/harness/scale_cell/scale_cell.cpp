// Scale cells: arm copies spliced into the reference tree, static bodies placed from a seed.
#include "scale_cell.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <random>
#include <set>

#include "vigil/cell/scene_from_cell.hpp"

namespace vigil::geometry::scale {
namespace {

// Bases of the arms, world xy, m: a 2 x 2 grid, 2.2 m and 2.4 m apart (beyond two reaches).
constexpr std::array<std::array<Scalar, 2>, kMaxScaleRobots> kBases{
    {{0.0, 0.0}, {-2.2, 0.0}, {0.0, 2.4}, {-2.2, 2.4}}};
// The reference arm stretched out reaches about 0.95 m from its base axis (probe included, plus
// the link meshes' thickness): static bodies keep their bounding circle this far from every base.
constexpr Scalar kKeepOutM = 1.10;
constexpr Scalar kFloorZ = -0.60;  // the pedestal's foot (docs/cell.md)
// The links one arm copy takes along (tcp has no collision element).
const std::set<std::string> kArmLinks{"pedestal", "base_link", "link1", "link2", "link3",
                                      "link4",    "link5",     "link6", "probe"};
const std::set<std::string> kArmMoving{"link1", "link2", "link3",     "link4", "link5",
                                       "link6", "probe", "table_top", "part"};

Iso3 translate(Scalar x, Scalar y, Scalar z) {
  Iso3 T = Iso3::Identity();
  T.translation() = Vec3(x, y, z);
  return T;
}

/// Adds a copy of the reference arm at base `k` (1-based index into kBases), same q indices.
Result<int, std::string> add_arm_copy(cell::CellModel& c, const cell::CellModel& ref, int k) {
  const std::string prefix = "r" + std::to_string(k) + "_";
  const Iso3 offset = translate(kBases[static_cast<std::size_t>(k - 1)][0],
                                kBases[static_cast<std::size_t>(k - 1)][1], 0.0);
  std::map<int, int> copy_of;  // reference link -> copied link
  for (const auto& j : ref.tree.joints) {
    const auto child = static_cast<std::size_t>(j.child_link);
    if (child >= ref.links.size() || kArmLinks.count(ref.links[child].name) == 0) continue;
    if (c.tree.link_count >= kMaxLinks)
      return std::string("arm copy ") + std::to_string(k) + ": more than kMaxLinks";
    const int link = static_cast<int>(c.tree.link_count++);
    kinematics::TreeJoint nj = j;
    nj.child_link = static_cast<std::int16_t>(link);
    if (auto it = copy_of.find(j.parent_link); it != copy_of.end()) {
      nj.parent_link = static_cast<std::int16_t>(it->second);
    } else {
      nj.T_parent_joint = offset * j.T_parent_joint;  // hangs off the world (or a fixture)
    }
    if (!c.tree.joints.push_back(nj))
      return std::string("arm copy ") + std::to_string(k) + ": more than kMaxLinks joints";
    copy_of[j.child_link] = link;
    cell::LinkSpec spec = ref.links[child];
    spec.name = prefix + spec.name;
    c.links.resize(static_cast<std::size_t>(link) + 1);
    c.links[static_cast<std::size_t>(link)] = spec;
  }
  for (const auto& [a, b] : ref.disabled_pairs) {
    const auto ia = copy_of.find(a), ib = copy_of.find(b);
    if (ia != copy_of.end() && ib != copy_of.end())
      c.disabled_pairs.emplace_back(ia->second, ib->second);
  }
  return k;
}

/// Robot owning a link's moving bodies (0: fixed to the world).
int robot_of_link(const std::string& name) {
  int robot = 1;
  std::string base = name;
  if (name.size() > 3 && name[0] == 'r' && name[2] == '_' && name[1] >= '2' && name[1] <= '9') {
    robot = name[1] - '0';
    base = name.substr(3);
  }
  return kArmMoving.count(base) ? robot : 0;
}

struct Placed {
  std::string name;
  ConvexShape shape;
  Iso3 pose;
};

bool clear_of_bases(Scalar x, Scalar y, Scalar radius_xy) {
  return std::all_of(kBases.begin(), kBases.end(), [&](const auto& b) {
    return std::hypot(x - b[0], y - b[1]) >= kKeepOutM + radius_xy;
  });
}

/// `count` static bodies: fence panels on the cell's perimeter, racks (boxes) and fixtures
/// (hulls of random points) in between. The cell grows with the count at constant density.
Result<std::vector<Placed>, std::string> place_statics(std::size_t count, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  const auto uni = [&](Scalar lo, Scalar hi) {
    return std::uniform_real_distribution<Scalar>(lo, hi)(rng);
  };
  std::vector<Placed> out;
  // Centre of the robot grid; perimeter radius so that the area per body stays constant
  // (one body per square metre), at least 3 m.
  const Scalar cx = -1.1, cy = 1.2;
  const Scalar radius = std::max(3.0, std::sqrt(static_cast<Scalar>(count) / kPi));
  const std::size_t fences =
      std::min<std::size_t>(count / 4, static_cast<std::size_t>(2.0 * kPi * radius / 1.3));
  for (std::size_t i = 0; i < fences; ++i) {
    const Scalar a = 2.0 * kPi * static_cast<Scalar>(i) / static_cast<Scalar>(fences);
    const Scalar x = cx + radius * std::cos(a), y = cy + radius * std::sin(a);
    if (!clear_of_bases(x, y, 0.6)) continue;
    Iso3 T = translate(x, y, kFloorZ + 1.0);
    T.linear() = Eigen::AngleAxisd(a + kPi / 2, Vec3::UnitZ()).toRotationMatrix();
    out.push_back({"gen/fence_" + std::to_string(i), ConvexShape::box(Vec3(1.2, 0.04, 2.0)), T});
  }
  for (std::size_t guard = 0; out.size() < count; ++guard) {
    const std::size_t i = out.size();
    if (guard > 100 * count + 1000)
      return std::string("could not place ") + std::to_string(count) + " bodies";
    const Scalar r = radius * std::sqrt(uni(0.0, 1.0)) * 0.95;
    const Scalar a = uni(0.0, 2.0 * kPi);
    const Scalar x = cx + r * std::cos(a), y = cy + r * std::sin(a);
    Placed p;
    Scalar radius_xy = 0.0;
    if (i % 2 == 0) {  // rack or fixture block standing on the floor
      const Vec3 size(uni(0.15, 0.7), uni(0.15, 0.6), uni(0.3, 1.9));
      radius_xy = 0.5 * std::hypot(size.x(), size.y());
      p.name = "gen/rack_" + std::to_string(i);
      p.shape = ConvexShape::box(size);
      p.pose = translate(x, y, kFloorZ + 0.5 * size.z());
    } else {  // fixture: hull of points in an ellipsoid, on a stand height
      const Vec3 axes(uni(0.05, 0.25), uni(0.05, 0.25), uni(0.05, 0.2));
      std::normal_distribution<Scalar> g(0.0, 1.0);
      std::vector<Vec3> pts;
      const int n = 12 + static_cast<int>(uni(0.0, 40.0));
      for (int k = 0; k < n; ++k)
        pts.push_back(Vec3(g(rng), g(rng), g(rng)).normalized().cwiseProduct(axes));
      auto hull = ConvexShape::hull(pts);
      if (!hull) return "fixture " + std::to_string(i) + ": " + hull.error().message;
      radius_xy = std::max(axes.x(), axes.y());
      p.name = "gen/fixture_" + std::to_string(i);
      p.shape = std::move(*hull);
      p.pose = translate(x, y, uni(-0.4, 0.9));
      p.pose.linear() = Eigen::AngleAxisd(uni(0.0, 2.0 * kPi), Vec3::UnitZ()).toRotationMatrix();
    }
    if (!clear_of_bases(x, y, radius_xy)) continue;
    out.push_back(std::move(p));
  }
  return out;
}

}  // namespace

Result<ScaleCell, std::string> make_scale_cell(const cell::CellModel& reference,
                                               const ScaleCellSpec& spec, int robot) {
  std::size_t ref_bodies = 0;
  for (const auto& l : reference.links) ref_bodies += l.collision.size();
  if (spec.robots < 1 || spec.robots > kMaxScaleRobots) {
    return "robots " + std::to_string(spec.robots) + ": need 1.." + std::to_string(kMaxScaleRobots);
  }
  if (robot < 0 || robot > spec.robots) {
    return "robot " + std::to_string(robot) + ": need 0 (all) or 1.." + std::to_string(spec.robots);
  }
  if (spec.bodies < ref_bodies) {
    return "bodies " + std::to_string(spec.bodies) + ": the reference cell alone has " +
           std::to_string(ref_bodies);
  }
  ScaleCell out;
  out.cell = reference;
  out.cell.name =
      reference.name + "+scale" + std::to_string(spec.bodies) + "x" + std::to_string(spec.robots);
  for (int k = 2; k <= spec.robots; ++k) {
    auto r = add_arm_copy(out.cell, reference, k);
    if (!r) return r.error();
  }
  if (robot > 0) {
    // Another robot's watchdog guards the pairs without this robot's moving links: disabled
    // here the way an SRDF disables them, so that scene_from_cell's rules decide the rest.
    const std::size_t nl = out.cell.links.size();
    const auto mine = [&](std::size_t l) { return robot_of_link(out.cell.links[l].name) == robot; };
    for (std::size_t a = 0; a < nl; ++a)
      for (std::size_t b = a + 1; b < nl; ++b)
        if (!mine(a) && !mine(b))
          out.cell.disabled_pairs.emplace_back(static_cast<int>(a), static_cast<int>(b));
  }
  auto scene = cell::scene_from_cell(out.cell);
  if (!scene) return "scale cell: " + scene.error().message;
  out.scene = std::move(*scene);
  for (const auto& b : out.scene.bodies()) {
    out.robot_of_body.push_back(
        robot_of_link(out.cell.links[static_cast<std::size_t>(b.link)].name));
  }
  const std::size_t moving_before = out.scene.body_count();
  out.generated = spec.bodies - ref_bodies;
  auto statics = place_statics(out.generated, spec.seed);
  if (!statics) return statics.error();
  for (auto& p : *statics) {
    auto b = out.scene.add_body(p.name, 0, std::move(p.shape), p.pose, false);
    if (!b) return b.error().message;
    out.robot_of_body.push_back(0);
    // Every moving body against the new obstacle (world-fixed: never adjacent, never disabled).
    for (std::size_t m = 0; m < moving_before; ++m) {
      if (!out.scene.body(static_cast<int>(m)).moving) continue;
      if (robot > 0 && out.robot_of_body[m] != robot) continue;
      auto pr = out.scene.add_pair(static_cast<int>(m), *b);
      if (!pr)
        return "scale cell of " + std::to_string(spec.bodies) + " bodies, " +
               std::to_string(spec.robots) + " robot(s): " + pr.error().message;
    }
  }
  return out;
}

std::vector<JointArray> random_configurations(const kinematics::Tree& tree, int n,
                                              std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<JointArray> out;
  for (int i = 0; i < n; ++i) {
    JointArray q{};
    for (const auto& j : tree.joints) {
      if (j.q_index < 0) continue;
      const Scalar lo = std::isfinite(j.lower) ? j.lower : -kPi;
      const Scalar hi = std::isfinite(j.upper) ? j.upper : kPi;
      q[static_cast<std::size_t>(j.q_index)] = std::uniform_real_distribution<Scalar>(lo, hi)(rng);
    }
    out.push_back(q);
  }
  return out;
}

}  // namespace vigil::geometry::scale
