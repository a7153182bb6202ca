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
#include "vigil/planner/plan_run.hpp"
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
      vals.reserve(static_cast<std::size_t>(n));
      for (int k = 0; k < n; ++k) vals.push_back(value());
      a.overrides.emplace_back(opt, vals);
    } else {
      fail(kExitUsage, "unknown option '" + opt + "' (see vigil-plan --help)");
    }
  }
  return a;
}

/// One option that sets a planner value, with its values; a bad value ends vigil-plan (exit 2).
struct Override {
  const std::string& opt;
  const std::vector<std::string>& v;
  [[nodiscard]] double num(const config::Range& r, std::size_t k = 0) const {
    return number(opt, v[k], r);
  }
  [[nodiscard]] double positive(const config::Range& r, std::size_t k = 0) const {
    const double d = num(r, k);
    if (!(d > 0.0)) fail(kExitUsage, opt + " must be > 0");
    return d;
  }
  [[nodiscard]] int whole(const config::Range& r) const { return integer(opt, v[0], r); }
};

namespace rg = vigil::planner::ranges;

/// The scan's options (--pattern .. --dt); false when o is not one of them.
bool apply_scan_option(const Override& o, ScanParams& p) {
  const std::string& opt = o.opt;
  if (opt == "--pattern") {
    if (!parse_pattern(o.v[0], p.kind))
      fail(kExitUsage, "--pattern: '" + o.v[0] + "' is not grid, cylindrical or spherical");
  } else if (opt == "--part-radius") {
    p.part_radius_m = o.num(rg::kPartSizeM);
  } else if (opt == "--part-height") {
    p.part_height_m = o.num(rg::kPartSizeM);
  } else if (opt == "--grid-size") {
    p.grid_size_x_m = o.positive(rg::kGridSizeM, 0);
    p.grid_size_y_m = o.num(rg::kGridSizeM, 1);
  } else if (opt == "--passes") {
    p.passes = o.whole(rg::kPasses);
  } else if (opt == "--standoff") {
    p.standoff_m = o.num(rg::kStandoffM);
  } else if (opt == "--ring-z") {
    p.ring_z_low_m = o.num(rg::kRingZM, 0);
    p.ring_z_high_m = o.num(rg::kRingZM, 1);
  } else if (opt == "--elevation") {
    p.elevation_min_rad = deg2rad(o.num(rg::kElevationDeg, 0));
    p.elevation_max_rad = deg2rad(o.num(rg::kElevationDeg, 1));
    if (p.elevation_min_rad > p.elevation_max_rad) fail(kExitUsage, "--elevation: min above max");
  } else if (opt == "--roll") {
    p.tool_roll_rad = deg2rad(o.num(rg::kToolRollDeg));
  } else if (opt == "--speed") {
    p.speed_m_s = o.num(rg::kSpeedMS);
  } else if (opt == "--dt") {
    p.dt_s = o.num(rg::kDtS);
  } else {
    return false;
  }
  return true;
}

/// The map's and the planner's options (--rows .. --branch, --no-dp); false when o is not one.
bool apply_map_option(const Override& o, PlannerConfig& cfg) {
  const std::string& opt = o.opt;
  PlanSettings& s = cfg.settings;
  if (opt == "--rows") {
    s.theta_rows = static_cast<std::size_t>(o.whole(rg::kThetaRows));
  } else if (opt == "--substeps") {
    s.substeps = o.whole(rg::kSubsteps);
  } else if (opt == "--table-speed") {
    cfg.table_speed_max_rad_s = deg2rad(o.positive(rg::kTableSpeedDegS));
  } else if (opt == "--table-accel") {
    cfg.table_accel_max_rad_s2 = deg2rad(o.positive(rg::kTableAccelDegS2));
  } else if (opt == "--k-a") {
    s.weights.k_a = o.num(rg::kWeight);
  } else if (opt == "--k-omega") {
    s.weights.k_omega = o.num(rg::kWeight);
  } else if (opt == "--k-f") {
    s.weights.k_f = o.num(rg::kWeight);
  } else if (opt == "--horizon") {
    s.ray.horizon = static_cast<std::size_t>(o.whole(rg::kHorizonSteps));
  } else if (opt == "--start-stride") {
    s.ray.start_stride = static_cast<std::size_t>(o.whole(rg::kStartStride));
    s.dp.start_stride = s.ray.start_stride;
  } else if (opt == "--branch") {
    s.branch = o.v[0] == "auto" ? -1 : integer(opt, o.v[0], {0, kArmBranches - 1});
  } else if (opt == "--no-dp") {
    s.run_dp = false;
  } else {
    return false;
  }
  return true;
}

/// The constraints' options (--gamma-joint, --gamma-collision, --combine); false when o is not
/// one of them.
bool apply_constraint_option(const Override& o, PlannerConfig& cfg) {
  const std::string& opt = o.opt;
  if (opt == "--gamma-joint") {
    cfg.joint_gamma.fill(o.num(rg::kGamma));
  } else if (opt == "--gamma-collision") {
    cfg.collision_gamma = o.num(rg::kGamma);
  } else if (opt == "--combine") {
    if (o.v[0] == "product")
      cfg.pair_combine = PairCombine::Product;
    else if (o.v[0] == "min")
      cfg.pair_combine = PairCombine::Min;
    else
      fail(kExitUsage, "--combine: '" + o.v[0] + "' is not product or min");
  } else {
    return false;
  }
  return true;
}

/// Options override planner: keys, within the same ranges (planner::ranges), in their order.
void apply_overrides(const Args& a, PlannerConfig& cfg) {
  for (const auto& ov : a.overrides) {
    const Override o{ov.first, ov.second};
    if (apply_scan_option(o, cfg.settings.scan)) continue;
    if (apply_map_option(o, cfg)) continue;
    (void)apply_constraint_option(o, cfg);  // arity() admits no other option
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

/// The cell, its parameter file and the planner configuration with the options applied.
struct Inputs {
  fs::path cell_dir;
  cell::CellModel cell;
  fs::path params_file;
  PlannerConfig cfg;
  std::string fingerprint_hex;
};

Inputs load_inputs(const Args& args) {
  Inputs in;
  in.cell_dir = args.cell_dir.empty() ? cell::reference_cell_dir() : args.cell_dir;
  auto cell = cell::load_cell(in.cell_dir);
  if (!cell) fail(kExitBadInput, cell.error().message);
  in.cell = std::move(cell).value();
  in.cfg = reference_defaults();
  in.params_file = args.params ? *args.params : in.cell_dir / "params.yaml";
  // A cell folder without params.yaml is an error here as in every executable (docs/limits.md):
  // the watchdog thresholds the plan must keep live in it.
  auto st = load_planner_config(in.params_file, in.cell, in.cfg);
  if (!st) fail(kExitBadInput, st.error().message);
  apply_overrides(args, in.cfg);
  const auto fingerprint = cell::cell_fingerprint(in.cell, in.params_file);
  if (!fingerprint) fail(kExitBadInput, fingerprint.error().message);
  in.fingerprint_hex = fingerprint->hex();
  if (!args.quiet) {
    std::cerr << "vigil-plan: cell " << in.cell_dir.string() << " (fingerprint "
              << fingerprint->short_hex() << "), params " << in.params_file.string() << "\n";
  }
  return in;
}

/// Map progress every 10 %, every finished branch of the other stages; nothing when quiet.
Progress progress_printer(bool quiet) {
  return [quiet, last_pct = std::size_t{101}](const char* stage, std::size_t done,
                                              std::size_t total) mutable {
    if (quiet || total == 0) return;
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
}

/// No branch gave a plan: the best map is written for diagnosis, each branch's verdict
/// printed, exit 1.
[[noreturn]] void fail_no_plan(const ScanPlan& plan, const fs::path& out_dir) {
  auto st = write_png(out_dir / "config_map.png", render_map(plan.maps.best, {}));
  if (!st) fail(1, st.error().message);
  for (const BranchPlan& b : plan.branches) {
    std::cerr << "[vigil-plan] branch " << b.branch << " (" << branch_name(b.branch) << "): max f "
              << plan.maps.branch[static_cast<std::size_t>(b.branch)].max_value() << ", "
              << (b.feasible ? "feasible" : b.failure) << "\n";
  }
  fail(1, "no plan: " + plan.failure + " (map written to " + (out_dir / "config_map.png").string() +
              ")");
}

void write_json(const Args& args, const nlohmann::json& j) {
  if (args.json && *args.json == "-") {
    std::cout << j.dump(2) << "\n";
  } else if (args.json) {
    std::ofstream out(*args.json);
    out << j.dump(2) << "\n";
    if (!out) fail(1, args.json->string() + ": cannot write");
  }
}

/// A transit that was not planned has no clearance to show: say so, not a placeholder number.
std::string transit_text(bool ok, const PathClearance& c) {
  char b[96];
  if (!ok || c.samples == 0) return std::string("not computed");
  std::snprintf(b, sizeof b, "%.1f mm", 1000.0 * c.min_distance_m);
  return std::string(b);
}

/// The result lines on stdout.
void print_result(const PlanSettings& s, const ScanPlan& plan, const PathClearance& scan_clear,
                  const Transits& tr) {
  const BranchPlan& chosen = plan.branches[static_cast<std::size_t>(plan.chosen)];
  const Scalar ray_cost = chosen.ray.cost;
  const Scalar dp_cost = chosen.dp ? chosen.dp->cost : std::nan("");
  std::printf("%s scan: %zu steps x %zu rows, branch %d (%s)\n", to_string(s.scan.kind),
              plan.scan.size(), s.theta_rows, chosen.branch, branch_name(chosen.branch).c_str());
  std::printf("map %.0f ms, ray shooting %.1f ms, DP %.1f ms\n", plan.map_ms, plan.ray_ms_total,
              plan.dp_ms_total);
  std::printf("cost: ray %.4f, DP %.4f, gap %.2f %%\n", ray_cost, dp_cost,
              chosen.dp ? 100.0 * (ray_cost - dp_cost) / dp_cost : std::nan(""));
  std::printf("path_min_f %.3f, min clearance %.1f mm (%s), approach %s, retreat %s\n",
              plan.joints.min_f, 1000.0 * scan_clear.min_distance_m, scan_clear.min_pair.c_str(),
              transit_text(!tr.approach_error, tr.approach_clearance).c_str(),
              transit_text(!tr.retreat_error, tr.retreat_clearance).c_str());
}

/// What a planned scan leads to: verified, written (program, pictures, JSON) and reported.
struct Planned {
  const Args* args = nullptr;
  const Inputs* in = nullptr;
  const CellGeometry* geo = nullptr;
  const ScanPlan* plan = nullptr;
  std::size_t collision_pairs = 0;
  const Clock* total = nullptr;
};

int finish(const Planned& p, DistanceProvider& distances) {
  const Args& args = *p.args;
  const ScanPlan& plan = *p.plan;
  const Transits tr = plan_transits(*p.geo, distances, plan);
  if (tr.approach_error)
    std::cerr << "vigil-plan: approach from home: " << *tr.approach_error << "\n";
  if (tr.retreat_error) std::cerr << "vigil-plan: retreat to home: " << *tr.retreat_error << "\n";
  // Verification: clearance along every joint-interpolated segment of the scan.
  Clock verify_clock;
  const PathClearance scan_clear = check_clearance(distances, plan.joints.q, 8);
  const double verify_ms = verify_clock.ms();
  const bool ok = collision_free(tr, scan_clear);
  const ProgramOptions po =
      plan_program_options({&p.in->cfg, p.geo, &plan, &scan_clear, args.program_accel_pct});
  const fs::path program_file = args.program ? *args.program : args.out_dir / "plan.prg";
  if (ok) {
    std::ofstream out(program_file);
    out << make_program(tr.approach, plan.joints.q, tr.retreat, po);
    if (!out) fail(1, program_file.string() + ": cannot write");
  }
  const fs::path map_png = args.out_dir / "config_map.png";
  const fs::path branch_png = args.out_dir / "config_map_branch.png";
  auto pictures = write_plan_pictures(plan, map_png, branch_png);
  if (!pictures) fail(1, pictures.error().message);
  SummaryRequest sr{&p.in->cell,
                    p.in->cell_dir.string(),
                    p.in->fingerprint_hex,
                    &p.in->cfg.settings,
                    &plan,
                    p.collision_pairs,
                    &scan_clear,
                    &tr,
                    verify_ms,
                    p.total->ms(),
                    po.accel_pct,
                    ok ? program_file.string() : "",
                    {map_png.string(), branch_png.string()}};
  write_json(args, plan_summary(sr));
  print_result(p.in->cfg.settings, plan, scan_clear, tr);
  if (!ok) {
    std::cerr << "vigil-plan: " << collision_failure(tr, scan_clear) << "; no program written\n";
    return 1;  // docs/cli.md: 1 = no collision-free plan
  }
  std::printf("program %s, pictures %s %s\n", program_file.c_str(), map_png.c_str(),
              branch_png.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const Args args = parse_args(argc, argv);
  Inputs in = load_inputs(args);
  auto geo = CellGeometry::from_cell(in.cell, in.cfg.part_link);
  if (!geo) fail(kExitBadInput, geo.error().message);
  auto scene = make_plan_scene(in.cell, in.cfg);
  if (!scene) fail(kExitBadInput, scene.error().message);
  SceneDistances distances(*scene);
  ConstraintSet constraints =
      make_constraints(in.cfg, geo->arm(), args.no_collision ? nullptr : &distances);
  auto table = plan_table_limits(in.cfg, *geo, in.params_file.string());
  if (!table) fail(kExitBadInput, table.error().message);
  PlanSettings& s = in.cfg.settings;
  s.table = *table;
  if (!args.quiet) {
    std::cerr << "[vigil-plan] cell " << in.cell.name << ", " << to_string(s.scan.kind) << " scan, "
              << s.theta_rows << " theta rows, " << scene->pair_count()
              << " collision pairs, params " << in.params_file.string() << "\n";
  }
  std::error_code ec;
  fs::create_directories(args.out_dir, ec);
  if (ec) fail(1, args.out_dir.string() + ": " + ec.message());
  Clock total;
  auto plan = plan_scan(*geo, s, constraints, progress_printer(args.quiet));
  if (!plan) fail(1, std::string(to_string(plan.error().code)) + ": " + plan.error().message);
  if (plan->chosen < 0) fail_no_plan(*plan, args.out_dir);
  return finish({&args, &in, &*geo, &*plan, scene->pair_count(), &total}, distances);
}
