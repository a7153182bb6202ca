// Loop skeleton with a mock core: bounds, virtual time, stop rules, overruns, trace, report.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "vigil/sim/heartbeat_script.hpp"
#include "vigil/sim/loop.hpp"
#include "vigil/sim/report.hpp"
#include "vigil/sim/trace.hpp"

namespace vigil::sim {
namespace {

constexpr std::int64_t kMs = 1'000'000;

/// Moves joint 0 by 0.01 rad per cycle for `busy` cycles, then reports an idle program.
class MockCore final : public CycleCore {
 public:
  int busy = 10;
  int sleep_ms = 0;
  std::vector<std::int64_t> times;
  std::size_t heartbeats = 0;
  void step(const firmware::StepInput& in, firmware::StepOutput& out) noexcept override {
    if (times.size() < times.capacity()) times.push_back(in.time_ns);
    for (const auto& m : in.host) heartbeats += m.kind == firmware::HostMessageKind::Heartbeat;
    if (sleep_ms > 0) std::this_thread::sleep_for(std::chrono::milliseconds(sleep_ms));
    out.cycle = cycle_++;
    out.controller_time_ns = in.time_ns;
    out.q_cmd_rad = in.plant.q_rad;
    const bool moving = static_cast<int>(cycle_) <= busy;
    if (moving) out.q_cmd_rad[0] += 0.01;
    out.q_meas_rad = in.plant.q_rad;
    out.moving = moving;
    out.program_idle = !moving;
    out.instructions_done = moving ? 0 : 1;
    out.program_state =
        moving ? firmware::ProgramState::Running : firmware::ProgramState::Completed;
    out.monitor_speed_eff_pct = moving ? 50.0 : 100.0;
  }

 private:
  std::uint64_t cycle_ = 0;
};

struct LoopTest : ::testing::Test {
  MockCore core;
  NullHostLink link;
  servo::ServoModel plant{7, 0.016, 0.0, JointArray{}};
  std::atomic<bool> stop{false};
  std::unique_ptr<RunStats> st = std::make_unique<RunStats>();
  void SetUp() override { core.times.reserve(100000); }
};

TEST_F(LoopTest, VirtualTimeRunsExactCyclesOnNominalTime) {
  LoopConfig c;
  c.virtual_time = true;
  c.max_cycles = 100;
  Loop loop(c, core, link, plant, nullptr, nullptr);
  EXPECT_EQ(loop.run(stop, *st), LoopEnd::Cycles);
  EXPECT_EQ(st->cycles, 100u);
  EXPECT_EQ(st->compute.count(), 100u);
  EXPECT_EQ(st->wake_latency.count(), 0u);  // nothing slept
  ASSERT_EQ(core.times.size(), 100u);
  for (std::size_t k = 0; k < core.times.size(); ++k)
    EXPECT_EQ(core.times[k], static_cast<std::int64_t>(k) * 16 * kMs);
  EXPECT_DOUBLE_EQ(st->monitor_speed_min_pct, 50.0);
  EXPECT_NEAR(plant.feedback().q_rad[0], 0.10, 1e-12);  // the plant followed the command
}

TEST_F(LoopTest, DurationBound) {
  LoopConfig c;
  c.virtual_time = true;
  c.max_duration_ns = 1000 * kMs;
  Loop loop(c, core, link, plant, nullptr, nullptr);
  EXPECT_EQ(loop.run(stop, *st), LoopEnd::Duration);
  EXPECT_EQ(st->cycles, 63u);  // 0, 16, ..., 992 ms
}

TEST_F(LoopTest, StopsWhenProgramDonePlusSettle) {
  LoopConfig c;
  c.virtual_time = true;
  c.stop_when_done = true;
  c.program_instructions = 1;
  c.settle_ns = 160 * kMs;
  core.busy = 30;
  Loop loop(c, core, link, plant, nullptr, nullptr);
  EXPECT_EQ(loop.run(stop, *st), LoopEnd::Done);
  EXPECT_TRUE(st->program_completed);
  EXPECT_EQ(st->cycles, 30u + 1u + 10u);  // busy cycles, first idle one, 10 settle cycles
}

TEST_F(LoopTest, WaitsForThePendantScript) {
  auto script = parse_pendant_text("0 MODE MANUAL\n2.0 MODE AUTO\n", "x", 7);
  ASSERT_TRUE(script.ok());
  PendantSampler pendant(script.value());
  LoopConfig c;
  c.virtual_time = true;
  c.stop_when_done = true;
  c.settle_ns = 0;
  core.busy = 1;
  Loop loop(c, core, link, plant, &pendant, nullptr);
  EXPECT_EQ(loop.run(stop, *st), LoopEnd::Done);
  EXPECT_EQ(st->elapsed_ns, 2000 * kMs);
}

TEST_F(LoopTest, VirtualTimeLimitNeverEndless) {
  LoopConfig c;
  c.virtual_time = true;
  c.stop_when_done = true;
  c.program_instructions = 1;
  c.virtual_time_limit_ns = 800 * kMs;
  core.busy = 1'000'000;  // never finishes
  Loop loop(c, core, link, plant, nullptr, nullptr);
  EXPECT_EQ(loop.run(stop, *st), LoopEnd::VirtualTimeLimit);
  EXPECT_FALSE(st->program_completed);
}

TEST_F(LoopTest, StopFlagEndsTheRun) {
  stop = true;
  LoopConfig c;
  c.virtual_time = true;
  Loop loop(c, core, link, plant, nullptr, nullptr);
  EXPECT_EQ(loop.run(stop, *st), LoopEnd::Signal);
  EXPECT_EQ(st->cycles, 0u);
  EXPECT_TRUE(st->stopped_by_signal);
}

TEST_F(LoopTest, HeartbeatsAreDeliveredAndCounted) {
  auto hb = parse_heartbeat_script_text("period 32\n", "x");
  ASSERT_TRUE(hb.ok());
  ScriptedHeartbeatLink hlink(hb.value());
  LoopConfig c;
  c.virtual_time = true;
  c.max_cycles = 20;
  Loop loop(c, core, hlink, plant, nullptr, nullptr);
  (void)loop.run(stop, *st);
  EXPECT_EQ(st->heartbeats_received, 10u);
  EXPECT_EQ(core.heartbeats, 10u);
}

TEST_F(LoopTest, RealTimeRecordsWakeLatencyEveryCycle) {
  LoopConfig c;
  c.cycle_ns = 2 * kMs;
  c.max_cycles = 25;
  Loop loop(c, core, link, plant, nullptr, nullptr);
  EXPECT_EQ(loop.run(stop, *st), LoopEnd::Cycles);
  EXPECT_EQ(st->cycles, 25u);
  EXPECT_EQ(st->wake_latency.count(), 25u);
  EXPECT_GE(st->wake_latency.min_ns(), 0);
}

TEST_F(LoopTest, OverrunsSkipAheadOnTheGrid) {
  LoopConfig c;
  c.cycle_ns = 2 * kMs;
  c.max_cycles = 5;
  core.sleep_ms = 5;  // every cycle's work outlasts the period
  Loop loop(c, core, link, plant, nullptr, nullptr);
  (void)loop.run(stop, *st);
  EXPECT_EQ(st->cycles, 5u);
  EXPECT_EQ(st->overruns, 5u);
  EXPECT_GE(st->skipped_cycles, 10u);  // >= 2 deadlines missed per 5 ms of work
  for (std::size_t k = 1; k < core.times.size(); ++k) {
    EXPECT_EQ(core.times[k] % (2 * kMs), 0);                // still on the period grid
    EXPECT_GE(core.times[k] - core.times[k - 1], 6 * kMs);  // skipped, not run back to back
  }
}

TEST(Trace, WritesHeaderAndOneLinePerRecord) {
  const auto file = std::filesystem::temp_directory_path() / "vigil_trace_test.csv";
  auto w = TraceWriter::open(file, 7, true, 16);
  ASSERT_TRUE(w.ok());
  firmware::StepOutput o;
  for (int k = 0; k < 100; ++k) {
    o.cycle = static_cast<std::uint64_t>(k);
    o.controller_time_ns = k * 16 * kMs;
    o.q_meas_rad[0] = 0.001 * k;
    w.value()->push(make_trace_record(o, 7));
  }
  w.value()->close();
  EXPECT_EQ(w.value()->written(), 100u);
  EXPECT_EQ(w.value()->dropped(), 0u);
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line + "\n", trace_header(7));
  int n = 0;
  std::string last;
  while (std::getline(in, line)) {
    ++n;
    last = line;
  }
  EXPECT_EQ(n, 100);
  EXPECT_EQ(last.rfind("99,1.584,", 0), 0u) << last;
  std::filesystem::remove(file);
}

TEST(Trace, CannotOpen) {
  auto w = TraceWriter::open("/nonexistent/dir/t.csv", 7, true);
  EXPECT_FALSE(w.ok());
}

TEST(Report, HasEveryDocumentedField) {
  auto st = std::make_unique<RunStats>();
  st->cycles = 10;
  st->wake_latency.record_ns(12'000);
  RunInfo info;
  info.heap_allocations_after_init = 0;
  const auto j = nlohmann::json::parse(report_json(*st, info));
  for (const char* k :
       {"cycles", "period_ms", "virtual_time", "wake_latency_us", "compute_us", "overruns",
        "heap_allocations_after_init", "final_mode", "stop_reason", "program_completed",
        "monitor_speed_min", "heartbeat_supervision", "heartbeats_received", "heartbeat_age_ms",
        "degradations", "heartbeat_loss_to_standstill_ms"}) {
    EXPECT_TRUE(j.contains(k)) << k;
  }
  for (const char* k : {"p50", "p99", "p999", "max"}) {
    EXPECT_TRUE(j["wake_latency_us"].contains(k)) << k;
    EXPECT_TRUE(j["compute_us"].contains(k)) << k;
  }
  EXPECT_DOUBLE_EQ(j["wake_latency_us"]["max"].get<double>(), 12.0);
  info.heap_allocations_after_init = -1;
  EXPECT_TRUE(
      nlohmann::json::parse(report_json(*st, info))["heap_allocations_after_init"].is_null());
}

}  // namespace
}  // namespace vigil::sim
