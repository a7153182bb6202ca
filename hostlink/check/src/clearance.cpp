// vigil-check clearance: scene clearance of a cell at joint values, or the distance of two meshes.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "vigil/cell/cell_model.hpp"
#include "vigil/cell/fingerprint.hpp"
#include "vigil/cell/scene_from_cell.hpp"
#include "vigil/core/limits.hpp"
#include "vigil/core/parse_number.hpp"
#include "vigil/geometry/distance.hpp"
#include "vigil/geometry/scene.hpp"
#include "vigil/watchdog/watchdog_params.hpp"

namespace vigil::check {
namespace {

using nlohmann::json;
using namespace vigil::geometry;

constexpr const char* kUsage = R"(usage:
  vigil-check clearance [--cell DIR [--params FILE] | --urdf FILE [--srdf FILE]]
                        [--joints J1,...,J7 | --joints home]
                        [--margin-mm MM] [--all-pairs] [--fail-below-mm MM] [--json FILE|-]
  vigil-check clearance --mesh-a FILE [--pose-a x,y,z,r,p,y] [--scale-a S]
                        --mesh-b FILE [--pose-b x,y,z,r,p,y] [--scale-b S] [--margin-mm MM] [--json FILE|-]

  --joints      joint values in DEGREES, comma-separated, in cell order: arm J1..J6 then the
                rotary table (7 values; a cell with fewer joints takes that many). Default: the
                SRDF "home" state.
  --pose-*      x,y,z in metres, roll,pitch,yaw in degrees (URDF rpy: fixed axes X, Y, Z).
  --scale-*     uniform mesh scale (e.g. 0.001 for an STL in millimetres). Default 1.
  --params      parameter file whose watchdog: section gives the pair thresholds d_low/d_high
                (default DIR/params.yaml when it exists; without one: the scene defaults 10/50 mm).
  --margin-mm   protective margin added to every body, millimetres. Default 0.
  --all-pairs   compute and print every pair's distance (text: sorted, nearest first).
  --fail-below-mm  exit 1 when the minimum clearance is below MM millimetres (or a collision).
  --json FILE   write the JSON result to FILE ('-': stdout, instead of the text).
exit (docs/cli.md): 0 ok, 1 below --fail-below-mm, 2 bad option or value, 3 bad input file.
)";

/// A bad input file (cell, params, mesh): exit 3.
int fail(const std::string& msg) {
  std::fprintf(stderr, "vigil-check clearance: %s\n", msg.c_str());
  return 3;
}
/// A bad option or option value: exit 2, one line.
int usage_error(const std::string& msg) {
  std::fprintf(stderr, "vigil-check clearance: %s (see vigil-check clearance --help)\n",
               msg.c_str());
  return 2;
}

/// Writes the JSON to the --json target ('-': stdout). False when the file cannot be written.
bool emit_json(const std::string& target, const json& j) {
  const std::string text = j.dump(2) + "\n";
  if (target == "-") {
    std::fputs(text.c_str(), stdout);
    return true;
  }
  std::ofstream out(target);
  out << text;
  if (!out) {
    std::fprintf(stderr, "vigil-check clearance: %s: cannot write\n", target.c_str());
    return false;
  }
  return true;
}

json vec(const Vec3& v) { return json::array({v.x(), v.y(), v.z()}); }

struct Options {
  std::string cell_dir, params, urdf, srdf, joints, mesh_a, mesh_b, pose_a, pose_b, json_file;
  double scale_a = 1.0, scale_b = 1.0, margin_m = 0.0, fail_below_mm = -1.0;
  bool json = false, all_pairs = false,
       fail_below = false;  ///< json: JSON on stdout instead of text
};

/// x,y,z (m) and roll,pitch,yaw (deg) of --pose-a/--pose-b; the BadOption error names the option
/// and the limit.
Result<Iso3, StepError> parse_pose(const std::string& option, const std::string& text) {
  double v[6];
  std::size_t n = 0;
  if (!parse_list(text, 6, v, n))
    return bad_option(option + " '" + text + "': expected 6 numbers x,y,z,roll,pitch,yaw");
  static constexpr const char* kNames[6] = {"x", "y", "z", "roll", "pitch", "yaw"};
  for (std::size_t i = 0; i < 6; ++i) {
    const bool angle = i >= 3;
    const double limit = angle ? kMaxAngleDeg : kMaxCoordinateM;
    if (std::fabs(v[i]) > limit) {
      char buf[200];
      std::snprintf(buf, sizeof buf, "%s: %s = %g %s is beyond %s = %g %s", option.c_str(),
                    kNames[i], v[i], angle ? "deg" : "m",
                    angle ? "kMaxAngleDeg" : "kMaxCoordinateM", limit, angle ? "deg" : "m");
      return bad_option(buf);
    }
  }
  Iso3 T = Iso3::Identity();
  T.translation() = Vec3(v[0], v[1], v[2]);
  T.linear() = (Eigen::AngleAxisd(deg2rad(v[5]), Vec3::UnitZ()) *
                Eigen::AngleAxisd(deg2rad(v[4]), Vec3::UnitY()) *
                Eigen::AngleAxisd(deg2rad(v[3]), Vec3::UnitX()))
                   .toRotationMatrix();
  return T;
}

int run_meshes(const Options& o) {
  if (o.mesh_a.empty() || o.mesh_b.empty()) return usage_error("--mesh-a and --mesh-b go together");
  Iso3 Ta = Iso3::Identity(), Tb = Iso3::Identity();
  if (!o.pose_a.empty()) {
    auto pose = parse_pose("--pose-a", o.pose_a);
    if (!pose) return usage_error(pose.error().message);
    Ta = *pose;
  }
  if (!o.pose_b.empty()) {
    auto pose = parse_pose("--pose-b", o.pose_b);
    if (!pose) return usage_error(pose.error().message);
    Tb = *pose;
  }
  auto a = ConvexShape::from_mesh_file(o.mesh_a, Vec3::Constant(o.scale_a), o.margin_m);
  if (!a) return fail(a.error().message);
  auto b = ConvexShape::from_mesh_file(o.mesh_b, Vec3::Constant(o.scale_b), o.margin_m);
  if (!b) return fail(b.error().message);
  DistanceResult r;
  distance(*a, Ta, *b, Tb, DistanceRequest{}, r);
  const bool collision = counts_as_collision(r.status);
  if (!o.json_file.empty()) {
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
    if (!emit_json(o.json_file, j)) return 1;
  }
  if (!o.json) {
    std::printf("mesh a: %s (hull of %zu vertices)\n", o.mesh_a.c_str(),
                a->hull_data()->vertices.size());
    std::printf("mesh b: %s (hull of %zu vertices)\n", o.mesh_b.c_str(),
                b->hull_data()->vertices.size());
    std::printf("distance: %.3f mm (%s)%s\n", r.distance * 1e3, to_string(r.status),
                collision ? "  COLLISION" : "");
    std::printf("witness a: %.6f %.6f %.6f m\nwitness b: %.6f %.6f %.6f m\n", r.point_a.x(),
                r.point_a.y(), r.point_a.z(), r.point_b.x(), r.point_b.y(), r.point_b.z());
  }
  if (o.fail_below && (collision || r.distance * 1e3 < o.fail_below_mm)) return 1;
  return 0;
}

/// Prints a step's error and returns its exit code.
int exit_with(const StepError& e) {
  return e.code == check::CheckError::BadOption ? usage_error(e.message) : fail(e.message);
}

/// The cell mode's inputs: the cell, its folder, and the watchdog's thresholds when a params
/// file is given (or DIR/params.yaml exists).
struct CellSetup {
  cell::CellModel cell;
  std::filesystem::path dir, params;
  std::optional<watchdog::WatchdogParams> wd;
};

Result<CellSetup, StepError> load_cell_setup(const Options& o) {
  auto cell = !o.urdf.empty()
                  ? cell::load_cell(o.urdf, o.srdf)
                  : cell::load_cell(o.cell_dir.empty() ? cell::reference_cell_dir()
                                                       : std::filesystem::path(o.cell_dir));
  if (!cell) return bad_input(cell.error().message);
  CellSetup s;
  s.cell = std::move(cell).value();
  s.dir = !o.urdf.empty()      ? std::filesystem::path(o.urdf).parent_path()
          : o.cell_dir.empty() ? cell::reference_cell_dir()
                               : std::filesystem::path(o.cell_dir);
  // The watchdog's thresholds (its watchdog: section), so that "under d_low" means what the
  // watchdog would act on. Explicit --params must exist; the default one may be absent.
  s.params = o.params;
  if (s.params.empty() && o.urdf.empty() && std::filesystem::exists(s.dir / "params.yaml")) {
    s.params = s.dir / "params.yaml";
  }
  if (!s.params.empty()) {
    auto p = watchdog::load_watchdog_params(s.params, s.cell);
    if (!p) return bad_input(p.error().message);
    s.wd = std::move(p).value();
  }
  return s;
}

/// The cell's scene with the watchdog's pair thresholds, if any.
Result<Scene, StepError> cell_scene(const CellSetup& s, double margin_m) {
  SceneOptions so;
  so.margin = margin_m;
  auto scene = cell::scene_from_cell(s.cell, so);
  if (!scene) return bad_input(scene.error().message);
  if (s.wd) {
    scene->set_all_thresholds(s.wd->default_d_low_m, s.wd->default_d_high_m);
    for (const auto& t : s.wd->pairs) {
      auto st = scene->set_link_pair_thresholds(t.link_a, t.link_b, t.d_low_m, t.d_high_m);
      if (!st)
        return bad_input(s.params.string() + ": watchdog.pairs " + t.link_a + "/" + t.link_b +
                         ": " + st.error().message);
    }
  }
  return std::move(scene).value();
}

/// Revolute joints with finite limits must be within them (1e-9 rad tolerance).
Status<StepError> check_joint_limits(const cell::CellModel& cell, const JointArray& q) {
  for (const auto& j : cell.tree.joints) {
    if (j.q_index < 0 || j.type != kinematics::JointType::Revolute) continue;
    const Scalar x = q[static_cast<std::size_t>(j.q_index)];
    if (std::isfinite(j.lower) && std::isfinite(j.upper) &&
        (x < j.lower - 1e-9 || x > j.upper + 1e-9)) {
      const std::string name = static_cast<std::size_t>(j.q_index) < cell.joint_names.size()
                                   ? cell.joint_names[static_cast<std::size_t>(j.q_index)]
                                   : "joint " + std::to_string(j.q_index + 1);
      char buf[200];
      std::snprintf(buf, sizeof buf,
                    "--joints: %s = %.3f deg is outside its limits [%.3f, %.3f] deg", name.c_str(),
                    rad2deg(x), rad2deg(j.lower), rad2deg(j.upper));
      return bad_option(buf);
    }
  }
  return {};
}

/// --joints (degrees, one per cell joint) in radians, or the SRDF home state.
Result<JointArray, StepError> joints_of(const Options& o, const cell::CellModel& cell) {
  if (o.joints.empty() || o.joints == "home") return cell.home;
  const std::size_t dof = cell.tree.dof;
  double v[kMaxJoints];
  std::size_t n = 0;
  if (!parse_list(o.joints, 0, v, n) || n > kMaxJoints) {
    return bad_option("--joints '" + o.joints + "': expected " + std::to_string(dof) +
                      " comma-separated numbers (degrees)");
  }
  if (n != dof) {
    return bad_option("--joints: got " + std::to_string(n) + " values, the cell has " +
                      std::to_string(dof) + " joints (arm J1..J6, then the table)");
  }
  JointArray q{};
  for (std::size_t i = 0; i < n; ++i) {
    // Joints without finite limits (the continuous table) are still bounded.
    if (std::fabs(v[i]) > kMaxAngleDeg) {
      char buf[200];
      std::snprintf(buf, sizeof buf, "--joints: value %zu = %g deg is beyond kMaxAngleDeg = %g deg",
                    i + 1, v[i], kMaxAngleDeg);
      return bad_option(buf);
    }
    q[i] = deg2rad(v[i]);
  }
  if (auto s = check_joint_limits(cell, q); !s) return s.error();
  return q;
}

/// Everything the cell mode reports, computed.
struct CellReport {
  const CellSetup& setup;
  const cell::CellFingerprint& fingerprint;
  const Scene& scene;
  const ClearanceResult& res;
  std::string thresholds;  ///< where d_low/d_high come from
  std::vector<double> joints_deg;
  std::string closest_a, closest_b;  ///< body names of the closest pair ("" when none)
};

json pair_json(const Scene& scene, const ClearanceResult& res, int k) {
  const auto& p = scene.pair(k);
  return json{{"a", scene.body(p.body_a).name},
              {"b", scene.body(p.body_b).name},
              {"distance_m", res.pairs[static_cast<std::size_t>(k)].distance},
              {"exact", res.pairs[static_cast<std::size_t>(k)].exact},
              {"status", to_string(res.pairs[static_cast<std::size_t>(k)].status)},
              {"d_low_m", p.d_low},
              {"d_high_m", p.d_high}};
}

json cell_json(const CellReport& r, bool all_pairs) {
  const cell::CellModel& cell = r.setup.cell;
  const ClearanceResult& res = r.res;
  json j = {{"mode", "cell"},
            {"cell", cell.name},
            {"cell_dir", r.setup.dir.string()},
            {"params_file", r.setup.params.string()},
            {"thresholds", r.thresholds},
            {"cell_fingerprint", r.fingerprint.hex()},
            {"urdf", cell.urdf_file.string()},
            {"srdf", cell.srdf_file.string()},
            {"bodies", r.scene.body_count()},
            {"pairs", r.scene.pair_count()},
            {"joint_names", cell.joint_names},
            {"joints_deg", r.joints_deg},
            {"min_clearance_m", res.min_distance},
            {"min_exact", res.min_exact},
            {"closest_pair", {{"index", res.closest_pair}, {"a", r.closest_a}, {"b", r.closest_b}}},
            {"status", to_string(res.closest_status)},
            {"collision", res.collision},
            {"witness_a", vec(res.point_a)},
            {"witness_b", vec(res.point_b)}};
  json under = json::array();
  for (auto k : res.under_low) under.push_back(pair_json(r.scene, res, k));
  j["under_d_low"] = under;
  if (all_pairs) {
    json all = json::array();
    for (std::size_t k = 0; k < r.scene.pair_count(); ++k)
      all.push_back(pair_json(r.scene, res, static_cast<int>(k)));
    j["pair_distances"] = all;
  }
  return j;
}

void print_cell(const CellReport& r, bool all_pairs) {
  const ClearanceResult& res = r.res;
  const Scene& scene = r.scene;
  std::printf("cell: %s (%s, %zu bodies, %zu pairs), fingerprint %s\n",
              r.setup.dir.string().c_str(), r.setup.cell.name.c_str(), scene.body_count(),
              scene.pair_count(), r.fingerprint.short_hex().c_str());
  std::printf("thresholds: %s\n", r.thresholds.c_str());
  std::printf("joints (deg):");
  for (double d : r.joints_deg) std::printf(" %.3f", d);
  std::printf("\nmin clearance: %.3f mm  %s <-> %s  (%s%s)\n", res.min_distance * 1e3,
              r.closest_a.c_str(), r.closest_b.c_str(), to_string(res.closest_status),
              res.min_exact ? "" : ", lower bound");
  std::printf("witness a: %.6f %.6f %.6f m\nwitness b: %.6f %.6f %.6f m\n", res.point_a.x(),
              res.point_a.y(), res.point_a.z(), res.point_b.x(), res.point_b.y(), res.point_b.z());
  std::printf("collision: %s\npairs under d_low: %zu\n", res.collision ? "YES" : "no",
              res.under_low.size());
  for (auto k : res.under_low) {
    std::printf("  %-44s %9.3f mm (d_low %.1f mm)\n", scene.pair_name(k).c_str(),
                res.pairs[k].distance * 1e3, scene.pair(k).d_low * 1e3);
  }
  if (!all_pairs) return;
  std::vector<int> order(scene.pair_count());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = static_cast<int>(k);
  std::sort(order.begin(), order.end(), [&](int x, int y) {
    return res.pairs[static_cast<std::size_t>(x)].distance <
           res.pairs[static_cast<std::size_t>(y)].distance;
  });
  std::printf("all pairs (nearest first):\n");
  for (int k : order) {
    std::printf("  %-44s %9.3f mm  %s\n", scene.pair_name(k).c_str(),
                res.pairs[static_cast<std::size_t>(k)].distance * 1e3,
                to_string(res.pairs[static_cast<std::size_t>(k)].status));
  }
}

int run_cell(const Options& o) {
  auto setup = load_cell_setup(o);
  if (!setup) return exit_with(setup.error());
  const CellSetup& s = setup.value();
  auto fingerprint = cell::cell_fingerprint(s.cell, s.params);
  if (!fingerprint) return fail(fingerprint.error().message);
  auto scene = cell_scene(s, o.margin_m);
  if (!scene) return exit_with(scene.error());
  auto q = joints_of(o, s.cell);
  if (!q) return exit_with(q.error());
  ClearanceRequest req;
  req.per_pair = o.all_pairs;
  req.all_depths = true;  // the report lists every pair under d_low with its depth
  ClearanceResult res;
  scene->clearance(q.value(), req, res);
  CellReport r{s, fingerprint.value(), scene.value(), res, {}, {}, {}, {}};
  r.thresholds = s.wd ? "watchdog: section of " + s.params.string() : "scene defaults (10/50 mm)";
  for (std::size_t i = 0; i < s.cell.tree.dof; ++i) r.joints_deg.push_back(rad2deg(q.value()[i]));
  if (res.closest_pair >= 0) {
    r.closest_a = scene->body(scene->pair(res.closest_pair).body_a).name;
    r.closest_b = scene->body(scene->pair(res.closest_pair).body_b).name;
  }
  if (!o.json_file.empty() && !emit_json(o.json_file, cell_json(r, o.all_pairs))) return 1;
  if (!o.json) print_cell(r, o.all_pairs);
  if (o.fail_below && (res.collision || res.min_distance * 1e3 < o.fail_below_mm)) return 1;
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
    std::string bad_number;  // set by number(): the strict parser's message
    const auto number = [&](double& out, double lo, double hi, const char* expected) {
      std::string s;
      if (!value(s)) return false;
      const auto r = vigil::parse_double(s, lo, hi);
      if (!r) {
        bad_number = describe_number_error(a, s, r.error(), expected);
        return false;
      }
      out = *r;
      return true;
    };
    bool ok = true;
    if (a == "--help" || a == "-h") {
      std::printf("%s", kUsage);
      return 0;
    } else if (a == "--json") {
      ok = value(o.json_file) && !o.json_file.empty();
      o.json = o.json_file == "-";
    } else if (a == "--params") {
      ok = value(o.params) && !o.params.empty();
    } else if (a == "--margin" || a == "--fail-below") {
      return usage_error(a + " was renamed " + a + "-mm (millimetres)");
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
      ok = number(o.scale_a, 1e-9, 1e9, "a scale in (0, 1e9]");
    } else if (a == "--scale-b") {
      ok = number(o.scale_b, 1e-9, 1e9, "a scale in (0, 1e9]");
    } else if (a == "--margin-mm") {
      double mm = 0;
      ok = number(mm, 0.0, 1e4, "millimetres in [0, 10000]");
      o.margin_m = mm * 1e-3;
    } else if (a == "--fail-below-mm") {
      ok = number(o.fail_below_mm, -1e6, 1e6, "millimetres in [-1e6, 1e6]");
      o.fail_below = true;
    } else {
      return usage_error("unknown option '" + a + "'");
    }
    if (!ok) return usage_error(bad_number.empty() ? a + ": missing or invalid value" : bad_number);
  }
  const bool meshes = !o.mesh_a.empty() || !o.mesh_b.empty();
  if (meshes && (!o.cell_dir.empty() || !o.urdf.empty() || !o.joints.empty())) {
    return usage_error("--mesh-a/--mesh-b cannot be combined with --cell, --urdf or --joints");
  }
  if (!o.cell_dir.empty() && !o.urdf.empty())
    return usage_error("--cell and --urdf exclude each other");
  if (!o.srdf.empty() && o.urdf.empty()) return usage_error("--srdf needs --urdf");
  if (!o.params.empty() && meshes)
    return usage_error("--params is for cell mode, not with --mesh-a/--mesh-b");
  return meshes ? run_meshes(o) : run_cell(o);
}

}  // namespace
}  // namespace vigil::check

VIGIL_CHECK_COMMAND(clearance, "clearance of a cell at joint values, or distance of two meshes",
                    vigil::check::run)
