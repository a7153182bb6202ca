// vigil-check clearance: scene clearance of a cell at joint values, or the distance of two meshes.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "vigil/cell/cell_model.hpp"
#include "vigil/geometry/distance.hpp"
#include "vigil/geometry/scene.hpp"

namespace vigil::check {
namespace {

using nlohmann::json;
using namespace vigil::geometry;

constexpr const char* kUsage = R"(usage:
  vigil-check clearance [--cell DIR | --urdf FILE [--srdf FILE]] [--joints J1,...,J7 | --joints home]
                        [--margin M] [--all-pairs] [--fail-below MM] [--json]
  vigil-check clearance --mesh-a FILE [--pose-a x,y,z,r,p,y] [--scale-a S]
                        --mesh-b FILE [--pose-b x,y,z,r,p,y] [--scale-b S] [--margin M] [--json]

  --joints      joint values in DEGREES, comma-separated, in cell order: arm J1..J6 then the
                rotary table (7 values; a cell with fewer joints takes that many). Default: the
                SRDF "home" state.
  --pose-*      x,y,z in metres, roll,pitch,yaw in degrees (URDF rpy: fixed axes X, Y, Z).
  --scale-*     uniform mesh scale (e.g. 0.001 for an STL in millimetres). Default 1.
  --margin      protective margin added to every body, metres. Default 0.
  --all-pairs   compute and print every pair's distance (text: sorted, nearest first).
  --fail-below  exit 3 when the minimum clearance is below MM millimetres (or a collision).
  --json        machine-readable output on stdout.
exit: 0 ok, 1 bad input (file, value), 2 usage, 3 below --fail-below.
)";

int fail(const std::string& msg) {
  std::fprintf(stderr, "vigil-check clearance: %s\n", msg.c_str());
  return 1;
}
int usage_error(const std::string& msg) {
  std::fprintf(stderr, "vigil-check clearance: %s\n%s", msg.c_str(), kUsage);
  return 2;
}

json vec(const Vec3& v) { return json::array({v.x(), v.y(), v.z()}); }

struct Options {
  std::string cell_dir, urdf, srdf, joints, mesh_a, mesh_b, pose_a, pose_b;
  double scale_a = 1.0, scale_b = 1.0, margin = 0.0, fail_below_mm = -1.0;
  bool json = false, all_pairs = false, fail_below = false;
};

bool parse_pose(const std::string& text, Iso3& T) {
  double v[6];
  std::size_t n = 0;
  if (!parse_list(text, 6, v, n)) return false;
  T = Iso3::Identity();
  T.translation() = Vec3(v[0], v[1], v[2]);
  T.linear() = (Eigen::AngleAxisd(deg2rad(v[5]), Vec3::UnitZ()) *
                Eigen::AngleAxisd(deg2rad(v[4]), Vec3::UnitY()) *
                Eigen::AngleAxisd(deg2rad(v[3]), Vec3::UnitX()))
                   .toRotationMatrix();
  return true;
}

int run_meshes(const Options& o) {
  if (o.mesh_a.empty() || o.mesh_b.empty()) return usage_error("--mesh-a and --mesh-b go together");
  Iso3 Ta = Iso3::Identity(), Tb = Iso3::Identity();
  if (!o.pose_a.empty() && !parse_pose(o.pose_a, Ta)) {
    return fail("--pose-a '" + o.pose_a + "': expected 6 numbers x,y,z,roll,pitch,yaw");
  }
  if (!o.pose_b.empty() && !parse_pose(o.pose_b, Tb)) {
    return fail("--pose-b '" + o.pose_b + "': expected 6 numbers x,y,z,roll,pitch,yaw");
  }
  auto a = ConvexShape::from_mesh_file(o.mesh_a, Vec3::Constant(o.scale_a), o.margin);
  if (!a) return fail(a.error().message);
  auto b = ConvexShape::from_mesh_file(o.mesh_b, Vec3::Constant(o.scale_b), o.margin);
  if (!b) return fail(b.error().message);
  DistanceResult r;
  distance(*a, Ta, *b, Tb, DistanceRequest{}, r);
  const bool collision = counts_as_collision(r.status);
  if (o.json) {
    json j = {{"mode", "meshes"},
              {"mesh_a", o.mesh_a},
              {"mesh_b", o.mesh_b},
              {"hull_vertices_a", a->hull_data()->vertices.size()},
              {"hull_vertices_b", b->hull_data()->vertices.size()},
              {"distance_m", r.distance},
              {"status", to_string(r.status)},
              {"collision", collision},
              {"witness_a", vec(r.point_a)},
              {"witness_b", vec(r.point_b)},
              {"normal", vec(r.normal)}};
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    std::printf("mesh a: %s (hull of %zu vertices)\n", o.mesh_a.c_str(), a->hull_data()->vertices.size());
    std::printf("mesh b: %s (hull of %zu vertices)\n", o.mesh_b.c_str(), b->hull_data()->vertices.size());
    std::printf("distance: %.3f mm (%s)%s\n", r.distance * 1e3, to_string(r.status),
                collision ? "  COLLISION" : "");
    std::printf("witness a: %.6f %.6f %.6f m\nwitness b: %.6f %.6f %.6f m\n", r.point_a.x(),
                r.point_a.y(), r.point_a.z(), r.point_b.x(), r.point_b.y(), r.point_b.z());
  }
  if (o.fail_below && (collision || r.distance * 1e3 < o.fail_below_mm)) return 3;
  return 0;
}

int run_cell(const Options& o) {
  auto cell = !o.urdf.empty() ? cell::load_cell(o.urdf, o.srdf)
                              : cell::load_cell(o.cell_dir.empty() ? cell::reference_cell_dir()
                                                                   : std::filesystem::path(o.cell_dir));
  if (!cell) return fail(cell.error().message);
  SceneOptions so;
  so.margin = o.margin;
  auto scene = Scene::from_cell(*cell, so);
  if (!scene) return fail(scene.error().message);
  const std::size_t dof = cell->tree.dof;
  JointArray q = cell->home;
  if (!o.joints.empty() && o.joints != "home") {
    double v[kMaxJoints];
    std::size_t n = 0;
    if (!parse_list(o.joints, 0, v, n) || n > kMaxJoints) {
      return fail("--joints '" + o.joints + "': expected " + std::to_string(dof) +
                  " comma-separated numbers (degrees)");
    }
    if (n != dof) {
      return fail("--joints: got " + std::to_string(n) + " values, the cell has " +
                  std::to_string(dof) + " joints (arm J1..J6, then the table)");
    }
    q = JointArray{};
    for (std::size_t i = 0; i < n; ++i) q[i] = deg2rad(v[i]);
    for (const auto& j : cell->tree.joints) {
      if (j.q_index < 0 || j.type != kinematics::JointType::Revolute) continue;
      const Scalar x = q[static_cast<std::size_t>(j.q_index)];
      if (std::isfinite(j.lower) && std::isfinite(j.upper) && (x < j.lower - 1e-9 || x > j.upper + 1e-9)) {
        const std::string name = static_cast<std::size_t>(j.q_index) < cell->joint_names.size()
                                     ? cell->joint_names[static_cast<std::size_t>(j.q_index)]
                                     : "joint " + std::to_string(j.q_index + 1);
        char buf[200];
        std::snprintf(buf, sizeof buf, "--joints: %s = %.3f deg is outside its limits [%.3f, %.3f] deg",
                      name.c_str(), rad2deg(x), rad2deg(j.lower), rad2deg(j.upper));
        return fail(buf);
      }
    }
  }
  ClearanceRequest req;
  req.per_pair = o.all_pairs;
  ClearanceResult res;
  scene->clearance(q, req, res);
  const auto pair_json = [&](int k) {
    const auto& p = scene->pair(k);
    return json{{"a", scene->body(p.body_a).name},
                {"b", scene->body(p.body_b).name},
                {"distance_m", res.pairs[static_cast<std::size_t>(k)].distance},
                {"exact", res.pairs[static_cast<std::size_t>(k)].exact},
                {"status", to_string(res.pairs[static_cast<std::size_t>(k)].status)},
                {"d_low_m", p.d_low},
                {"d_high_m", p.d_high}};
  };
  std::vector<int> order(scene->pair_count());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = static_cast<int>(k);
  std::sort(order.begin(), order.end(), [&](int x, int y) {
    return res.pairs[static_cast<std::size_t>(x)].distance < res.pairs[static_cast<std::size_t>(y)].distance;
  });
  std::vector<double> joints_deg;
  for (std::size_t i = 0; i < dof; ++i) joints_deg.push_back(rad2deg(q[i]));
  const std::string closest_a = res.closest_pair >= 0 ? scene->body(scene->pair(res.closest_pair).body_a).name : "";
  const std::string closest_b = res.closest_pair >= 0 ? scene->body(scene->pair(res.closest_pair).body_b).name : "";
  if (o.json) {
    json j = {{"mode", "cell"},
              {"cell", cell->name},
              {"urdf", cell->urdf_file.string()},
              {"srdf", cell->srdf_file.string()},
              {"bodies", scene->body_count()},
              {"pairs", scene->pair_count()},
              {"joint_names", cell->joint_names},
              {"joints_deg", joints_deg},
              {"min_clearance_m", res.min_distance},
              {"min_exact", res.min_exact},
              {"closest_pair", {{"index", res.closest_pair}, {"a", closest_a}, {"b", closest_b}}},
              {"status", to_string(res.closest_status)},
              {"collision", res.collision},
              {"witness_a", vec(res.point_a)},
              {"witness_b", vec(res.point_b)}};
    json under = json::array();
    for (auto k : res.under_low) under.push_back(pair_json(k));
    j["under_d_low"] = under;
    if (o.all_pairs) {
      json all = json::array();
      for (std::size_t k = 0; k < scene->pair_count(); ++k) all.push_back(pair_json(static_cast<int>(k)));
      j["pair_distances"] = all;
    }
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    std::printf("cell: %s (%zu bodies, %zu pairs)\n", cell->name.c_str(), scene->body_count(), scene->pair_count());
    std::printf("joints (deg):");
    for (double d : joints_deg) std::printf(" %.3f", d);
    std::printf("\nmin clearance: %.3f mm  %s <-> %s  (%s%s)\n", res.min_distance * 1e3, closest_a.c_str(),
                closest_b.c_str(), to_string(res.closest_status), res.min_exact ? "" : ", lower bound");
    std::printf("witness a: %.6f %.6f %.6f m\nwitness b: %.6f %.6f %.6f m\n", res.point_a.x(), res.point_a.y(),
                res.point_a.z(), res.point_b.x(), res.point_b.y(), res.point_b.z());
    std::printf("collision: %s\npairs under d_low: %zu\n", res.collision ? "YES" : "no", res.under_low.size());
    for (auto k : res.under_low) {
      std::printf("  %-44s %9.3f mm (d_low %.1f mm)\n", scene->pair_name(k).c_str(),
                  res.pairs[k].distance * 1e3, scene->pair(k).d_low * 1e3);
    }
    if (o.all_pairs) {
      std::printf("all pairs (nearest first):\n");
      for (int k : order) {
        std::printf("  %-44s %9.3f mm  %s\n", scene->pair_name(k).c_str(),
                    res.pairs[static_cast<std::size_t>(k)].distance * 1e3,
                    to_string(res.pairs[static_cast<std::size_t>(k)].status));
      }
    }
  }
  if (o.fail_below && (res.collision || res.min_distance * 1e3 < o.fail_below_mm)) return 3;
  return 0;
}

int run(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto value = [&](std::string& out) {
      if (i + 1 >= argc) return false;
      out = argv[++i];
      return true;
    };
    const auto number = [&](double& out) {
      std::string s;
      if (!value(s)) return false;
      return parse_double(s, out);
    };
    bool ok = true;
    if (a == "--help" || a == "-h") {
      std::printf("%s", kUsage);
      return 0;
    } else if (a == "--json") {
      o.json = true;
    } else if (a == "--all-pairs") {
      o.all_pairs = true;
    } else if (a == "--cell") {
      ok = value(o.cell_dir);
    } else if (a == "--urdf") {
      ok = value(o.urdf);
    } else if (a == "--srdf") {
      ok = value(o.srdf);
    } else if (a == "--joints") {
      ok = value(o.joints);
    } else if (a == "--mesh-a") {
      ok = value(o.mesh_a);
    } else if (a == "--mesh-b") {
      ok = value(o.mesh_b);
    } else if (a == "--pose-a") {
      ok = value(o.pose_a);
    } else if (a == "--pose-b") {
      ok = value(o.pose_b);
    } else if (a == "--scale-a") {
      ok = number(o.scale_a) && o.scale_a > 0;
    } else if (a == "--scale-b") {
      ok = number(o.scale_b) && o.scale_b > 0;
    } else if (a == "--margin") {
      ok = number(o.margin) && o.margin >= 0;
    } else if (a == "--fail-below") {
      ok = number(o.fail_below_mm);
      o.fail_below = true;
    } else {
      return usage_error("unknown option '" + a + "'");
    }
    if (!ok) return usage_error("option " + a + ": missing or invalid value");
  }
  const bool meshes = !o.mesh_a.empty() || !o.mesh_b.empty();
  if (meshes && (!o.cell_dir.empty() || !o.urdf.empty() || !o.joints.empty())) {
    return usage_error("--mesh-a/--mesh-b cannot be combined with --cell, --urdf or --joints");
  }
  if (!o.cell_dir.empty() && !o.urdf.empty()) return usage_error("--cell and --urdf exclude each other");
  if (!o.srdf.empty() && o.urdf.empty()) return usage_error("--srdf needs --urdf");
  return meshes ? run_meshes(o) : run_cell(o);
}

}  // namespace
}  // namespace vigil::check

VIGIL_CHECK_COMMAND(clearance, "clearance of a cell at joint values, or distance of two meshes",
                    vigil::check::run)
