// Closed loop firmware <-> PredictiveMonitor in virtual time (no DDS): a program or a jog that
// drives into the table makes contact without the watchdog and none with it; a collision-free
// program is never slowed or stopped; the AUTO prediction equals the firmware's future.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "closed_loop.hpp"
#include "test_oracles.hpp"
#include "vigil/cell/scene_from_cell.hpp"
#include "vigil/params/controller_params.hpp"

namespace vigil::watchdog {
namespace {

using testing::ClosedLoop;
using testing::LoopResult;

struct World {
  cell::CellModel cell;
  WatchdogParams params;
  std::unique_ptr<geometry::Scene> scene, truth;
  std::unique_ptr<SceneOracle> oracle;

  World() {
    auto c = cell::load_cell(cell::reference_cell_dir());
    if (!c) ADD_FAILURE() << c.error().message;
    cell = std::move(c.value());
    auto p = load_watchdog_params_text(testing::kLoopParams, "<loop params>", cell);
    if (!p) ADD_FAILURE() << p.error().message;
    params = p.value();
    scene = std::make_unique<geometry::Scene>(std::move(cell::scene_from_cell(cell).value()));
    truth = std::make_unique<geometry::Scene>(std::move(cell::scene_from_cell(cell).value()));
    scene->set_all_thresholds(params.default_d_low_m, params.default_d_high_m);
    for (const auto& t : params.pairs)
      EXPECT_TRUE(scene->set_link_pair_thresholds(t.link_a, t.link_b, t.d_low_m, t.d_high_m).ok());
    oracle = std::make_unique<SceneOracle>(*scene);
  }
  std::unique_ptr<PredictiveMonitor> monitor() {
    return std::make_unique<PredictiveMonitor>(cell, params, *oracle);
  }
  firmware::ControllerConfig config(bool noise = false) const {
    return testing::controller_config(cell, params.controller, noise);
  }
};

World& world() {
  static World w;
  return w;
}

firmware::MoveSpec cart(firmware::MoveType type, Scalar x, Scalar y, Scalar z, Scalar speed_pct,
                        std::uint32_t id) {
  firmware::MoveSpec m;
  m.type = type;
  m.cartesian_target = true;
  m.p_target_m = {x, y, z};
  m.quat_target_wxyz = {0.0, 0.0, 1.0, 0.0};  // tool pointing down (pi about y), as at home
  m.speed_pct = speed_pct;
  m.id = id;
  return m;
}

firmware::PendantInput auto_mode(std::size_t) { return firmware::PendantInput{}; }

// Wall-clock cost per state sample (printed, never asserted: tests assert behaviour).
void print_query_time(const PredictiveMonitor& m, const char* what) {
  const LatencyHistogram& h = m.query_time();
  std::printf("query_us %s: p50 %.0f p99 %.0f max %.0f (n %llu, last sample %zu queries)\n", what,
              static_cast<double>(h.percentile_ns(0.5)) / 1e3,
              static_cast<double>(h.percentile_ns(0.99)) / 1e3,
              static_cast<double>(h.max_ns()) / 1e3, static_cast<unsigned long long>(h.count()),
              m.last().queries);
}

LoopResult run_program(const std::vector<firmware::MoveSpec>& prog, bool watch,
                       std::int64_t delay_ns, std::size_t cycles = 2500) {
  World& w = world();
  auto mon = w.monitor();
  ClosedLoop loop(w.cell, *w.truth, watch ? mon.get() : nullptr, w.config(), delay_ns);
  EXPECT_TRUE(loop.controller().load_program(prog.data(), prog.size()));
  LoopResult r = loop.run(cycles, auto_mode);
  if (watch) print_query_time(*mon, "auto");
  return r;
}

std::vector<firmware::MoveSpec> into_table(Scalar speed_pct) {
  // Above the part, then a straight line down through part and table (wrong part height).
  return {cart(firmware::MoveType::Joint, 0.42, 0.0, 0.45, 50, 1),
          cart(firmware::MoveType::Linear, 0.42, 0.0, 0.05, speed_pct, 2)};
}

std::vector<firmware::MoveSpec> collision_free() {
  return {cart(firmware::MoveType::Joint, 0.35, 0.0, 0.50, 100, 1),
          cart(firmware::MoveType::Linear, 0.35, 0.15, 0.50, 100, 2),
          cart(firmware::MoveType::Linear, 0.45, 0.15, 0.45, 100, 3),
          cart(firmware::MoveType::Linear, 0.45, -0.15, 0.45, 100, 4),
          cart(firmware::MoveType::Joint, 0.35, 0.0, 0.50, 100, 5)};
}

TEST(ClosedLoop, ProgramIntoTheTableContactsWithoutTheWatchdog) {
  const LoopResult r = run_program(into_table(100), false, 0);
  EXPECT_GT(r.contacts, 0u) << "min " << r.min_true_clearance_m << " " << r.min_pair;
}

class AutoIntoTable : public ::testing::TestWithParam<std::tuple<Scalar, int>> {};

TEST_P(AutoIntoTable, NoContactWithTheWatchdog) {
  const auto [speed, delay_ms] = GetParam();
  const LoopResult r = run_program(into_table(speed), true, std::int64_t{delay_ms} * 1'000'000);
  EXPECT_EQ(r.contacts, 0u) << "min " << r.min_true_clearance_m << " " << r.min_pair;
  EXPECT_GE(r.min_true_clearance_m, 0.0);
  EXPECT_LT(r.instructions_done, 2u);  // the colliding line never completed
  EXPECT_TRUE(r.estops > 0 || r.min_monitor_speed_pct < 1.0);
  std::printf(
      "speed %.0f %% delay %d ms: min true clearance %.1f mm (%s), estops %zu, speed requests %zu, "
      "min monitor %.1f %%\n",
      speed, delay_ms, 1e3 * r.min_true_clearance_m, r.min_pair.c_str(), r.estops, r.speed_requests,
      r.min_monitor_speed_pct);
}

INSTANTIATE_TEST_SUITE_P(SpeedsAndDelays, AutoIntoTable,
                         ::testing::Combine(::testing::Values(20.0, 60.0, 100.0),
                                            ::testing::Values(0, 50)));

// 100 ms each way (200 ms round trip) without the controller's heartbeat slow-down: still no
// contact at 20 %, 60 % and 100 %. At 100 % this needs the next-move look-ahead: the colliding
// line is on the wire (motion_next) while the approach move still runs; before the controller
// published it the watchdog saw the line only when it began, and the robot covered the distance
// before an e-stop could arrive. (At 200 ms each way the line starts ~80 ms after the program
// and reaches the part before any e-stop can arrive: there the heartbeat supervision must act.)
INSTANTIATE_TEST_SUITE_P(LongDelay, AutoIntoTable,
                         ::testing::Combine(::testing::Values(20.0, 60.0, 100.0),
                                            ::testing::Values(100)));

TEST(ClosedLoop, CollisionFreeProgramRunsAtFullSpeed) {
  const LoopResult bare = run_program(collision_free(), false, 0);
  ASSERT_EQ(bare.contacts, 0u);
  const LoopResult r = run_program(collision_free(), true, 50'000'000);
  EXPECT_EQ(r.contacts, 0u);
  EXPECT_EQ(r.estops, 0u);
  EXPECT_EQ(r.speed_requests, 0u);
  EXPECT_DOUBLE_EQ(r.min_monitor_speed_pct, 100.0);
  EXPECT_EQ(r.instructions_done, 5u);
  EXPECT_EQ(r.cycles, bare.cycles);  // same duration: never slowed
}

LoopResult run_jog(firmware::JogMode mode, std::uint8_t axis, std::int8_t dir, Scalar pct,
                   bool watch, std::int64_t delay_ns, const JointArray& q0) {
  World& w = world();
  auto mon = w.monitor();
  auto cfg = w.config(true);
  cfg.initial_q_rad = q0;
  ClosedLoop loop(w.cell, *w.truth, watch ? mon.get() : nullptr, cfg, delay_ns);
  struct Print {
    const PredictiveMonitor& m;
    bool on;
    ~Print() {
      if (on) print_query_time(m, "manual");
    }
  } print{*mon, watch};
  return loop.run(
      600,
      [&](std::size_t k) {
        firmware::PendantInput p;
        p.mode_switch = firmware::Mode::Manual;
        if (k > 5) {
          p.jog_mode = mode;
          p.jog_axis = axis;
          p.jog_direction = dir;
          p.jog_speed_pct = pct;
        }
        return p;
      },
      false);
}

JointArray above_table(Scalar z = 0.40) {
  World& w = world();
  Iso3 T = Iso3::Identity();
  T.linear() = Quat(0.0, 0.0, 1.0, 0.0).toRotationMatrix();
  T.translation() = Vec3(0.42, 0.0, z);
  ArmJoints qa{};
  EXPECT_TRUE(w.cell.arm.solve_nearest(T, motion::arm_part(w.cell.home), qa));
  JointArray q = w.cell.home;
  for (std::size_t j = 0; j < 6; ++j) q[j] = qa[j];
  return q;
}

/// MANUAL, then from cycle 6 the world jog down (z-) at full speed.
firmware::PendantInput world_jog_down(std::size_t k) {
  firmware::PendantInput p;
  p.mode_switch = firmware::Mode::Manual;
  if (k > 5) {
    p.jog_mode = firmware::JogMode::World;
    p.jog_axis = 2;
    p.jog_direction = -1;
    p.jog_speed_pct = 100;
  }
  return p;
}

// The trace keeps what the viewers drew (docs/reports/watchdog-trace.md): each row takes its
// sample's published path (decimated to kWatchdogTracePathPoints, ends kept) and pairs, and the
// CSV has them as columns vigil-view --replay reads. `what` names the run in failures.
void check_trace(PredictiveMonitor& mon, const LoopResult& r, const std::filesystem::path& file,
                 const char* what, std::size_t min_with_path) {
  EXPECT_GT(r.trace_rows_checked, 40u) << what;
  EXPECT_EQ(r.trace_rows_wrong, 0u) << what;
  const auto written = mon.write_trace();
  ASSERT_TRUE(written.ok()) << written.error().message;
  std::ifstream in(file);
  std::string header, line;
  ASSERT_TRUE(std::getline(in, header));
  const auto cells = [](const std::string& l) {
    std::vector<std::string> v(1);
    for (const char c : l) {
      if (c == ',') {
        v.emplace_back();
      } else {
        v.back().push_back(c);
      }
    }
    return v;
  };
  const auto names = cells(header);
  const auto col = [&](const char* n) {
    return static_cast<std::size_t>(std::find(names.begin(), names.end(), n) - names.begin());
  };
  ASSERT_LT(col("path_tool_mm"), names.size());
  ASSERT_LT(col("closest_d_high_mm"), names.size());
  std::size_t rows = 0, with_path = 0, with_bands = 0;
  while (std::getline(in, line)) {
    const auto c = cells(line);
    ASSERT_EQ(c.size(), names.size()) << line;
    ++rows;
    const std::string& path = c[col("path_tool_mm")];
    const auto points = path.empty() ? 0 : 1 + std::count(path.begin(), path.end(), ';');
    EXPECT_LE(points, static_cast<long>(kWatchdogTracePathPoints)) << line;
    with_path += points > 1;
    if (!c[col("closest_pair")].empty()) {
      const double lo = std::stod(c[col("closest_d_low_mm")]),
                   hi = std::stod(c[col("closest_d_high_mm")]);
      with_bands += lo > 0.0 && hi > lo;
    }
  }
  std::filesystem::remove(file);
  EXPECT_EQ(rows, mon.trace_rows().size()) << what;
  EXPECT_GE(with_path, min_with_path) << what << " (" << rows << " rows)";
  EXPECT_GT(with_bands, rows / 2) << what;
}

TEST(WatchdogTrace, KeepsThePublishedPathAndPairs) {
  World& w = world();
  const auto file = std::filesystem::temp_directory_path() /
                    ("vigil-trace-" + std::to_string(::getpid()) + ".csv");
  {  // AUTO: the collision-free program
    auto mon = w.monitor();
    mon->enable_trace(file);
    ClosedLoop loop(w.cell, *w.truth, mon.get(), w.config(), 0);
    const auto prog = collision_free();
    ASSERT_TRUE(loop.controller().load_program(prog.data(), prog.size()));
    check_trace(*mon, loop.run(2500, auto_mode), file, "auto", 30);  // it moves most of the time
  }
  {  // MANUAL: the world jog down into the part, whose warning path is longer than the trace keeps
    auto mon = w.monitor();
    mon->enable_trace(file);
    auto cfg = w.config(true);
    cfg.initial_q_rad = above_table();
    ClosedLoop loop(w.cell, *w.truth, mon.get(), cfg, 0);
    const LoopResult r = loop.run(600, world_jog_down, false);
    std::size_t decimated = 0;
    for (const TraceRow& t : mon->trace_rows())
      decimated += t.path_count == kWatchdogTracePathPoints;
    EXPECT_GT(decimated, 0u) << "no path longer than the trace keeps: the decimation went untested";
    check_trace(*mon, r, file, "manual", 10);  // until the e-stop
  }
}

TEST(ClosedLoop, WorldJogDownIntoThePart) {
  const JointArray q0 = above_table();
  const LoopResult bare = run_jog(firmware::JogMode::World, 2, -1, 100, false, 0, q0);
  EXPECT_GT(bare.contacts, 0u);
  for (int delay_ms : {0, 50, 100}) {
    const LoopResult r =
        run_jog(firmware::JogMode::World, 2, -1, 100, true, delay_ms * 1'000'000, q0);
    EXPECT_EQ(r.contacts, 0u) << delay_ms << " ms: min " << r.min_true_clearance_m << " "
                              << r.min_pair;
    EXPECT_GT(r.estops, 0u);
    EXPECT_GT(r.warnings_samples, 0u);
    EXPECT_EQ(r.speed_requests, 0u);  // MANUAL: never a speed change
    // The viewers' diagnostics: one per sample, saying what the Actions say, e-stop included.
    EXPECT_GT(r.diagnostics, 0u);
    EXPECT_EQ(r.diagnostics_wrong, 0u);
    EXPECT_GT(r.diagnostics_estops, 0u);
  }
}

// The adaptive horizon in the loop: the link lost six states in a row shortly before (the
// estimator holds that burst for its window), so the horizon allows six periods instead of one
// for lost requests and the world jog into the part is stopped five state periods (10 cycles)
// earlier than on a clean link. Beyond the cap the watchdog stops the moving jog at once.
struct BurstRun {
  LoopResult r;
  int retry_periods = 0;
  bool capped = false;
  Scalar stop_distance = 0.0;  ///< path units (m of TCP travel) of the e-stop sample
};

BurstRun world_jog_with_burst(std::uint64_t burst, std::int64_t burst_at_ns) {
  World& w = world();
  auto mon = w.monitor();
  auto cfg = w.config(true);
  cfg.initial_q_rad = above_table(0.52);  // far enough for the jog to reach its full speed
  ClosedLoop loop(w.cell, *w.truth, mon.get(), cfg, 0);
  loop.stats_filter = [&](link::LinkStats& s, std::int64_t t) {
    if (t >= burst_at_ns) s.states_lost = burst;
  };
  BurstRun b;
  bool have_stop = false;
  loop.state_filter = [&](wire::RobotState&) {  // runs before the monitor sees the state: last() is
                                                // the previous one's
    b.retry_periods = std::max(b.retry_periods, mon->last().horizon.retry_periods);
    b.capped = b.capped || mon->last().horizon.capped;
    if (!have_stop && mon->last().decision.estop) {
      have_stop = true;
      b.stop_distance = mon->last().stop_distance;
    }
  };
  b.r = loop.run(600, world_jog_down, false);
  return b;
}

TEST(AdaptiveHorizon, SixLostInARowStopTheJogFivePeriodsEarlier) {
  const BurstRun clean = world_jog_with_burst(0, 0);
  const BurstRun bursty = world_jog_with_burst(6, 160'000'000);
  ASSERT_GE(clean.r.first_estop_cycle, 0);
  ASSERT_GE(bursty.r.first_estop_cycle, 0);
  EXPECT_EQ(clean.r.contacts, 0u);
  EXPECT_EQ(bursty.r.contacts, 0u);
  EXPECT_EQ(clean.retry_periods, 1);
  EXPECT_EQ(bursty.retry_periods, 6);
  EXPECT_FALSE(bursty.capped);
  // 5 more periods of 32 ms = 10 controller cycles at the jog's constant speed (one sample of
  // tolerance for where the samples fall).
  EXPECT_LE(bursty.r.first_estop_cycle, clean.r.first_estop_cycle - 8)
      << "clean " << clean.r.first_estop_cycle << " bursty " << bursty.r.first_estop_cycle;
  EXPECT_GT(bursty.stop_distance, clean.stop_distance);
  std::printf(
      "world jog into the part: e-stop at cycle %ld (clean, stop distance %.1f mm, closest %.1f "
      "mm) vs %ld "
      "(burst of 6, %.1f mm, closest %.1f mm)\n",
      clean.r.first_estop_cycle, 1e3 * clean.stop_distance, 1e3 * clean.r.min_true_clearance_m,
      bursty.r.first_estop_cycle, 1e3 * bursty.stop_distance, 1e3 * bursty.r.min_true_clearance_m);
}

TEST(AdaptiveHorizon, BurstBeyondTheCapStopsAMovingJogAtOnce) {
  const BurstRun clean = world_jog_with_burst(0, 0);
  const BurstRun capped = world_jog_with_burst(11, 160'000'000);  // cap 10 (params default)
  ASSERT_GE(capped.r.first_estop_cycle, 0);
  EXPECT_TRUE(capped.capped);
  EXPECT_EQ(capped.retry_periods, 10);
  EXPECT_EQ(capped.r.contacts, 0u);
  // Stopped as soon as the jog is identified, long before the prediction would have asked.
  EXPECT_LT(capped.r.first_estop_cycle, clean.r.first_estop_cycle - 20);
}

TEST(AdaptiveHorizon, BurstBeyondTheCapHaltsAutoUntilItDecays) {
  World& w = world();
  auto mon = w.monitor();
  ClosedLoop loop(w.cell, *w.truth, mon.get(), w.config(), 0);
  const auto prog = collision_free();
  ASSERT_TRUE(loop.controller().load_program(prog.data(), prog.size()));
  // 12 states lost in a row at 0.5 s: beyond the cap (10) until the burst has decayed to 10
  // (window 10 s after its 1 s bucket, then 1 packet per second: about 12 s in).
  loop.stats_filter = [](link::LinkStats& s, std::int64_t t) {
    if (t >= 500'000'000) s.states_lost = 12;
  };
  std::int64_t capped_until = -1;
  loop.state_filter = [&](wire::RobotState& st) {
    if (mon->last().horizon.capped) capped_until = st.controller_time_ns;
  };
  const LoopResult r = loop.run(3000, auto_mode);
  EXPECT_EQ(r.estops, 0u);
  EXPECT_LE(r.min_monitor_speed_pct, 1.0);  // halted by monitor speed, not stopped
  EXPECT_EQ(r.contacts, 0u);
  EXPECT_GT(capped_until, 11'000'000'000);
  EXPECT_LT(capped_until, 13'500'000'000);
  EXPECT_EQ(r.instructions_done, prog.size()) << "the program resumes once the burst has decayed";
}

TEST(ClosedLoop, JointJogIntoThePart) {
  const JointArray q0 = above_table();
  const LoopResult bare = run_jog(firmware::JogMode::Joint, 1, +1, 100, false, 0, q0);
  if (bare.contacts == 0u) GTEST_SKIP() << "J2 jog does not reach the part from this pose";
  for (int delay_ms : {0, 100}) {
    const LoopResult r =
        run_jog(firmware::JogMode::Joint, 1, +1, 100, true, delay_ms * 1'000'000, q0);
    EXPECT_EQ(r.contacts, 0u) << delay_ms << " ms: min " << r.min_true_clearance_m << " "
                              << r.min_pair;
  }
}

TEST(ClosedLoop, JogAwayFromThePartIsSilent) {
  // Start 30-40 mm above the part (inside its d_high of 50 mm) and jog straight up: no
  // warning about the part or the table, no stop. (The wrist folding towards the forearm on
  // the way up is a genuine approach of another pair and may beep.)
  World& w = world();
  geometry::ClearanceRequest req;
  req.per_pair = true;
  geometry::ClearanceResult res;
  JointArray q0{};
  Scalar part = 1e9;
  for (Scalar z = 0.45; z > 0.2 && !(part < 0.040); z -= 0.002) {
    q0 = above_table(z);
    w.truth->clearance(q0, req, res);
    part = 1e9;
    for (std::size_t p = 0; p < w.truth->pair_count(); ++p)
      if (const std::string n = w.truth->pair_name(static_cast<int>(p));
          n.find("part/") != std::string::npos && n.find("probe/") != std::string::npos)
        part = std::min(part, res.pairs[p].distance);
  }
  ASSERT_LT(part, 0.050);
  ASSERT_GT(part, 0.020);
  const LoopResult r = run_jog(firmware::JogMode::World, 2, +1, 50, true, 0, q0);
  EXPECT_EQ(r.estops, 0u);
  for (const auto& name : r.warned_pairs) {
    EXPECT_EQ(name.find("part"), std::string::npos) << name;
    EXPECT_EQ(name.find("table"), std::string::npos) << name;
  }
}

TEST(AutoPrediction, EqualsTheFirmwaresFuture) {
  World& w = world();
  auto cfg = w.config();
  firmware::Controller ctl(cfg);
  const auto prog = into_table(60);
  ASSERT_TRUE(ctl.load_program(prog.data(), prog.size()));
  firmware::StepInput in;
  firmware::StepOutput out;
  std::vector<firmware::StepOutput> outs;
  JointArray q = cfg.initial_q_rad;
  for (int k = 0; k < 400; ++k) {
    in = firmware::StepInput{};
    in.time_ns = std::int64_t{k} * 16'000'000;
    in.plant.q_rad = q;
    ctl.step(in, out);
    q = out.q_cmd_rad;
    outs.push_back(out);
  }
  AutoPredictor pred(w.cell.arm, w.params.controller);
  int checked = 0, linear = 0;
  for (int k = 5; k < 380; k += 7) {
    const wire::RobotState st = testing::to_wire(outs[static_cast<std::size_t>(k)], 1);
    motion::MoveState ms;
    motion::SpeedState sp;
    if (!pred.reconstruct(st, ms, sp)) continue;
    if (ms.kind == motion::MoveKind::Linear) ++linear;
    std::array<motion::PredictedSample, 40> fut{};
    const std::size_t n = motion::predict(ms, sp, w.cell.arm, 0.016, fut.data(), fut.size());
    for (std::size_t i = 0; i < n && k + 1 + static_cast<int>(i) < 400; ++i) {
      const auto& later = outs[static_cast<std::size_t>(k) + 1 + i];
      if (later.motion.spec.id != st.motion.spec.id) break;  // the next move started
      for (std::size_t j = 0; j < 7; ++j)
        ASSERT_NEAR(fut[i].q_rad[j], later.q_cmd_rad[j], 1e-9) << k << " +" << i;
      ++checked;
    }
  }
  EXPECT_GT(checked, 150);
  EXPECT_GT(linear, 3);
}

// ---- Next-move look-ahead (the controller publishes the next joint/linear move) ----

firmware::MoveSpec delay_spec(Scalar s, std::uint32_t id) {
  firmware::MoveSpec m;
  m.type = firmware::MoveType::Delay;
  m.delay_s = s;
  m.id = id;
  return m;
}

// Firmware outputs of a program (ideal servo); speed_pct requested at cycle speed_cycle.
std::vector<firmware::StepOutput> firmware_outputs(const firmware::ControllerConfig& cfg,
                                                   const std::vector<firmware::MoveSpec>& prog,
                                                   int cycles, int speed_cycle, Scalar speed_pct) {
  firmware::Controller ctl(cfg);
  EXPECT_TRUE(ctl.load_program(prog.data(), prog.size()));
  firmware::StepInput in;
  firmware::StepOutput out;
  std::vector<firmware::StepOutput> outs;
  JointArray q = cfg.initial_q_rad;
  for (int k = 0; k < cycles; ++k) {
    in = firmware::StepInput{};
    in.time_ns = std::int64_t{k} * 16'000'000;
    in.plant.q_rad = q;
    if (k == speed_cycle) {
      firmware::HostMessage m;
      m.kind = firmware::HostMessageKind::MonitorSpeed;
      m.seq = 1;
      m.monitor_speed_pct = speed_pct;
      (void)in.host.push_back(m);
    }
    ctl.step(in, out);
    q = out.q_cmd_rad;
    outs.push_back(out);
    if (out.program_state == firmware::ProgramState::Completed) break;
  }
  return outs;
}

// Joint -> line -> DELAY -> joint -> DELAY -> line: boundaries without a gap, with a DELAY
// between, and the DELAY itself as the current instruction. The DELAYs last whole numbers of
// cycles (10 and 7): the rest of a running DELAY is then a whole number of cycles too, where
// rounding must not add one.
std::vector<firmware::MoveSpec> boundaries_program() {
  return {cart(firmware::MoveType::Joint, 0.35, 0.0, 0.50, 100, 1),
          cart(firmware::MoveType::Linear, 0.35, 0.15, 0.50, 100, 2),
          delay_spec(0.16, 3),
          cart(firmware::MoveType::Joint, 0.45, -0.15, 0.45, 100, 4),
          delay_spec(0.112, 5),
          cart(firmware::MoveType::Linear, 0.45, 0.15, 0.45, 60, 6)};
}

struct AcrossStats {
  int samples = 0;                   ///< samples whose prediction ran into the next move
  int next_points = 0;               ///< predicted points of the next move compared
  Scalar max_err_rad = 0.0;          ///< over all compared points (current and next move)
  Scalar max_err_gap_shifted = 0.0;  ///< same, with the gap one cycle too long (must differ)
  std::set<std::pair<std::uint32_t, std::uint32_t>> boundaries;  ///< (current id, next id)
  int start_mismatches = 0;  ///< samples whose gap puts the next move's start on another cycle
  int react_in_next = 0;     ///< samples whose reaction ends inside the next move (speed matched)
  int react_late = 0,
      react_early = 0;        ///< mismatches explained by a next move predicted late / early
  int react_unexplained = 0;  ///< mismatches no shift of 1..4 cycles explains
  std::string first_mismatch;
};

// From every sample whose horizon reaches beyond the current instruction: the predicted path
// (reconstruct + reconstruct_next + predict with the next move) against the firmware's own
// future, cycle by cycle (stride 1: path_step_s = one cycle, horizon < kMaxPathPoints cycles).
AcrossStats compare_across(const std::vector<firmware::StepOutput>& outs,
                           const ControllerLimits& limits) {
  World& w = world();
  AutoPredictor pred(w.cell.arm, limits);
  AcrossStats r;
  const auto n_out = static_cast<long>(outs.size());
  for (long k = 1; k + 1 < n_out; ++k) {
    const wire::RobotState st = testing::to_wire(outs[static_cast<std::size_t>(k)], 1);
    motion::MoveState ms;
    motion::SpeedState sp;
    const bool current = pred.reconstruct(st, ms, sp);
    if (!current) {
      ms = motion::MoveState{};
      sp = pred.speed_state(st);
    }
    watchdog::NextMove nx;
    if (!pred.reconstruct_next(st, current ? st.motion.q_dest_rad : st.q_cmd_rad, nx)) continue;
    PredictedPath path;
    const PredictRequest req{&ms, &sp, st.q_cmd_rad, 0.2, 0.3, 1.0, 1.0, 0.016, &nx};
    pred.predict(req, path);
    if (!path.has_next) continue;
    EXPECT_LT(path.points.size(), kMaxPathPoints) << "stride must be one cycle for this comparison";
    // Firmware: the cycle the current move is done, the first cycle of the next move.
    long done = k;
    if (current) {
      while (done < n_out && outs[static_cast<std::size_t>(done)].current.active &&
             outs[static_cast<std::size_t>(done)].motion.spec.id == st.motion.spec.id) {
        ++done;
      }
    }
    long start = k + 1;
    while (start < n_out &&
           !(outs[static_cast<std::size_t>(start)].current.active &&
             outs[static_cast<std::size_t>(start)].motion.spec.id == st.motion.next.id)) {
      ++start;
    }
    if (start >= n_out) {
      ADD_FAILURE() << "cycle " << k << ": the published next move " << st.motion.next.id
                    << " never ran";
      continue;
    }
    // Timing of the next move as the decision sees it: the path speed at the end of the
    // reaction (0.2 s = 13 cycles) in the next move's units, 0 when the reaction ends before
    // the next move starts. Equal to the firmware's at that cycle only if the predicted gap
    // (DELAYs, the rest of a running DELAY) has the firmware's number of cycles.
    const long c_react = k + 13;
    if (c_react < n_out) {
      const firmware::StepOutput& o = outs[static_cast<std::size_t>(c_react)];
      const Scalar want =
          o.current.active && o.motion.spec.id == st.motion.next.id ? o.motion.path_sd_per_s : 0.0;
      if (std::fabs(path.next_ctx.speed - want) > 1e-9) {
        // By how many cycles is the predicted next move early (+) or late (-)? The predicted
        // state at the reaction end is the firmware's that many cycles later.
        bool found = false;
        for (long d = 1; d <= 4 && !found; ++d) {
          for (const long shift : {d, -d}) {
            const long c = c_react + shift;
            if (c < 0 || c >= n_out) continue;
            const firmware::StepOutput& f = outs[static_cast<std::size_t>(c)];
            const Scalar v = f.current.active && f.motion.spec.id == st.motion.next.id
                                 ? f.motion.path_sd_per_s
                                 : 0.0;
            if (v > 0.0 && std::fabs(path.next_ctx.speed - v) <= 1e-9) {
              (shift > 0 ? r.react_early : r.react_late) += 1;
              found = true;
              break;
            }
          }
        }
        if (!found) ++r.react_unexplained;
        ++r.start_mismatches;
        if (r.first_mismatch.empty()) {
          char buf[200];
          std::snprintf(
              buf, sizeof buf,
              "sample %ld (%u -> %u, gap %.6f s): speed at reaction end %.6f, firmware %.6f", k,
              st.motion.spec.id, st.motion.next.id, nx.gap_s, path.next_ctx.speed, want);
          r.first_mismatch = buf;
        }
      } else if (want > 0.0) {
        ++r.react_in_next;
      }
    }
    const auto n_cur = static_cast<std::size_t>(done - k);
    EXPECT_GT(path.points.size(), n_cur + 1) << k;
    if (path.points.size() <= n_cur + 1) continue;
    EXPECT_EQ(path.points[n_cur].sigma, path.next_sigma0)
        << "the current move's last point, cycle " << k;
    const auto err_at = [&](const PredictedPath& p, std::size_t i, long cycle) {
      Scalar e = 0.0;
      for (std::size_t j = 0; j < 7; ++j) {
        e = std::max(e, std::fabs(p.points[i].q_rad[j] -
                                  outs[static_cast<std::size_t>(cycle)].q_cmd_rad[j]));
      }
      return e;
    };
    for (std::size_t i = 1; i < path.points.size(); ++i) {
      const long cycle =
          i <= n_cur ? k + static_cast<long>(i) : start + static_cast<long>(i - n_cur - 1);
      if (cycle >= n_out) break;
      const Scalar e = err_at(path, i, cycle);
      r.max_err_rad = std::max(r.max_err_rad, e);
      EXPECT_LT(e, 1e-6) << "sample cycle " << k << " point " << i << " (firmware cycle " << cycle
                         << ", current " << st.motion.spec.id << " -> next " << st.motion.next.id
                         << ")";
      if (i > n_cur) {
        ++r.next_points;
        const firmware::StepOutput& o = outs[static_cast<std::size_t>(cycle)];
        if (o.current.active) {
          EXPECT_NEAR(path.points[i].sigma - path.next_sigma0, o.motion.path_s, 1e-9)
              << k << " point " << i;
        }
      }
    }
    // The same with the gap one cycle too long: the firmware's future must tell it apart
    // (the monitor speed slews meanwhile), else the comparison above proves nothing.
    watchdog::NextMove late = nx;
    late.gap_s += 0.016;
    PredictedPath shifted;
    PredictRequest late_req = req;
    late_req.next = &late;
    pred.predict(late_req, shifted);
    for (std::size_t i = n_cur + 1; i < shifted.points.size(); ++i) {
      const long cycle = start + static_cast<long>(i - n_cur - 1);
      if (cycle >= n_out) break;
      r.max_err_gap_shifted = std::max(r.max_err_gap_shifted, err_at(shifted, i, cycle));
    }
    ++r.samples;
    r.boundaries.insert({st.motion.spec.id, st.motion.next.id});
  }
  return r;
}

TEST(AutoPrediction, AcrossTheMoveBoundaryEqualsTheFirmwaresFuture) {
  World& w = world();
  // A slow monitor-speed slew runs through the whole program, so the timing of the next
  // move's start (the gap) shows in its profile.
  ControllerLimits limits = w.params.controller;
  limits.monitor_slew_pct_per_s = 12.0;
  firmware::ControllerConfig cfg = w.config();
  cfg.monitor_speed_slew_pct_per_s = 12.0;
  for (const Scalar pct : {100.0, 35.0}) {
    const auto outs = firmware_outputs(cfg, boundaries_program(), 4000, pct < 100.0 ? 20 : -1, pct);
    ASSERT_EQ(outs.back().program_state, firmware::ProgramState::Completed) << pct;
    ASSERT_EQ(outs.back().instructions_done, 6u);
    const AcrossStats r = compare_across(outs, limits);
    std::printf(
        "monitor %.0f %%: %d samples across a boundary, %d next-move points, max error %.3g rad, "
        "gap one cycle late: %.3g rad\n",
        pct, r.samples, r.next_points, r.max_err_rad, r.max_err_gap_shifted);
    EXPECT_EQ(r.start_mismatches, 0) << r.first_mismatch;
    EXPECT_GT(r.react_in_next, 15) << pct;
    EXPECT_GT(r.samples, 40) << pct;
    EXPECT_GT(r.next_points, 400) << pct;
    // Joint -> line, line -> (DELAY) -> joint, DELAY -> joint, joint -> (DELAY) -> line,
    // DELAY -> line; id 0: the cycle a move is done.
    for (const auto& b : std::vector<std::pair<std::uint32_t, std::uint32_t>>{
             {1, 2}, {2, 4}, {3, 4}, {0, 4}, {4, 6}, {5, 6}}) {
      EXPECT_TRUE(r.boundaries.count(b)) << pct << ": " << b.first << " -> " << b.second;
    }
    if (pct < 100.0) {
      EXPECT_GT(r.max_err_gap_shifted, 1e-4) << "a one-cycle gap error must be visible";
    }
  }
}

// Several DELAYs in a row, and a zero DELAY: the wire carries only their sum, and the firmware
// runs each for whole cycles (a zero DELAY too takes one), so the watchdog may see the next
// move start early, never late (the safe side). Measured: early for these programs.
TEST(AutoPrediction, SeveralDelaysNeverPredictTheNextMoveLate) {
  World& w = world();
  for (const std::vector<Scalar>& delays :
       {std::vector<Scalar>{0.05, 0.05, 0.05}, std::vector<Scalar>{0.0},
        std::vector<Scalar>{0.024, 0.024}}) {
    std::vector<firmware::MoveSpec> prog = {
        cart(firmware::MoveType::Joint, 0.35, 0.0, 0.50, 100, 1),
        cart(firmware::MoveType::Linear, 0.35, 0.15, 0.50, 100, 2)};
    std::uint32_t id = 3;
    for (const Scalar d : delays) prog.push_back(delay_spec(d, id++));
    prog.push_back(cart(firmware::MoveType::Joint, 0.45, -0.15, 0.45, 100, 10));
    const auto outs = firmware_outputs(w.config(), prog, 4000, -1, 100.0);
    ASSERT_EQ(outs.back().program_state, firmware::ProgramState::Completed);
    const AcrossStats r = compare_across(outs, w.params.controller);
    std::printf(
        "%zu DELAYs of %.3f s: %d samples, next move predicted early in %d, late in %d, other %d "
        "(%s)\n",
        delays.size(), delays[0], r.samples, r.react_early, r.react_late, r.react_unexplained,
        r.first_mismatch.c_str());
    EXPECT_EQ(r.react_late, 0) << r.first_mismatch;
    EXPECT_EQ(r.react_unexplained, 0) << r.first_mismatch;
    EXPECT_GT(r.samples, 20);
    EXPECT_LT(r.max_err_rad, 1e-6);
  }
}

// Down to just above the part (clear of d_low), then on down into part and table: the
// colliding move follows a move that ends close to the obstacle.
struct SplitDescent {
  Scalar z_contact = 0.0;  ///< tool height at which the straight descent first touches
  std::vector<firmware::MoveSpec> prog;
};

SplitDescent split_descent(Scalar end_clearance_m) {
  World& w = world();
  SplitDescent d;
  geometry::ClearanceRequest req;
  geometry::ClearanceResult res;
  for (Scalar z = 0.45; z > 0.0; z -= 0.0005) {
    w.truth->clearance(above_table(z), req, res);
    if (res.min_distance < 0.0 || res.collision) {
      d.z_contact = z;
      break;
    }
  }
  EXPECT_GT(d.z_contact, 0.06);
  d.prog = {cart(firmware::MoveType::Joint, 0.42, 0.0, 0.45, 50, 1),
            cart(firmware::MoveType::Linear, 0.42, 0.0, d.z_contact + end_clearance_m, 100, 2),
            cart(firmware::MoveType::Linear, 0.42, 0.0, 0.05, 100, 3)};
  return d;
}

LoopResult run_split(const SplitDescent& d, bool watch, std::int64_t delay_ns, bool hide_next) {
  World& w = world();
  auto mon = w.monitor();
  ClosedLoop loop(w.cell, *w.truth, watch ? mon.get() : nullptr, w.config(), delay_ns);
  if (hide_next) {
    loop.state_filter = [](wire::RobotState& s) {
      s.motion.next = wire::Move{};
      s.motion.next_delay_s = 0.0;
    };
  }
  EXPECT_TRUE(loop.controller().load_program(d.prog.data(), d.prog.size()));
  return loop.run(2500, auto_mode);
}

long first_cycle_of(const LoopResult& r, std::uint32_t id) {
  for (std::size_t k = 0; k < r.move_id.size(); ++k) {
    if (r.move_id[k] == id) return static_cast<long>(k);
  }
  return -1;
}

TEST(ClosedLoop, CollidingMoveAfterAMoveEndingNearThePartIsStoppedWith100msDelay) {
  const SplitDescent d = split_descent(0.035);
  {
    // Move 2 ends clear of every pair's d_low: by itself it needs no stop.
    World& w = world();
    geometry::ClearanceRequest req;
    req.per_pair = true;
    geometry::ClearanceResult res;
    w.scene->clearance(above_table(d.z_contact + 0.035), req, res);
    EXPECT_TRUE(res.under_low.empty())
        << res.under_low.size() << " pairs under d_low, first "
        << (res.under_low.empty() ? "" : w.scene->pair_name(res.under_low[0]));
    EXPECT_FALSE(res.collision);
    std::printf("end of move 2: min clearance %.1f mm (%s)\n", 1e3 * res.min_distance,
                res.closest_pair >= 0 ? w.scene->pair_name(res.closest_pair).c_str() : "");
  }
  const LoopResult bare = run_split(d, false, 0, false);
  ASSERT_GT(bare.contacts, 0u) << "the program must collide without the watchdog";
  const long bare_start3 = first_cycle_of(bare, 3);
  ASSERT_GT(bare_start3, 0);

  const LoopResult r = run_split(d, true, 100'000'000, false);
  const long start3 = first_cycle_of(r, 3);
  std::printf(
      "split descent (contact at z %.1f mm): with watchdog min %.1f mm (%s), contacts %zu, estop "
      "sent %ld "
      "latched %ld, speed request %ld, move 3 starts %ld (bare %ld); acted on sample of move %u "
      "(done %u), "
      "controller ran %u, min monitor %.1f %%\n",
      1e3 * d.z_contact, 1e3 * r.min_true_clearance_m, r.min_pair.c_str(), r.contacts,
      r.first_estop_cycle, r.estop_latched_cycle, r.first_speed_cycle, start3, bare_start3,
      r.first_action_state_spec_id, r.first_action_state_done, r.first_action_ctl_spec_id,
      r.min_monitor_speed_pct);
  EXPECT_EQ(r.contacts, 0u) << "min " << r.min_true_clearance_m << " " << r.min_pair;
  EXPECT_GE(r.min_true_clearance_m, 0.0);
  EXPECT_LT(r.instructions_done, 3u) << "the colliding line never completed";
  EXPECT_GE(r.estop_latched_cycle, 0);
  // The watchdog acted while the approach (move 2) ran, on a sample of move 2, well before
  // the colliding move began in the unwatched run: it saw move 3 on the wire as the next move.
  const long first_action =
      std::min(r.first_speed_cycle < 0 ? r.first_estop_cycle : r.first_speed_cycle,
               r.first_estop_cycle < 0 ? r.first_speed_cycle : r.first_estop_cycle);
  ASSERT_GE(first_action, 0);
  EXPECT_LT(first_action, bare_start3);
  EXPECT_EQ(r.first_action_state_spec_id, 2u);
  EXPECT_EQ(r.first_action_state_done, 1u);
  EXPECT_EQ(r.first_action_ctl_spec_id, 2u);

  // The same watchdog without the look-ahead (motion_next hidden, as before the controller
  // published it): nothing to act on until move 3 shows, then too late at 100 ms each way.
  const LoopResult hidden = run_split(d, true, 100'000'000, true);
  const long hidden_start3 = first_cycle_of(hidden, 3);
  std::printf(
      "same with motion_next hidden from the watchdog: min %.1f mm (%s), contacts %zu, estop sent "
      "%ld "
      "latched %ld, speed request %ld, move 3 starts %ld; acted on sample of move %u (done %u)\n",
      1e3 * hidden.min_true_clearance_m, hidden.min_pair.c_str(), hidden.contacts,
      hidden.first_estop_cycle, hidden.estop_latched_cycle, hidden.first_speed_cycle, hidden_start3,
      hidden.first_action_state_spec_id, hidden.first_action_state_done);
  EXPECT_GT(hidden.contacts, 0u);
  EXPECT_EQ(hidden.first_action_state_spec_id, 3u) << "move 2 alone must not trigger the watchdog";
}

TEST(PreMotionCheck, RefusesTheCollidingLineWithPairAndClearance) {
  World& w = world();
  auto mon = w.monitor();
  const JointArray q0 = above_table();
  wire::Move down;
  down.type = wire::MoveType::Linear;
  down.cartesian_target = true;
  down.p_target_m = {0.42, 0.0, 0.05};
  down.quat_target_wxyz = {0.0, 0.0, 1.0, 0.0};
  down.id = 7;
  const MotionVerdict v = mon->check_move(down, q0);
  EXPECT_FALSE(v.allowed);
  EXPECT_NE(std::string(v.reason).find("probe"), std::string::npos) << v.reason;
  EXPECT_NE(std::string(v.reason).find("d_low"), std::string::npos) << v.reason;
  wire::Move side = down;
  side.p_target_m = {0.35, 0.15, 0.45};
  const MotionVerdict ok = mon->check_move(side, q0);
  EXPECT_TRUE(ok.allowed) << ok.reason;
}

}  // namespace
}  // namespace vigil::watchdog

namespace vigil::watchdog {
namespace {

TEST(WatchdogParams, ReferenceFileBuildsTheMonitor) {
  const auto dir = cell::reference_cell_dir();
  auto setup = make_predictive(dir, dir / "params.yaml");
  ASSERT_TRUE(setup.ok()) << setup.error().message;
  EXPECT_GT(setup->oracle->pair_count(), 50u);
  bool probe_table = false;
  for (std::size_t p = 0; p < setup->oracle->pair_count(); ++p) {
    const std::string n = setup->oracle->pair_name(p);
    if (n.find("probe/") != std::string::npos && n.find("table_top/") != std::string::npos) {
      probe_table = true;
      EXPECT_DOUBLE_EQ(setup->oracle->d_low(p), 0.020);
      EXPECT_DOUBLE_EQ(setup->oracle->d_high(p), 0.050);
    }
  }
  EXPECT_TRUE(probe_table);
}

TEST(WatchdogParams, ErrorsNameTheKeyAndLine) {
  const cell::CellModel& c = world().cell;
  auto unknown = load_watchdog_params_text("watchdog:\n  d_low_mm: 5\n  gama_c: 2\n", "t.yaml", c);
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.error().message.find("gama_c"), std::string::npos) << unknown.error().message;
  EXPECT_NE(unknown.error().message.find("t.yaml:3"), std::string::npos) << unknown.error().message;
  auto link = load_watchdog_params_text(
      "watchdog:\n  pairs:\n    - {a: probe, b: tabel, d_low_mm: 1, d_high_mm: 2}\n", "t.yaml", c);
  ASSERT_FALSE(link.ok());
  EXPECT_NE(link.error().message.find("tabel"), std::string::npos) << link.error().message;
  auto order =
      load_watchdog_params_text("watchdog:\n  d_low_mm: 30\n  d_high_mm: 20\n", "t.yaml", c);
  ASSERT_FALSE(order.ok());
  auto range = load_watchdog_params_text("watchdog:\n  swept:\n    max_depth: 99\n", "t.yaml", c);
  ASSERT_FALSE(range.ok());
  // The controller's sections go through the reader vigil-controller uses (common/params):
  // its keys pass, a key it refuses is refused here too, with the same file:line.
  auto other = load_watchdog_params_text("controller:\n  servo_bandwidth_hz: 0\n  cycle_ms: 16\n",
                                         "t.yaml", c);
  EXPECT_TRUE(other.ok()) << (other.ok() ? "" : other.error().message);
  auto typo =
      load_watchdog_params_text("controller:\n  cycle_ms: 16\n  cylce_ms: 16\n", "t.yaml", c);
  ASSERT_FALSE(typo.ok());
  EXPECT_NE(typo.error().message.find("t.yaml:3:3: controller.cylce_ms"), std::string::npos)
      << typo.error().message;
}

// One mapping from the controller's settings to the motion limits: the watchdog predicts with
// the limits the firmware plans with, for the reference file and for one that changes them all.
TEST(WatchdogParams, MotionLimitsAreTheFirmwares) {
  const cell::CellModel& c = world().cell;
  const std::string text =
      "controller:\n  linear_speed_max_mm_s: 700\n  linear_accel_max_mm_s2: 3000\n"
      "  estop_decel_pct: 80\n";
  for (const bool reference : {true, false}) {
    const auto file = cell::reference_cell_dir() / "params.yaml";
    auto sim_p = reference ? params::load_controller_params(file, c)
                           : params::load_controller_params_text(text, "t.yaml", c);
    auto wd_p =
        reference ? load_watchdog_params(file, c) : load_watchdog_params_text(text, "t.yaml", c);
    ASSERT_TRUE(sim_p.ok()) << sim_p.error().message;
    ASSERT_TRUE(wd_p.ok()) << wd_p.error().message;
    const motion::MotionLimits fw = firmware::motion_limits(sim_p->controller);
    const motion::MotionLimits& wd = wd_p->controller.motion;
    EXPECT_EQ(fw.dof, wd.dof);
    EXPECT_EQ(fw.table_index, wd.table_index);
    EXPECT_EQ(fw.qd_max_rad_s, wd.qd_max_rad_s);
    EXPECT_EQ(fw.qdd_max_rad_s2, wd.qdd_max_rad_s2);
    EXPECT_EQ(fw.linear_speed_max_m_s, wd.linear_speed_max_m_s);
    EXPECT_EQ(fw.linear_accel_max_m_s2, wd.linear_accel_max_m_s2);
    EXPECT_EQ(fw.angular_speed_max_rad_s, wd.angular_speed_max_rad_s);
    EXPECT_EQ(fw.angular_accel_max_rad_s2, wd.angular_accel_max_rad_s2);
    EXPECT_EQ(fw.stop_decel_pct, wd.stop_decel_pct);
    EXPECT_EQ(fw.max_joint_step_rad, wd.max_joint_step_rad);
    if (!reference) {
      EXPECT_DOUBLE_EQ(wd.linear_speed_max_m_s, 0.7);
      EXPECT_DOUBLE_EQ(wd.stop_decel_pct, 80.0);
    }
  }
}

TEST(PredictiveMonitor, FailedGeometryQueryStopsTheRobot) {
  World& w = world();
  testing::WallOracle broken;  // any oracle: make it fail
  broken.fail = true;
  PredictiveMonitor mon(w.cell, w.params, broken);
  firmware::ControllerConfig cfg = w.config();
  firmware::Controller ctl(cfg);
  firmware::StepInput in;
  firmware::StepOutput out;
  in.plant.q_rad = cfg.initial_q_rad;
  ctl.step(in, out);
  link::LinkStats stats;
  const Actions a = mon.on_state(testing::to_wire(out, 1), stats, 0);
  EXPECT_TRUE(a.estop);
  EXPECT_EQ(mon.decider().query_failures(), 1u);
}

TEST(PredictiveMonitor, TraceThatCannotBeWrittenNamesTheFile) {
  World& w = world();
  auto mon = w.monitor();
  const std::filesystem::path file =
      std::filesystem::temp_directory_path() / "vigil-no-such-dir" / "sub" / "trace.csv";
  mon->enable_trace(file);
  const auto st = mon->write_trace();
  ASSERT_FALSE(st.ok());
  EXPECT_EQ(st.error().code, TraceError::CannotOpen);
  EXPECT_NE(st.error().message.find(file.string()), std::string::npos);
  EXPECT_STREQ(to_string(st.error().code), "cannot_open");
  mon->at_exit();  // the report then says why
  nlohmann::json j;
  mon->write_report(j);
  EXPECT_EQ(j["trace"]["written"], false);
  EXPECT_EQ(j["trace"]["error"], st.error().message);
}

}  // namespace
}  // namespace vigil::watchdog

#include "fw_traces.hpp"

namespace vigil::watchdog {
namespace {

// Firmware-generated jogs (params.yaml noise 0.005 deg on): every jog mode and axis from one
// pose. J6 is excluded from the model count: the reference probe's TCP lies on the J6 axis, so
// a J6 jog is exactly a tool rotation about tool z (eq. 2 fits it as well as eq. 1; the tie
// goes to eq. 2 and the prediction is the same) -- its horizon error is asserted instead.
TEST(JogIdentifierFirmware, EveryJogModeFromTheController) {
  World& w = world();
  auto cfg = w.config(true);
  Iso3 T = Iso3::Identity();
  T.linear() = Quat(0.0, 0.0, 1.0, 0.0).toRotationMatrix();
  T.translation() = Vec3(0.35, 0.20, 0.45);
  ArmJoints qa{};
  ASSERT_TRUE(w.cell.arm.solve_nearest(T, motion::arm_part(w.cell.home), qa));
  JointArray q0 = w.cell.home;
  for (std::size_t j = 0; j < 6; ++j) q0[j] = qa[j];
  testing::EvalRow counted, j6;
  std::uint64_t seed = 1;
  using testing::TraceMode;
  for (auto mode : {TraceMode::Joint, TraceMode::WorldTranslate, TraceMode::WorldRotate,
                    TraceMode::ToolTranslate, TraceMode::ToolRotate}) {
    const int axes = mode == TraceMode::Joint ? 7 : 3;
    for (int axis = 0; axis < axes; ++axis) {
      const int ax =
          mode == TraceMode::WorldRotate || mode == TraceMode::ToolRotate ? axis + 3 : axis;
      const auto tr =
          testing::make_fw_trace(cfg, q0, mode, ax, axis % 2 ? -1 : 1, 60.0, 1.0, ++seed);
      testing::EvalRow one;
      testing::evaluate(w.cell.arm, tr, w.params.jog, 0.32, one, &w.params.controller.jog);
      testing::EvalRow& into = (mode == TraceMode::Joint && axis == 5) ? j6 : counted;
      into.decisions += one.decisions;
      into.correct += one.correct;
      into.err_mm.insert(into.err_mm.end(), one.err_mm.begin(), one.err_mm.end());
    }
  }
  ASSERT_GT(counted.decisions, 300u);
  EXPECT_GE(static_cast<double>(counted.correct) / static_cast<double>(counted.decisions), 0.98)
      << counted.correct << "/" << counted.decisions;
  EXPECT_LT(testing::percentile(counted.err_mm, 0.5), 1.0);
  EXPECT_LT(testing::percentile(counted.err_mm, 0.95), 3.0);
  EXPECT_LT(testing::percentile(j6.err_mm, 0.95), 0.5);
}

}  // namespace
}  // namespace vigil::watchdog
