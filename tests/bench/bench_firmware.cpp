// Controller core step cost: ns per 16 ms cycle (mean from Google Benchmark, p50/p99 from
// per-step timing) for a busy AUTO straight-line program and for Cartesian/joint jogging.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <memory>
#include <vector>

#include "vigil/firmware/controller.hpp"

namespace {

using namespace vigil;
using namespace vigil::firmware;

constexpr std::int64_t kCycleNs = 16'000'000;

JointArray home() { return {0.2, -1.2, 3.1, 0.3, 0.9, 0.1, 0.0, 0.0}; }

ControllerConfig config() {
  ControllerConfig c;
  c.arm.T_flange_tool.translation() = Vec3(0.0, 0.0, 0.12);
  for (std::size_t j = 0; j < kArmJoints; ++j) {
    c.q_min_rad[j] = c.arm.q_min[j];
    c.q_max_rad[j] = c.arm.q_max[j];
    c.qd_max_rad_s[j] = c.arm.qd_max[j];
    c.qdd_max_rad_s2[j] = 3.0 * c.arm.qd_max[j];
  }
  c.q_min_rad[6] = -kPi;
  c.q_max_rad[6] = kPi;
  c.qd_max_rad_s[6] = 1.5;
  c.qdd_max_rad_s2[6] = 3.0;
  c.initial_q_rad = home();
  c.heartbeat.enabled = true;
  c.noise.enabled = true;
  c.noise.amplitude_rad = 1e-4;
  NativeObstacle o;
  o.kind = NativeObstacleKind::Cylinder;
  o.center_m = {0.0, 0.0, -0.1};
  o.radius_m = 0.1;
  o.height_m = 0.05;
  (void)c.native_obstacles.push_back(o);
  return c;
}

/// A square of straight lines with rotation, table motion and speed changes.
std::vector<MoveSpec> line_program(const ControllerConfig& c) {
  ArmJoints a{};
  for (std::size_t j = 0; j < kArmJoints; ++j) a[j] = home()[j];
  const Iso3 T0 = c.arm.tool_pose(a);
  const Vec3 corners[4] = {
      {0.05, 0.05, 0.0}, {-0.05, 0.05, 0.03}, {-0.05, -0.05, 0.0}, {0.05, -0.05, -0.03}};
  std::vector<MoveSpec> p;
  for (int k = 0; k < 4; ++k) {
    Iso3 T = T0;
    T.translation() += corners[k];
    T.linear() =
        (Eigen::AngleAxis<Scalar>(0.15 * (k % 2 ? 1 : -1), Vec3::UnitZ()) * T0.rotation()).eval();
    MoveSpec m;
    m.type = MoveType::Linear;
    m.cartesian_target = true;
    m.p_target_m = {T.translation().x(), T.translation().y(), T.translation().z()};
    const Quat r(T.rotation());
    m.quat_target_wxyz = {r.w(), r.x(), r.y(), r.z()};
    m.table_target_rad = 0.2 * k;
    m.speed_pct = 60.0 + 10.0 * k;
    p.push_back(m);
  }
  return p;
}

struct Runner {
  explicit Runner(const ControllerConfig& cfg)
      : ctl(std::make_unique<Controller>(cfg)), out(std::make_unique<StepOutput>()) {
    std::memset(static_cast<void*>(out.get()), 0, sizeof(StepOutput));
    out->q_cmd_rad = cfg.initial_q_rad;
  }
  void prepare(std::int64_t i) {
    in.time_ns = i * kCycleNs;
    in.plant.q_rad = out->q_cmd_rad;
    in.host.clear();
    if (i % 2 == 0) {
      HostMessage h;
      h.kind = HostMessageKind::Heartbeat;
      h.seq = static_cast<std::uint32_t>(i + 1);
      (void)in.host.push_back(h);
    }
  }
  std::unique_ptr<Controller> ctl;
  std::unique_ptr<StepOutput> out;
  StepInput in{};
};

void report(benchmark::State& state, std::vector<std::int64_t>& ns) {
  if (ns.empty()) return;
  std::sort(ns.begin(), ns.end());
  auto pct = [&](double q) {
    return static_cast<double>(
        ns[static_cast<std::size_t>(q * static_cast<double>(ns.size() - 1))]);
  };
  state.counters["p50_ns"] = pct(0.50);
  state.counters["p99_ns"] = pct(0.99);
  state.counters["max_ns"] = static_cast<double>(ns.back());
}

void BM_StepAutoStraightLines(benchmark::State& state) {
  const ControllerConfig cfg = config();
  Runner r(cfg);
  const auto prog = line_program(cfg);
  if (!r.ctl->load_program(prog.data(), prog.size())) state.SkipWithError("load_program");
  std::vector<std::int64_t> ns;
  ns.reserve(1 << 20);
  std::int64_t i = 0;
  std::uint32_t seq = 0;
  for (auto _ : state) {
    r.prepare(i);
    r.in.pendant.mode_switch = Mode::Auto;
    r.in.pendant.start_pressed = r.out->program_state == ProgramState::Completed && (i % 2 == 0);
    if (i % 64 == 0) {
      HostMessage h;
      h.kind = HostMessageKind::MonitorSpeed;
      h.seq = ++seq;
      h.monitor_speed_pct = (i / 64) % 2 ? 50.0 : 100.0;
      (void)r.in.host.push_back(h);
    }
    const auto t0 = std::chrono::steady_clock::now();
    r.ctl->step(r.in, *r.out);
    const auto t1 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(r.out->q_cmd_rad);
    if (ns.size() < ns.capacity())
      ns.push_back(std::chrono::duration_cast<std::chrono::nanoseconds>(t1 - t0).count());
    ++i;
  }
  state.counters["instructions_done"] = r.out->instructions_done;
  report(state, ns);
}
BENCHMARK(BM_StepAutoStraightLines)->Iterations(50000);

void BM_StepJog(benchmark::State& state) {
  const ControllerConfig cfg = config();
  Runner r(cfg);
  std::vector<std::int64_t> ns;
  ns.reserve(1 << 20);
  std::int64_t i = 0;
  std::int64_t moving = 0;
  for (auto _ : state) {
    r.prepare(i);
    PendantInput& p = r.in.pendant;
    p.mode_switch = Mode::Manual;
    const std::int64_t phase = (i / 80) % 12;
    p.jog_mode = phase < 4 ? JogMode::World : (phase < 8 ? JogMode::Tool : JogMode::Joint);
    p.jog_axis = static_cast<std::uint8_t>(phase % 6);
    p.jog_direction = (i % 80) < 60 ? ((i / 960) % 2 ? 1 : -1) : 0;
    p.jog_speed_pct = 70.0;
    const auto t0 = std::chrono::steady_clock::now();
    r.ctl->step(r.in, *r.out);
    const auto t1 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(r.out->q_cmd_rad);
    moving += r.out->moving ? 1 : 0;
    if (ns.size() < ns.capacity())
      ns.push_back(std::chrono::duration_cast<std::chrono::nanoseconds>(t1 - t0).count());
    ++i;
  }
  state.counters["moving_pct"] =
      100.0 * static_cast<double>(moving) / static_cast<double>(std::max<std::int64_t>(i, 1));
  report(state, ns);
}
BENCHMARK(BM_StepJog)->Iterations(50000);

}  // namespace

BENCHMARK_MAIN();
