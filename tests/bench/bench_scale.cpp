// Cost against cell size (docs/geometry.md, "Scale"): generated cells of about 25, 100 and 400
// bodies (tests/common/geometry/scale_cell.hpp), side by side with FCL, and the watchdog's
// per-sample work on them in virtual time (no DDS), with longer horizons and more robots.
//
// scale_clearance_{ours,fcl}/<bodies>: whole-scene clearance at random configurations.
// scale_watchdog/<bodies>/<horizon x>/<robots>: PredictiveMonitor::on_state for every state
//   sample of a firmware program run (the real predictor, swept check and decision); with
//   several robots one monitor per robot in this process, each guarding its own pairs, and one
//   iteration is one sample of every robot.
// Counters: bodies, pairs (total and left after the sphere test), exact pair queries;
// per-sample queries, horizon and budget-exhausted samples. vigil-bench-merge fits the growth
// exponents (bench-results.json "scale").
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdlib>
#include <map>
#include <memory>
#include <string>
#include <tuple>
#include <vector>

#include "bench_support.hpp"
#include "closed_loop.hpp"
#include "scale_cell.hpp"
#include "vigil/cell/cell_model.hpp"
#include "vigil/watchdog/predictive_monitor.hpp"
#include "vigil/watchdog/scene_oracle.hpp"
#include "vigil/watchdog/watchdog_params.hpp"

namespace {

using namespace vigil;
using bench::Clock;
using bench::thread_cpu_us;
using bench::Timings;

const bool kQuick = std::getenv("VIGIL_BENCH_QUICK") != nullptr;

struct Reference {
  cell::CellModel cell;
  watchdog::WatchdogParams params;
  std::vector<wire::RobotState> states;  ///< the firmware program's state samples
  Scalar mean_warn_s = 0.0;              ///< the default horizon (warn_s) over those samples
  std::string error;
};

firmware::MoveSpec cart(firmware::MoveType type, Scalar x, Scalar y, Scalar z, Scalar speed_pct,
                        std::uint32_t id) {
  firmware::MoveSpec m;
  m.type = type;
  m.cartesian_target = true;
  m.p_target_m = {x, y, z};
  m.quat_target_wxyz = {0.0, 0.0, 1.0, 0.0};  // tool pointing down, as at home
  m.speed_pct = speed_pct;
  m.id = id;
  return m;
}

/// A pick-and-scan round: over the rotary table, above the work table, in front of the CNC;
/// lines at 30 %, joint moves at 50 %, so that a move lasts longer than the default horizon.
std::vector<firmware::MoveSpec> scale_program() {
  using firmware::MoveType;
  return {cart(MoveType::Joint, 0.35, 0.0, 0.50, 50, 1),
          cart(MoveType::Linear, 0.45, 0.15, 0.45, 30, 2),
          cart(MoveType::Linear, 0.45, -0.15, 0.45, 30, 3),
          cart(MoveType::Joint, 0.15, -0.50, 0.40, 50, 4),
          cart(MoveType::Linear, 0.30, -0.45, 0.35, 30, 5),
          cart(MoveType::Joint, 0.35, 0.0, 0.50, 50, 6),
          cart(MoveType::Joint, 0.15, 0.45, 0.45, 50, 7),
          cart(MoveType::Linear, 0.25, 0.45, 0.45, 30, 8),
          cart(MoveType::Joint, 0.35, 0.0, 0.50, 50, 9)};
}

link::LinkStats link_stats() {
  link::LinkStats s;
  s.rtt_last_ns = 1'000'000;  // loopback-like round trip
  s.rtt_p99_ns = 2'000'000;
  s.rtt_count = 100;
  s.state_interval_ns = 32'000'000;
  s.state_age_ns = 500'000;
  return s;
}

std::string load_reference(Reference& r) {
  auto c = cell::load_cell(cell::reference_cell_dir());
  if (!c) return c.error().message;
  r.cell = std::move(*c);
  auto p = watchdog::load_watchdog_params(cell::reference_cell_dir() / "params.yaml", r.cell);
  if (!p) return p.error().message;
  r.params = *p;
  // The program's states in virtual time (ideal servo), every second cycle as on the link.
  const auto cfg = watchdog::testing::controller_config(r.cell, r.params.controller, false);
  firmware::Controller ctl(cfg);
  const auto prog = scale_program();
  if (!ctl.load_program(prog.data(), prog.size())) return "scale program rejected";
  firmware::StepInput in;
  firmware::StepOutput out;
  JointArray q = cfg.initial_q_rad;
  std::uint32_t seq = 0;
  for (int k = 0; k < 8000; ++k) {
    in = firmware::StepInput{};
    in.time_ns = std::int64_t{k} * 16'000'000;
    in.plant.q_rad = q;
    ctl.step(in, out);
    q = out.q_cmd_rad;
    if (k % 2 == 0) r.states.push_back(watchdog::testing::to_wire(out, ++seq));
    if (out.program_state == firmware::ProgramState::Completed) break;
  }
  if (out.program_state != firmware::ProgramState::Completed ||
      out.instructions_done != prog.size()) {
    return "scale program did not complete (" + std::to_string(out.instructions_done) + " of " +
           std::to_string(prog.size()) + " instructions, stop " +
           firmware::to_string(out.stop_reason) + ")";
  }
  return {};
}

Reference& reference() {
  static Reference r;
  static bool done = false;
  if (!done) r.error = load_reference(r);
  done = true;
  return r;
}

/// Sample i of the program played on a loop: sequence and controller time keep increasing.
wire::RobotState sample(const Reference& ref, std::size_t i) {
  const std::size_t n = ref.states.size();
  wire::RobotState st = ref.states[i % n];
  st.seq = static_cast<std::uint32_t>(i + 1);
  st.controller_time_ns +=
      static_cast<std::int64_t>(i / n) * static_cast<std::int64_t>(n) * 32'000'000;
  return st;
}

/// The cell with the watchdog's thresholds applied (as make_predictive does).
struct Cell {
  geometry::scale::ScaleCell cell;
  std::vector<JointArray> random_q;
  std::string error;
};

/// robot 0: every pair; k: the pairs robot k's watchdog guards (scale_cell.hpp).
Cell& scale_cell(std::size_t bodies, int robots, int robot = 0) {
  static std::map<std::tuple<std::size_t, int, int>, std::unique_ptr<Cell>> cache;
  auto& slot = cache[{bodies, robots, robot}];
  if (slot) return *slot;
  slot = std::make_unique<Cell>();
  Reference& ref = reference();
  if (!ref.error.empty()) {
    slot->error = ref.error;
    return *slot;
  }
  auto c = geometry::scale::make_scale_cell(ref.cell, {bodies, robots, 1}, robot);
  if (!c) {
    slot->error = c.error();
    return *slot;
  }
  slot->cell = std::move(*c);
  geometry::Scene& s = slot->cell.scene;
  s.set_all_thresholds(ref.params.default_d_low_m, ref.params.default_d_high_m);
  // A robot's own scene lacks the other robots' pairs: a params entry without a pair here
  // (UnknownPair) belongs to another robot's watchdog.
  for (const auto& t : ref.params.pairs)
    (void)s.set_link_pair_thresholds(t.link_a, t.link_b, t.d_low_m, t.d_high_m);
  slot->random_q = geometry::scale::random_configurations(s.tree(), kQuick ? 128 : 1024, 7);
  return *slot;
}

void scale_clearance_ours(benchmark::State& state) {
  Cell& c = scale_cell(static_cast<std::size_t>(state.range(0)), 1);
  if (!c.error.empty()) return state.SkipWithError(c.error.c_str());
  bench::bench_scene_ours(state, c.cell.scene, c.random_q);
}

void scale_clearance_fcl(benchmark::State& state) {
  Cell& c = scale_cell(static_cast<std::size_t>(state.range(0)), 1);
  if (!c.error.empty()) return state.SkipWithError(c.error.c_str());
  bench::bench_scene_fcl(state, c.cell.scene, c.random_q, fcl::GST_LIBCCD);
}

/// One robot's watchdog: its scene, the oracle over it and the monitor.
struct Guard {
  std::unique_ptr<geometry::Scene> scene;
  std::unique_ptr<watchdog::SceneOracle> oracle;
  std::unique_ptr<watchdog::PredictiveMonitor> monitor;
};

/// Mean warn horizon of the default parameters over the program (the horizon does not depend
/// on the geometry: measured once, on the smallest cell).
Scalar default_mean_warn_s(Reference& ref, Cell& c) {
  if (ref.mean_warn_s > 0.0) return ref.mean_warn_s;
  watchdog::SceneOracle oracle(c.cell.scene);
  auto m = std::make_unique<watchdog::PredictiveMonitor>(c.cell.cell, ref.params, oracle);
  Scalar sum = 0.0;
  for (std::size_t i = 0; i < ref.states.size(); ++i) {
    const wire::RobotState st = sample(ref, i);
    (void)m->on_state(st, link_stats(), st.controller_time_ns + 1'000'000);
    sum += m->last().horizon.warn_s;
  }
  ref.mean_warn_s = sum / static_cast<Scalar>(std::max<std::size_t>(ref.states.size(), 1));
  return ref.mean_warn_s;
}

void scale_watchdog(benchmark::State& state) {
  const auto bodies = static_cast<std::size_t>(state.range(0));
  const auto factor = static_cast<Scalar>(state.range(1));
  const int robots = static_cast<int>(state.range(2));
  Reference& ref = reference();
  Cell& smallest = scale_cell(25, 1);
  if (!smallest.error.empty()) return state.SkipWithError(smallest.error.c_str());
  // Horizon x factor: the look-ahead grows by (factor - 1) default horizons, so that the mean
  // warn horizon is factor times the default one (reported as horizon_s).
  watchdog::WatchdogParams params = ref.params;
  const Scalar w0 = default_mean_warn_s(ref, smallest);
  params.horizon.warn_lookahead_s += (factor - 1.0) * w0;
  // One robot: the whole cell. Several: one watchdog per robot, each over its own pairs.
  std::vector<Guard> guards;
  std::size_t pairs = 0, bodies_total = 0;
  for (int r = robots == 1 ? 0 : 1; r <= (robots == 1 ? 0 : robots); ++r) {
    Cell& c = scale_cell(bodies, robots, r);
    if (!c.error.empty()) return state.SkipWithError(c.error.c_str());
    Guard g;
    g.scene = std::make_unique<geometry::Scene>(c.cell.scene);
    pairs += g.scene->pair_count();
    bodies_total = g.scene->body_count();
    g.oracle = std::make_unique<watchdog::SceneOracle>(*g.scene);
    g.monitor = std::make_unique<watchdog::PredictiveMonitor>(c.cell.cell, params, *g.oracle);
    guards.push_back(std::move(g));
  }
  Timings t(1 << 16);
  std::size_t i = 0;
  double queries = 0, horizon = 0, points = 0, exhausted = 0;
  const link::LinkStats stats = link_stats();
  for (auto _ : state) {
    const wire::RobotState st = sample(ref, i++);
    const std::int64_t now = st.controller_time_ns + 1'000'000;  // virtual PC clock
    const double c0 = thread_cpu_us();
    const auto t0 = Clock::now();
    for (auto& g : guards) benchmark::DoNotOptimize(g.monitor->on_state(st, stats, now));
    t.add(Clock::now() - t0);
    t.add_cpu(thread_cpu_us() - c0);
    for (auto& g : guards) {
      queries += static_cast<double>(g.monitor->last().queries);
      points += static_cast<double>(g.monitor->last().path_points);
      exhausted += g.monitor->last_sweep().budget_exhausted ? 1.0 : 0.0;
    }
    horizon += guards.front().monitor->last().horizon.warn_s;
  }
  const auto n = static_cast<double>(state.iterations());
  state.counters["bodies"] = static_cast<double>(bodies_total);
  state.counters["pairs"] = static_cast<double>(pairs);
  state.counters["robots"] = robots;
  state.counters["horizon_factor"] = factor;
  state.counters["horizon_s"] = horizon / n;
  state.counters["queries_per_sample"] = queries / (n * robots);
  state.counters["path_points"] = points / (n * robots);
  state.counters["budget_exhausted_pct"] = 100.0 * exhausted / (n * robots);
  t.report(state);
}

const int kClearanceIterations = kQuick ? 256 : 2048;
const int kSampleIterations = kQuick ? 64 : 400;
BENCHMARK(scale_clearance_ours)
    ->Arg(25)
    ->Arg(100)
    ->Arg(400)
    ->Iterations(kClearanceIterations)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(scale_clearance_fcl)
    ->Arg(25)
    ->Arg(100)
    ->Arg(400)
    ->Iterations(kClearanceIterations)
    ->Unit(benchmark::kMicrosecond);
// {bodies, horizon factor, robots}
BENCHMARK(scale_watchdog)
    ->ArgNames({"bodies", "horizon", "robots"})
    ->Args({25, 1, 1})
    ->Args({100, 1, 1})
    ->Args({400, 1, 1})
    ->Args({25, 2, 1})
    ->Args({100, 2, 1})
    ->Args({400, 2, 1})
    ->Args({25, 4, 1})
    ->Args({100, 4, 1})
    ->Args({400, 4, 1})
    ->Args({25, 1, 2})
    ->Args({100, 1, 2})
    ->Args({400, 1, 2})
    ->Args({25, 1, 4})
    ->Args({100, 1, 4})
    ->Args({400, 1, 4})
    ->Iterations(kSampleIterations)
    ->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
