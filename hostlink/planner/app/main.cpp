// vigil-plan: scan path planning for the arm and rotary table (paper section IV).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "vigil/cell/cell_model.hpp"
#include "vigil/cell/fingerprint.hpp"
#include "vigil/cell/scene_from_cell.hpp"
#include "vigil/core/parse_number.hpp"
#include "vigil/geometry/scene.hpp"
#include "vigil/planner/map_image.hpp"
#include "vigil/planner/planner_config.hpp"
#include "vigil/planner/program_writer.hpp"
#include "vigil/planner/scan_planner.hpp"
#include "vigil/planner/scene_distances.hpp"

namespace fs = std::filesystem;
using namespace vigil;
using namespace vigil::planner;

namespace {

constexpr const char* kUsage = R"(usage: vigil-plan [OPTIONS]

Plans a scan of the part on the rotary table (paper section IV): builds the configuration
maps f(theta_R, t) from the arm's IK and the constraints (joint limits eq. 4, singularity,
collision eq. 5), runs Ray Shooting on every IK branch, compares it with the exact DP optimum,
and writes the program the controller emulator runs. With no options it plans the default
cylindrical scan of the reference cell.

Inputs:
  --cell DIR            cell folder (cell.urdf, cell.srdf, params.yaml); default: reference cell
  --params FILE         parameter file whose planner: section is read (default DIR/params.yaml)
Scan:
  --pattern P           grid | cylindrical | spherical
  --part-radius M       part radius (cylindrical, spherical), m
  --part-height M       part height, m
  --grid-size X Y       grid raster extent, m
  --passes N            rings or rows
  --standoff M          TCP distance from the part surface, m
  --ring-z LOW HIGH     cylindrical ring heights in the part frame, m
  --elevation MIN MAX   spherical ring elevations, deg
  --roll DEG            probe roll about its view axis
  --speed M/S           probe speed relative to the part
  --dt S                time step
Map and planner:
  --rows N              theta rows of the map (one revolution)
  --substeps N          table positions per map row
  --table-speed DEG/S   table max angular speed (capped by the URDF limit)
  --table-accel DEG/S2  table max angular acceleration
  --k-a W --k-omega W --k-f W   cost weights (acceleration, speed, low f)
  --horizon N           ray look-ahead, steps
  --start-stride N      try every N-th row as the start
  --branch auto|0..7    IK branch (default auto: the cheapest)
  --gamma-joint G       gamma_j of eq. 4 for all six joints
  --gamma-collision G   gamma_C of eq. 5
  --combine product|min how pair factors combine into f_C
  --no-dp               skip the DP optimum
  --no-collision        leave the collision constraint out (maps only; not for programs)
Outputs:
  --out DIR             folder for the pictures and the program (default: current folder)
  --program FILE        program file (default OUT/plan.prg)
  --program-accel PCT   ACCEL of the scan moves (default: the table's acceleration at most
                        the planner's --table-accel)
  --json FILE           JSON summary ('-': stdout)
  --quiet               no progress on stderr
  --help
Exit status (docs/cli.md): 0 planned and verified, 1 no collision-free plan (or an output
could not be written), 2 bad option or value, 3 bad input file (cell, params).
)";

struct Args {
  fs::path cell_dir;
  std::optional<fs::path> params;
  fs::path out_dir = ".";
  std::optional<fs::path> program, json;
  bool quiet = false;
  bool no_collision = false;
  std::optional<double> program_accel_pct;
  std::vector<std::pair<std::string, std::vector<std::string>>> overrides;
};

[[noreturn]] void fail(int code, const std::string& msg) {
  std::cerr << "vigil-plan: " << msg << "\n";
  std::exit(code);
}

// Exit codes (docs/cli.md): 0 planned, 1 no collision-free plan or a write failed, 2 bad
// option or value, 3 bad input file.
constexpr int kExitUsage = 2;
constexpr int kExitBadInput = 3;

double number(const std::string& opt, const std::string& v) {
  const auto d = parse_double(v);
  if (!d) fail(kExitUsage, describe_number_error(opt, v, d.error(), "a number"));
  return *d;
}

/// "[lo, hi] unit" of a planner: key's range, for messages.
std::string range_text(const config::Range& r) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "[%g, %g]%s%.*s", r.min, r.max, r.unit.empty() ? "" : " ",
                static_cast<int>(r.unit.size()), r.unit.data());
  return buf;
}

/// A planner value from an option, within the range the planner: section allows for it.
double number(const std::string& opt, const std::string& v, const config::Range& r) {
  const auto d = parse_double(v, r.min, r.max);
  if (!d)
    fail(kExitUsage, describe_number_error(opt, v, d.error(), "a number in " + range_text(r)));
  return *d;
}

int integer(const std::string& opt, const std::string& v, const config::Range& r) {
  const auto n = parse_int<int>(v, static_cast<int>(r.min), static_cast<int>(r.max));
  if (!n)
    fail(kExitUsage, describe_number_error(opt, v, n.error(), "an integer in " + range_text(r)));
  return *n;
}

/// Options that set a planner value: name -> number of arguments.
int arity(const std::string& opt) {
  static const std::vector<std::pair<std::string, int>> kOpts{{"--pattern", 1},
                                                              {"--part-radius", 1},
                                                              {"--part-height", 1},
                                                              {"--grid-size", 2},
                                                              {"--passes", 1},
                                                              {"--standoff", 1},
                                                              {"--ring-z", 2},
                                                              {"--elevation", 2},
                                                              {"--roll", 1},
                                                              {"--speed", 1},
                                                              {"--dt", 1},
                                                              {"--rows", 1},
                                                              {"--substeps", 1},
                                                              {"--table-speed", 1},
                                                              {"--table-accel", 1},
                                                              {"--k-a", 1},
                                                              {"--k-omega", 1},
                                                              {"--k-f", 1},
                                                              {"--horizon", 1},
                                                              {"--start-stride", 1},
                                                              {"--branch", 1},
                                                              {"--gamma-joint", 1},
                                                              {"--gamma-collision", 1},
                                                              {"--combine", 1},
                                                              {"--no-dp", 0}};
  for (const auto& [name, n] : kOpts) {
    if (name == opt) return n;
  }
  return -1;
}

Args parse_args(int argc, char** argv) {
  Args a;
  for (int i = 1; i < argc; ++i) {
    const std::string opt = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) fail(kExitUsage, opt + ": missing value (see vigil-plan --help)");
      return argv[++i];
    };
    if (opt == "--help" || opt == "-h") {
      std::cout << kUsage;
      std::exit(0);
    } else if (opt == "--cell") {
      a.cell_dir = value();
    } else if (opt == "--params") {
      a.params = fs::path(value());
    } else if (opt == "--out") {
      a.out_dir = value();
    } else if (opt == "--program") {
      a.program = fs::path(value());
    } else if (opt == "--json") {
      a.json = fs::path(value());
    } else if (opt == "--quiet") {
      a.quiet = true;
    } else if (opt == "--no-collision") {
      a.no_collision = true;
    } else if (opt == "--program-accel") {
      const std::string v = value();
      a.program_accel_pct = number(opt, v);
      if (!(*a.program_accel_pct > 0.0 && *a.program_accel_pct <= 100.0)) {
        fail(kExitUsage, "--program-accel must be in (0, 100] %");
      }
    } else if (const int n = arity(opt); n >= 0) {
      std::vector<std::string> vals;
      for (int k = 0; k < n; ++k) vals.push_back(value());
      a.overrides.emplace_back(opt, vals);
    } else {
      fail(kExitUsage, "unknown option '" + opt + "' (see vigil-plan --help)");
    }
  }
  return a;
}

/// Options override planner: keys, within the same ranges (planner::ranges).
void apply_overrides(const Args& a, PlannerConfig& cfg) {
  namespace rg = vigil::planner::ranges;
  PlanSettings& s = cfg.settings;
  ScanParams& p = s.scan;
  for (const auto& [opt, v] : a.overrides) {
    auto num = [&](const config::Range& r, std::size_t k = 0) { return number(opt, v[k], r); };
    auto positive = [&](const config::Range& r, std::size_t k = 0) {
      const double d = num(r, k);
      if (!(d > 0.0)) fail(kExitUsage, opt + " must be > 0");
      return d;
    };
    auto whole = [&](const config::Range& r) { return integer(opt, v[0], r); };
    if (opt == "--pattern") {
      if (!parse_pattern(v[0], p.kind))
        fail(kExitUsage, "--pattern: '" + v[0] + "' is not grid, cylindrical or spherical");
    } else if (opt == "--part-radius") {
      p.part_radius_m = num(rg::kPartSizeM);
    } else if (opt == "--part-height") {
      p.part_height_m = num(rg::kPartSizeM);
    } else if (opt == "--grid-size") {
      p.grid_size_x_m = positive(rg::kGridSizeM, 0);
      p.grid_size_y_m = num(rg::kGridSizeM, 1);
    } else if (opt == "--passes") {
      p.passes = whole(rg::kPasses);
    } else if (opt == "--standoff") {
      p.standoff_m = num(rg::kStandoffM);
    } else if (opt == "--ring-z") {
      p.ring_z_low_m = num(rg::kRingZM, 0);
      p.ring_z_high_m = num(rg::kRingZM, 1);
    } else if (opt == "--elevation") {
      p.elevation_min_rad = deg2rad(num(rg::kElevationDeg, 0));
      p.elevation_max_rad = deg2rad(num(rg::kElevationDeg, 1));
      if (p.elevation_min_rad > p.elevation_max_rad) fail(kExitUsage, "--elevation: min above max");
    } else if (opt == "--roll") {
      p.tool_roll_rad = deg2rad(num(rg::kToolRollDeg));
    } else if (opt == "--speed") {
      p.speed_m_s = num(rg::kSpeedMS);
    } else if (opt == "--dt") {
      p.dt_s = num(rg::kDtS);
    } else if (opt == "--rows") {
      s.theta_rows = static_cast<std::size_t>(whole(rg::kThetaRows));
    } else if (opt == "--substeps") {
      s.substeps = whole(rg::kSubsteps);
    } else if (opt == "--table-speed") {
      cfg.table_speed_max_rad_s = deg2rad(positive(rg::kTableSpeedDegS));
    } else if (opt == "--table-accel") {
      cfg.table_accel_max_rad_s2 = deg2rad(positive(rg::kTableAccelDegS2));
    } else if (opt == "--k-a") {
      s.weights.k_a = num(rg::kWeight);
    } else if (opt == "--k-omega") {
      s.weights.k_omega = num(rg::kWeight);
    } else if (opt == "--k-f") {
      s.weights.k_f = num(rg::kWeight);
    } else if (opt == "--horizon") {
      s.ray.horizon = static_cast<std::size_t>(whole(rg::kHorizonSteps));
    } else if (opt == "--start-stride") {
      s.ray.start_stride = static_cast<std::size_t>(whole(rg::kStartStride));
      s.dp.start_stride = s.ray.start_stride;
    } else if (opt == "--branch") {
      if (v[0] == "auto") {
        s.branch = -1;
      } else {
        s.branch = integer(opt, v[0], {0, kArmBranches - 1});
      }
    } else if (opt == "--gamma-joint") {
      cfg.joint_gamma.fill(num(rg::kGamma));
    } else if (opt == "--gamma-collision") {
      cfg.collision_gamma = num(rg::kGamma);
    } else if (opt == "--combine") {
      if (v[0] == "product")
        cfg.pair_combine = PairCombine::Product;
      else if (v[0] == "min")
        cfg.pair_combine = PairCombine::Min;
      else
        fail(kExitUsage, "--combine: '" + v[0] + "' is not product or min");
    } else if (opt == "--no-dp") {
      s.run_dp = false;
    }
  }
}

/// Defaults tuned for the reference cell (docs/planner.md); params.yaml and options override.
PlannerConfig reference_defaults() {
  PlannerConfig cfg;
  ScanParams& p = cfg.settings.scan;
  p.kind = PatternKind::Cylindrical;
  p.part_radius_m = 0.085;  // circumscribed cylinder of the 0.12 m cube
  p.part_height_m = 0.12;
  p.grid_size_x_m = 0.12;
  p.grid_size_y_m = 0.12;
  p.passes = 3;
  p.standoff_m = 0.01;     // the reference TCP is the probe's measuring point (45 mm
                           // ahead of the lens); 10 mm out keeps the lens 20 mm off corners
  p.ring_z_low_m = 0.055;  // probe body >= 30 mm above the table plate
  p.ring_z_high_m = 0.105;
  p.speed_m_s = 0.05;
  p.dt_s = 0.2;
  cfg.settings.theta_rows = 180;
  cfg.settings.substeps = 2;
  cfg.joint_gamma = {0.5, 0.5, 0.5, 0.5, 0.5, 0.2};
  // The watchdog's thresholds (params.yaml watchdog:), so that the planned scan never enters
  // its d_low band: paper's example probe vs table 20/50 mm, pairs close by design 3/10 mm.
  cfg.d_low_m = 0.005;
  cfg.d_high_m = 0.025;
  cfg.pairs = {{"probe", "table_top", 0.020, 0.050},   {"probe", "part", 0.020, 0.050},
               {"probe", "rotary_base", 0.020, 0.050}, {"probe", "cnc", 0.020, 0.050},
               {"probe", "work_table", 0.020, 0.050},  {"probe", "link4", 0.003, 0.010},
               {"link2", "link4", 0.003, 0.010}};
  return cfg;
}

struct Clock {
  std::chrono::steady_clock::time_point t0 = std::chrono::steady_clock::now();
  [[nodiscard]] double ms() const {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  }
};

}  // namespace

int main(int argc, char** argv) {
  const Args args = parse_args(argc, argv);
  const fs::path cell_dir = args.cell_dir.empty() ? cell::reference_cell_dir() : args.cell_dir;
  auto cell = cell::load_cell(cell_dir);
  if (!cell) fail(kExitBadInput, cell.error().message);

  PlannerConfig cfg = reference_defaults();
  const fs::path params_file = args.params ? *args.params : cell_dir / "params.yaml";
  // A cell folder without params.yaml is an error here as in every executable (docs/limits.md):
  // the watchdog thresholds the plan must keep live in it.
  bool params_used = false;
  {
    auto st = load_planner_config(params_file, *cell, cfg);
    if (!st) fail(kExitBadInput, st.error().message);
    params_used = true;
  }
  apply_overrides(args, cfg);
  const auto fingerprint = cell::cell_fingerprint(*cell, params_used ? params_file : fs::path());
  if (!fingerprint) fail(kExitBadInput, fingerprint.error().message);
  if (!args.quiet) {
    std::cerr << "vigil-plan: cell " << cell_dir.string() << " (fingerprint "
              << fingerprint->short_hex() << "), params "
              << (params_used ? params_file.string() : "<built-in defaults>") << "\n";
  }

  auto geo = CellGeometry::from_cell(*cell, cfg.part_link);
  if (!geo) fail(kExitBadInput, geo.error().message);

  auto scene = cell::scene_from_cell(*cell);
  if (!scene) fail(kExitBadInput, "scene: " + scene.error().message);
  scene->set_all_thresholds(cfg.d_low_m, cfg.d_high_m);
  for (const PairThreshold& t : cfg.pairs) {
    auto st = scene->set_link_pair_thresholds(t.link_a, t.link_b, t.d_low_m, t.d_high_m);
    if (!st) fail(kExitBadInput, "pair " + t.link_a + "/" + t.link_b + ": " + st.error().message);
  }
  SceneDistances distances(*scene);
  ConstraintSet constraints =
      make_constraints(cfg, geo->arm(), args.no_collision ? nullptr : &distances);

  PlanSettings& s = cfg.settings;
  const std::size_t ti = static_cast<std::size_t>(geo->table_q_index());
  s.table.continuous = false;
  s.table.theta_min_rad = geo->table_min_rad();
  s.table.theta_max_rad = geo->table_max_rad();
  // Table limits: the planner's own when set, else the controller's, never above the URDF's.
  {
    Scalar omega = cfg.table_speed_max_rad_s;
    Scalar alpha = cfg.table_accel_max_rad_s2;
    if (!(omega > 0.0) && cfg.controller_speed_deg_s.size() > ti) {
      omega = deg2rad(cfg.controller_speed_deg_s[ti]);
    }
    if (!(alpha > 0.0) && cfg.controller_accel_deg_s2.size() > ti) {
      alpha = deg2rad(cfg.controller_accel_deg_s2[ti]);
    }
    if (geo->table_speed_max_rad_s() > 0.0) {
      omega = omega > 0.0 ? std::min(omega, geo->table_speed_max_rad_s())
                          : geo->table_speed_max_rad_s();
    }
    if (!(omega > 0.0) || !(alpha > 0.0)) {
      fail(kExitBadInput,
           "no table speed/acceleration limit: set planner.table_speed_max_deg_s and "
           "table_accel_max_deg_s2, or controller.joint_*_max in " +
               params_file.string());
    }
    s.table.omega_max_rad_s = omega;
    s.table.alpha_max_rad_s2 = alpha;
  }

  std::size_t last_pct = 101;
  const Progress progress = [&](const char* stage, std::size_t done, std::size_t total) {
    if (args.quiet || total == 0) return;
    const std::size_t pct = 100 * done / total;
    if (std::string(stage) == "map") {
      if (pct / 10 != last_pct / 10 || done == total) {
        std::cerr << "[vigil-plan] map " << done << "/" << total << " rows\n";
        last_pct = pct;
      }
    } else {
      std::cerr << "[vigil-plan] " << stage << " branch " << done << "\n";
    }
  };

  if (!args.quiet) {
    std::cerr << "[vigil-plan] cell " << cell->name << ", " << to_string(s.scan.kind) << " scan, "
              << s.theta_rows << " theta rows, " << scene->pair_count() << " collision pairs"
              << (params_used ? ", params " + params_file.string() : "") << "\n";
  }
  std::error_code ec;
  fs::create_directories(args.out_dir, ec);
  if (ec) fail(1, args.out_dir.string() + ": " + ec.message());
  Clock total;
  auto plan = plan_scan(*geo, s, constraints, progress);
  if (!plan) fail(1, std::string(to_string(plan.error().code)) + ": " + plan.error().message);
  if (plan->chosen < 0) {
    auto st = write_png(args.out_dir / "config_map.png", render_map(plan->maps.best, {}));
    if (!st) fail(1, st.error().message);
    for (const BranchPlan& b : plan->branches) {
      std::cerr << "[vigil-plan] branch " << b.branch << " (" << branch_name(b.branch)
                << "): max f " << plan->maps.branch[static_cast<std::size_t>(b.branch)].max_value()
                << ", " << (b.feasible ? "feasible" : b.failure) << "\n";
    }
    fail(1, "no plan: " + plan->failure + " (map written to " +
                (args.out_dir / "config_map.png").string() + ")");
  }
  const BranchPlan& chosen = plan->branches[static_cast<std::size_t>(plan->chosen)];

  // Approach from home (table at 0): the table turns first, then the arm moves in (through a
  // lifted via point when the direct move would pass too close); the retreat is the same
  // planned from home at the end angle, run backwards. The table stays at its end angle.
  const JointArray home = geo->home();
  const Scalar transit_margin_m = 0.005;
  const JointArray& q_first = plan->joints.q.front();
  const JointArray& q_last = plan->joints.q.back();
  auto approach_tr = plan_transit(*geo, distances, home, q_first,
                                  geo->T_world_part(q_first[ti]) * plan->scan.T_part_tool.front(),
                                  chosen.branch, transit_margin_m);
  JointArray home_at_end = home;
  home_at_end[ti] = q_last[ti];
  auto retreat_tr = plan_transit(*geo, distances, home_at_end, q_last,
                                 geo->T_world_part(q_last[ti]) * plan->scan.T_part_tool.back(),
                                 chosen.branch, transit_margin_m);
  std::vector<JointArray> approach;
  std::vector<JointArray> retreat;
  PathClearance approach_clear;
  PathClearance retreat_clear;
  approach_clear.min_distance_m = retreat_clear.min_distance_m = -1.0;
  if (approach_tr) {
    approach = approach_tr->q;  // ends at the scan's first point
    approach_clear = approach_tr->clearance;
  } else {
    std::cerr << "vigil-plan: approach from home: " << approach_tr.error().message << "\n";
  }
  if (retreat_tr) {
    // Reverse: q_last -> vias -> home_at_end (drop q_last itself, end at home).
    std::vector<JointArray> fwd{home_at_end};
    fwd.insert(fwd.end(), retreat_tr->q.begin(), retreat_tr->q.end());
    for (std::size_t k = fwd.size() - 1; k-- > 0;) retreat.push_back(fwd[k]);
    retreat_clear = retreat_tr->clearance;
  } else {
    std::cerr << "vigil-plan: retreat to home: " << retreat_tr.error().message << "\n";
  }

  // Transit moves are split into joint steps of at most 10 deg (the same joint-space line), so
  // that a swept pre-motion check (vigil-check program, the watchdog) proves each one within
  // its bisection budget.
  auto subdivide = [](const JointArray& start, const std::vector<JointArray>& chain) {
    std::vector<JointArray> out;
    JointArray prev = start;
    for (const JointArray& q : chain) {
      Scalar span = 0.0;
      for (std::size_t j = 0; j < kMaxJoints; ++j) span = std::max(span, std::abs(q[j] - prev[j]));
      const int n = std::max(1, static_cast<int>(std::ceil(span / deg2rad(10.0))));
      for (int k = 1; k <= n; ++k) {
        JointArray m{};
        for (std::size_t j = 0; j < kMaxJoints; ++j) m[j] = prev[j] + (q[j] - prev[j]) * k / n;
        out.push_back(m);
      }
      prev = q;
    }
    return out;
  };
  approach = subdivide(home, approach);
  retreat = subdivide(q_last, retreat);

  // Verification: clearance along every joint-interpolated segment of the scan.
  Clock verify_clock;
  const PathClearance scan_clear = check_clearance(distances, plan->joints.q, 8);
  const double verify_ms = verify_clock.ms();
  const bool collision_free = approach_tr.ok() && retreat_tr.ok() &&
                              scan_clear.min_distance_m > 0.0 && !scan_clear.query_failed;

  // Program.
  ProgramOptions po;
  po.dt_s = plan->scan.dt_s;
  po.table_index = geo->table_q_index();
  for (std::size_t j = 0; j < kArmJoints; ++j) po.qd_max_rad_s[j] = geo->arm().qd_max[j];
  po.qd_max_rad_s[ti] = geo->table_speed_max_rad_s();
  // The controller's limits at 100 % (params.yaml controller:), which SPEED/ACCEL scale.
  for (std::size_t j = 0; j < cfg.controller_speed_deg_s.size() && j < kMaxJoints; ++j) {
    if (cfg.controller_speed_deg_s[j] > 0.0)
      po.qd_max_rad_s[j] = deg2rad(cfg.controller_speed_deg_s[j]);
  }
  for (std::size_t j = 0; j < cfg.controller_accel_deg_s2.size() && j < kMaxJoints; ++j) {
    po.qdd_max_rad_s2[j] = deg2rad(cfg.controller_accel_deg_s2[j]);
  }
  // ACCEL: by default the table's acceleration in the program stays within the planner's.
  po.accel_pct = 100.0;
  if (args.program_accel_pct) {
    po.accel_pct = *args.program_accel_pct;
  } else if (po.qdd_max_rad_s2[ti] > 0.0) {
    po.accel_pct = std::clamp(100.0 * s.table.alpha_max_rad_s2 / po.qdd_max_rad_s2[ti], 1.0, 100.0);
  }
  {
    std::ostringstream c;
    c << "vigil-plan: " << to_string(s.scan.kind) << " scan of '" << cfg.part_link << "', "
      << plan->scan.size() << " steps of " << plan->scan.dt_s << " s, IK branch " << chosen.branch
      << " (" << branch_name(chosen.branch) << ")";
    po.comments.push_back(c.str());
    std::ostringstream d;
    d << "path_min_f " << plan->joints.min_f << ", min clearance "
      << 1000.0 * scan_clear.min_distance_m << " mm (" << scan_clear.min_pair << ")";
    po.comments.push_back(d.str());
  }
  const fs::path program_file = args.program ? *args.program : args.out_dir / "plan.prg";
  if (collision_free) {
    std::ofstream out(program_file);
    out << make_program(approach, plan->joints.q, retreat, po);
    if (!out) fail(1, program_file.string() + ": cannot write");
  }

  // Pictures: best map (all branches) and the chosen branch's map, paths drawn over both.
  std::vector<MapOverlay> overlays;
  if (!plan->dp_theta_rad.empty())
    overlays.push_back({plan->dp_theta_rad, {20, 90, 230}, "DP path (reference)"});
  overlays.push_back({plan->theta_rad, {230, 30, 30}, "planned path (ray shooting)"});
  MapImageOptions map_opts;
  map_opts.dt_s = plan->scan.dt_s;
  const fs::path map_png = args.out_dir / "config_map.png";
  const fs::path branch_png = args.out_dir / "config_map_branch.png";
  for (const auto& [file, map] :
       {std::pair{map_png, &plan->maps.best},
        std::pair{branch_png, &plan->maps.branch[static_cast<std::size_t>(chosen.branch)]}}) {
    map_opts.title = file == map_png ? "configuration map f(theta, t), best of all IK branches"
                                     : "configuration map f(theta, t), IK branch " +
                                           std::to_string(chosen.branch) + " (" +
                                           branch_name(chosen.branch) + ")";
    auto st = write_png(file, render_map(*map, overlays, map_opts));
    if (!st) fail(1, st.error().message);
  }

  // Summary.
  const Scalar ray_cost = chosen.ray.cost;
  const Scalar dp_cost = chosen.dp ? chosen.dp->cost : std::nan("");
  nlohmann::json j;
  j["cell"] = cell->name;
  j["pattern"] = to_string(s.scan.kind);
  j["steps"] = plan->scan.size();
  j["dt_s"] = plan->scan.dt_s;
  j["scan_duration_s"] = plan->scan.dt_s * static_cast<double>(plan->scan.size() - 1);
  j["map"] = {{"rows", s.theta_rows},
              {"cols", plan->scan.size()},
              {"cells", s.theta_rows * plan->scan.size()},
              {"ik_calls", plan->maps.ik_calls},
              {"evaluations", plan->maps.evaluations},
              {"full_evaluations", plan->maps.full_evaluations},
              {"forbidden_fraction", plan->maps.best.forbidden_fraction()},
              {"collision_pairs", scene->pair_count()}};
  j["lattice"] = {{"substeps", s.substeps},
                  {"delta_deg", rad2deg(plan->delta_rad)},
                  {"v_max_units", plan->v_max},
                  {"n_max_units", plan->n_max},
                  {"table_speed_max_deg_s", rad2deg(s.table.omega_max_rad_s)},
                  {"table_accel_max_deg_s2", rad2deg(s.table.alpha_max_rad_s2)}};
  j["weights"] = {{"k_a", s.weights.k_a}, {"k_omega", s.weights.k_omega}, {"k_f", s.weights.k_f}};
  j["branch"] = chosen.branch;
  j["branch_name"] = branch_name(chosen.branch);
  j["path_min_f"] = plan->joints.min_f;
  j["path_min_f_step"] = plan->joints.min_f_step;
  j["path_min_map_f"] = chosen.ray_min_map_f;
  j["ray_cost"] = ray_cost;
  if (chosen.dp) {
    j["dp_cost"] = dp_cost;
    j["cost_gap_to_optimum"] = dp_cost > 0.0 ? (ray_cost - dp_cost) / dp_cost : 0.0;
  } else {
    j["dp_cost"] = nullptr;
    j["cost_gap_to_optimum"] = nullptr;
  }
  auto motion_stats = [&](const std::vector<int>& p) {
    const Scalar d = plan->delta_rad;
    const Scalar dt = plan->scan.dt_s;
    Scalar w_max = 0.0, a_max = 0.0, a_sq = 0.0;
    int v_prev = 0;
    for (std::size_t t = 0; t + 1 < p.size(); ++t) {
      const int v = p[t + 1] - p[t];
      w_max = std::max(w_max, std::abs(v) * d / dt);
      const Scalar a = (v - v_prev) * d / (dt * dt);
      a_max = std::max(a_max, std::abs(a));
      a_sq += a * a;
      v_prev = v;
    }
    return nlohmann::json{
        {"theta_start_deg", rad2deg(p.front() * d)},
        {"theta_end_deg", rad2deg(p.back() * d)},
        {"speed_max_deg_s", rad2deg(w_max)},
        {"accel_max_deg_s2", rad2deg(a_max)},
        {"accel_rms_deg_s2", rad2deg(std::sqrt(a_sq / std::max<std::size_t>(1, p.size() - 1)))}};
  };
  j["table_path"] = {{"ray_shooting", motion_stats(chosen.ray.p)}};
  if (chosen.dp) j["table_path"]["dp"] = motion_stats(chosen.dp->p);
  j["timings_ms"] = {{"map_build", plan->map_ms},
                     {"ray_shooting", plan->ray_ms_total},
                     {"dp", plan->dp_ms_total},
                     {"ray_shooting_chosen_branch", chosen.ray_ms},
                     {"dp_chosen_branch", chosen.dp_ms},
                     {"verify", verify_ms},
                     {"total", total.ms()}};
  nlohmann::json branches = nlohmann::json::array();
  for (const BranchPlan& b : plan->branches) {
    nlohmann::json e{
        {"branch", b.branch},
        {"name", branch_name(b.branch)},
        {"feasible", b.feasible},
        {"map_max_f", plan->maps.branch[static_cast<std::size_t>(b.branch)].max_value()},
        {"ray_ms", b.ray_ms},
        {"dp_ms", b.dp_ms}};
    if (b.feasible) {
      e["ray_cost"] = b.ray.cost;
      e["ray_starts_succeeded"] = b.ray.starts_succeeded;
      e["ray_starts_tried"] = b.ray.starts_tried;
    } else {
      e["failure"] = b.failure;
    }
    if (b.dp) e["dp_cost"] = b.dp->cost;
    branches.push_back(e);
  }
  j["branches"] = branches;
  auto clearance_json = [](const PathClearance& c) {
    if (c.samples == 0) return nlohmann::json(nullptr);  // not computed (the transit failed)
    return nlohmann::json{{"min_distance_mm", 1000.0 * c.min_distance_m},
                          {"min_pair", c.min_pair},
                          {"min_step", c.min_step},
                          {"samples", c.samples},
                          {"samples_below_d_low", c.below_d_low},
                          {"query_failed", c.query_failed}};
  };
  j["clearance"] = {{"scan", clearance_json(scan_clear)},
                    {"approach", clearance_json(approach_clear)},
                    {"retreat", clearance_json(retreat_clear)}};
  j["cell_dir"] = cell_dir.string();
  j["cell_fingerprint"] = fingerprint->hex();
  j["collision_free"] = collision_free;
  j["program_accel_pct"] = po.accel_pct;
  j["program_moves"] = approach.size() + plan->joints.q.size() - 1 + retreat.size();
  j["program"] = collision_free ? program_file.string() : "";
  j["pictures"] = {map_png.string(), branch_png.string()};
  if (args.json && *args.json == "-") {
    std::cout << j.dump(2) << "\n";
  } else if (args.json) {
    std::ofstream out(*args.json);
    out << j.dump(2) << "\n";
    if (!out) fail(1, args.json->string() + ": cannot write");
  }

  std::printf("%s scan: %zu steps x %zu rows, branch %d (%s)\n", to_string(s.scan.kind),
              plan->scan.size(), s.theta_rows, chosen.branch, branch_name(chosen.branch).c_str());
  std::printf("map %.0f ms, ray shooting %.1f ms, DP %.1f ms\n", plan->map_ms, plan->ray_ms_total,
              plan->dp_ms_total);
  std::printf("cost: ray %.4f, DP %.4f, gap %.2f %%\n", ray_cost, dp_cost,
              chosen.dp ? 100.0 * (ray_cost - dp_cost) / dp_cost : std::nan(""));
  // A transit that was not planned has no clearance to show: say so, not a placeholder number.
  auto transit_text = [](bool ok, const PathClearance& c) {
    char b[96];
    if (!ok || c.samples == 0) return std::string("not computed");
    std::snprintf(b, sizeof b, "%.1f mm", 1000.0 * c.min_distance_m);
    return std::string(b);
  };
  std::printf("path_min_f %.3f, min clearance %.1f mm (%s), approach %s, retreat %s\n",
              plan->joints.min_f, 1000.0 * scan_clear.min_distance_m, scan_clear.min_pair.c_str(),
              transit_text(approach_tr.ok(), approach_clear).c_str(),
              transit_text(retreat_tr.ok(), retreat_clear).c_str());
  if (!collision_free) {
    // Name what failed: the transit from / to home, or the scan path itself.
    std::string why;
    if (!approach_tr.ok()) why = "no approach from home (" + approach_tr.error().message + ")";
    if (!retreat_tr.ok())
      why += (why.empty() ? "" : "; ") + std::string("no retreat to home (") +
             retreat_tr.error().message + ")";
    if (scan_clear.query_failed || !(scan_clear.min_distance_m > 0.0)) {
      char b[200];
      std::snprintf(b, sizeof b, "the scan path touches an obstacle (%.1f mm, %s)",
                    1000.0 * scan_clear.min_distance_m, scan_clear.min_pair.c_str());
      why += (why.empty() ? "" : "; ") + std::string(b);
    }
    std::cerr << "vigil-plan: " << why << "; no program written\n";
    return 1;  // docs/cli.md: 1 = no collision-free plan
  }
  std::printf("program %s, pictures %s %s\n", program_file.c_str(), map_png.c_str(),
              branch_png.c_str());
  return 0;
}
