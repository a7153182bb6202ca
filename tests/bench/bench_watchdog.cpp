// The watchdog's work per state sample over the battery's workload, in virtual time (no DDS).
//
// Recording: every selected battery scenario (its cell, params, start pose, rendered program or
// pendant script) runs once in the in-process closed loop (firmware::Controller <-> the real
// PredictiveMonitor, a fixed one-way delay = the link profile's delay; loss and jitter are not
// modelled), and every state sample the monitor gets is kept with its link figures and time.
// Replay: a fresh monitor over the same oracle takes the recorded samples again, each
// PredictiveMonitor::on_state timed (steady clock and thread CPU). The replay is deterministic:
// its e-stop and beep decisions must equal the recording's (counter `replay_mismatches`).
//
// env: VIGIL_BENCH_QUICK=1 (full speed, clean link only), VIGIL_BENCH_WATCHDOG_FILTER=GLOB
// (scenario names; default: every base scenario without faults, links clean and delay100),
// VIGIL_BENCH_WATCHDOG_DECISIONS=FILE (writes every recorded sample's decision as CSV: two
// builds' files diff to the decisions that changed), VIGIL_BENCH_WATCHDOG_TRACES=DIR (the
// recording's watchdog trace per scenario, DIR/<scenario>.csv, docs/reports/watchdog-trace.md),
// VIGIL_BENCH_WATCHDOG_TOP=N (prints the N costliest samples of the last pass: where to profile).
// Besides the raw distribution, cpu_least_p99_us / cpu_least_max_us: per sample the least thread
// CPU over the passes (the same work each pass), then its p99 and max: the cost of the work
// itself, without what the machine added to one pass.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <unistd.h>

#include "bench_clock.hpp"
#include "closed_loop.hpp"
#include "vigil/cell/scene_from_cell.hpp"
#include "vigil/params/controller_params.hpp"
#include "vigil/program/program.hpp"
#include "vigil/scenario/runner.hpp"
#include "vigil/scenario/scenario.hpp"
#include "vigil/sim/pendant.hpp"

namespace {

using namespace vigil;
using bench::Clock;

using bench::thread_cpu_us;

struct Sample {
  wire::RobotState state;
  link::LinkStats stats;
  std::int64_t now_ns = 0;
  bool estop = false;
  std::uint8_t beep = 0;
  bool speed = false;
  Scalar speed_pct = 100.0;
  watchdog::Cause cause = watchdog::Cause::None;
};

struct Workload {
  std::string name;
  watchdog::PredictiveSetup setup;
  watchdog::WatchdogParams params;
  std::vector<Sample> samples;
  std::size_t contacts = 0;  ///< ground-truth contact cycles of the recording (with the watchdog)
};

bool selected(const scenario::Scenario& s, bool quick, const char* filter) {
  if (!s.faults.empty() || s.input == scenario::InputKind::Default || s.load > 0) return false;
  if (filter != nullptr && *filter != '\0') return scenario::glob_match(filter, s.name);
  // The families replay a base under link conditions this loop does not model.
  for (const char* family : {"blind-", "bursty-", "frozen-", "load-"})
    if (s.base_name.rfind(family, 0) == 0) return false;
  if (quick)
    return s.link_label == "clean" && (s.speed_label == "full" || s.speed_label == "custom");
  return s.link_label == "clean" || s.link_label == "delay100";
}

// One scenario in the closed loop, recording the samples. Empty name: skipped (message printed).
Workload record(const scenario::Scenario& s, const std::filesystem::path& dir) {
  Workload w;
  std::filesystem::create_directories(dir);
  auto params_file = scenario::instantiate_params(s, dir);
  auto input = scenario::instantiate_input(s, dir);
  if (!params_file || !input) {
    std::fprintf(stderr, "bench_watchdog: %s: %s\n", s.name.c_str(),
                 (!params_file ? params_file.error() : input.error()).message.c_str());
    return w;
  }
  const std::filesystem::path cell_dir =
      s.cell_dir.empty() ? cell::reference_cell_dir() : s.cell_dir;
  const std::filesystem::path pf = params_file->empty() ? cell_dir / "params.yaml" : *params_file;
  auto setup = watchdog::make_predictive(cell_dir, pf);
  if (!setup) {
    std::fprintf(stderr, "bench_watchdog: %s: %s\n", s.name.c_str(), setup.error().message.c_str());
    return w;
  }
  w.setup = std::move(*setup);
  auto wp = watchdog::load_watchdog_params(pf, *w.setup.cell);
  auto sp = params::load_controller_params(pf, *w.setup.cell);
  auto truth = cell::scene_from_cell(*w.setup.cell);
  if (!wp || !sp || !truth) {
    std::fprintf(stderr, "bench_watchdog: %s: params or scene did not load\n", s.name.c_str());
    return w;
  }
  w.params = *wp;
  firmware::ControllerConfig cfg = sp->controller;
  cfg.heartbeat.enabled = false;  // the loop carries no heartbeats
  const auto delay_ns = static_cast<std::int64_t>(s.link.delay_ms * 1e6);
  watchdog::testing::ClosedLoop loop(*w.setup.cell, *truth, w.setup.monitor.get(), cfg, delay_ns);
  sim::PendantScript script;
  if (s.input == scenario::InputKind::Program) {
    auto prog = program::parse_program(*input, program::program_context(cfg));
    if (!prog || !loop.controller().load_program(prog->moves.data(), prog->moves.size())) {
      std::fprintf(stderr, "bench_watchdog: %s: program did not load\n", s.name.c_str());
      return w;
    }
  } else {
    auto p = sim::parse_pendant(*input, cfg.dof);
    if (!p) {
      std::fprintf(stderr, "bench_watchdog: %s: %s\n", s.name.c_str(), p.error().message.c_str());
      return w;
    }
    script = std::move(*p);
  }
  sim::PendantSampler sampler(script);
  if (const char* traces = std::getenv("VIGIL_BENCH_WATCHDOG_TRACES");
      traces != nullptr && *traces != '\0') {
    std::filesystem::create_directories(traces);
    w.setup.monitor->enable_trace(std::filesystem::path(traces) / (s.name + ".csv"));
  }
  loop.on_sample = [&](const wire::RobotState& st, const link::LinkStats& ls, std::int64_t t,
                       const watchdog::Actions& a) {
    w.samples.push_back(Sample{st, ls, t, a.estop, a.beep_level, a.set_monitor_speed,
                               a.monitor_speed_pct, a.cause});
  };
  const auto cycles =
      static_cast<std::size_t>(s.duration_s * 1e9 / static_cast<double>(cfg.cycle_ns));
  const auto r = loop.run(
      cycles,
      [&](std::size_t k) {
        firmware::PendantInput p;
        sampler.sample(static_cast<std::int64_t>(k) * cfg.cycle_ns, p);
        return p;
      },
      false);
  w.contacts = r.contacts;
  w.setup.monitor->at_exit();  // writes the trace when asked for
  w.name = s.name;
  return w;
}

std::vector<Workload>& workloads() {
  static std::vector<Workload> all;
  static bool done = false;
  if (done) return all;
  done = true;
  auto battery = scenario::load_battery(scenario::default_battery_dir());
  if (!battery) {
    std::fprintf(stderr, "bench_watchdog: %s\n", battery.error().message.c_str());
    return all;
  }
  const bool quick = std::getenv("VIGIL_BENCH_QUICK") != nullptr;
  const char* filter = std::getenv("VIGIL_BENCH_WATCHDOG_FILTER");
  const auto dir = std::filesystem::temp_directory_path() /
                   ("vigil-bench-watchdog-" + std::to_string(::getpid()));
  for (const auto& s : *battery) {
    if (!selected(s, quick, filter)) continue;
    Workload w = record(s, dir / s.name);
    if (!w.name.empty()) all.push_back(std::move(w));
  }
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
  if (const char* f = std::getenv("VIGIL_BENCH_WATCHDOG_DECISIONS"); f != nullptr && *f != '\0') {
    if (std::FILE* out = std::fopen(f, "w")) {
      std::fprintf(out, "scenario,contacts,seq,cycle,estop,beep,speed_request,speed_pct,cause\n");
      for (const auto& w : all)
        for (const auto& s : w.samples)
          std::fprintf(out, "%s,%zu,%u,%llu,%d,%u,%d,%.1f,%s\n", w.name.c_str(), w.contacts,
                       s.state.seq, static_cast<unsigned long long>(s.state.cycle), s.estop ? 1 : 0,
                       s.beep, s.speed ? 1 : 0, s.speed_pct, watchdog::to_string(s.cause));
      std::fclose(out);
    } else {
      std::fprintf(stderr, "bench_watchdog: %s: cannot write\n", f);
    }
  }
  return all;
}

void watchdog_sample(benchmark::State& state) {
  auto& all = workloads();
  if (all.empty()) {
    state.SkipWithError("no battery scenario recorded");
    return;
  }
  bench::Timings timings(1 << 16);
  std::vector<double> queries;
  struct Costly {
    double cpu_us;
    std::size_t queries;
    const Workload* w;
    std::size_t index;
  };
  std::vector<Costly> costly;
  std::size_t mismatches = 0, contacts = 0, estop_samples = 0;
  // Per sample, the least thread CPU over the passes. The replay is deterministic, so every pass
  // does the same work per sample; what one pass adds on top (a page fault, a cache or TLB
  // flush, time the hypervisor took from this vCPU that the guest still counts as ours) is not
  // the watchdog's. Reported beside the raw figures, never instead of them (docs/geometry.md).
  std::size_t total = 0;
  for (const auto& w : all) total += w.samples.size();
  std::vector<double> least_cpu(total, std::numeric_limits<double>::infinity());
  for (auto _ : state) {
    costly.clear();
    std::size_t at = 0;
    for (auto& w : all) {
      w.setup.scene->reset_warm_starts();
      watchdog::PredictiveMonitor monitor(*w.setup.cell, w.params, *w.setup.oracle);
      for (std::size_t i = 0; i < w.samples.size(); ++i) {
        const Sample& s = w.samples[i];
        const double c0 = thread_cpu_us();
        const auto t0 = Clock::now();
        const watchdog::Actions a = monitor.on_state(s.state, s.stats, s.now_ns);
        timings.add(Clock::now() - t0);
        const double cpu_us = thread_cpu_us() - c0;
        timings.add_cpu(cpu_us);
        least_cpu[at] = std::min(least_cpu[at], cpu_us);
        ++at;
        costly.push_back(Costly{cpu_us, a.queries, &w, i});
        queries.push_back(static_cast<double>(a.queries));
        if (a.estop != s.estop || a.beep_level != s.beep) ++mismatches;
        if (a.estop) ++estop_samples;
      }
    }
  }
  for (const auto& w : all) contacts += w.contacts;
  if (const char* top = std::getenv("VIGIL_BENCH_WATCHDOG_TOP"); top != nullptr) {
    const auto n =
        std::min<std::size_t>(costly.size(), static_cast<std::size_t>(std::max(0, std::atoi(top))));
    std::partial_sort(costly.begin(), costly.begin() + static_cast<std::ptrdiff_t>(n), costly.end(),
                      [](const Costly& x, const Costly& y) { return x.cpu_us > y.cpu_us; });
    for (std::size_t i = 0; i < n; ++i)
      std::fprintf(stderr, "costly sample: %s #%zu (seq %u) %.0f us CPU, %zu queries\n",
                   costly[i].w->name.c_str(), costly[i].index,
                   costly[i].w->samples[costly[i].index].state.seq, costly[i].cpu_us,
                   costly[i].queries);
  }
  state.counters["scenarios"] = static_cast<double>(all.size());
  state.counters["contacts_with"] = static_cast<double>(contacts);
  state.counters["estop_samples"] = static_cast<double>(estop_samples);
  state.counters["replay_mismatches"] = static_cast<double>(mismatches);
  state.counters["passes"] = static_cast<double>(state.iterations());
  state.counters["cpu_least_p99_us"] = bench::quantile(least_cpu, 0.99);
  state.counters["cpu_least_max_us"] = bench::quantile(least_cpu, 1.0);
  state.counters["queries_p50"] = bench::quantile(queries, 0.5);
  state.counters["queries_p99"] = bench::quantile(queries, 0.99);
  state.counters["queries_max"] = bench::quantile(queries, 1.0);
  timings.report(state, "samples");
}

BENCHMARK(watchdog_sample)
    ->Iterations(std::getenv("VIGIL_BENCH_QUICK") ? 1 : 3)
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
