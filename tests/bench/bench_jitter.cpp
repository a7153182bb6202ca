// Real-time wake-up of vigil-controller's 16 ms loop against its floor, in one run (issue 15):
//   raw_clock_nanosleep       the bare loop: a thread at SCHED_FIFO 80, memory locked, sleeping
//                             to absolute 16 ms deadlines on CLOCK_MONOTONIC and doing nothing else
//   ControllerJitter          `vigil-controller --duration S --report` alone (DDS on, no watchdog)
//   ControllerJitterWithWatchdog  the controller with vigil-watchdog running beside it on DDS
//                             (domain 132): heartbeats, states, the Monitor on every state
// Counters: wake-up latency p50/p99/p99.9/max in us, overruns, cycles (vigil-bench-merge puts
// them side by side with their ratio into bench-results.json, "controller_wake_us").
//   env: VIGIL_JITTER_S (default 10 s; 2 s with VIGIL_BENCH_QUICK=1)
//        VIGIL_BENCH_LONG=S  the long-run mode: the raw loop and the controller with the watchdog
//                            for S seconds each (600: the 10 minutes), the lone
//                            controller skipped (docs/link.md, "Benchmark")
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "vigil/core/clock.hpp"
#include "vigil/core/histogram.hpp"
#include "vigil/rt/realtime.hpp"

namespace {

constexpr std::int64_t kPeriodNs = 16'000'000;  // the controller's default cycle
constexpr int kLoopPriority = 80;               // vigil-controller's default --rt-priority
constexpr int kDomain = 132;                    // docs/link.md, the domain table

std::filesystem::path bin_dir() {
  char buf[4096];
  const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) return ".";
  buf[n] = '\0';
  return std::filesystem::path(buf).parent_path();
}

double long_run_s() {
  const char* s = std::getenv("VIGIL_BENCH_LONG");
  return s != nullptr ? std::atof(s) : 0.0;
}

double run_seconds() {
  if (long_run_s() > 0) return long_run_s();
  double seconds = std::getenv("VIGIL_BENCH_QUICK") ? 2.0 : 10.0;
  if (const char* s = std::getenv("VIGIL_JITTER_S")) seconds = std::atof(s);
  return seconds;
}

std::filesystem::path temp_file(const char* what) {
  return std::filesystem::temp_directory_path() /
         ("vigil_jitter_" + std::string(what) + "_" + std::to_string(::getpid()) + ".json");
}

void put_wake(benchmark::State& state, const vigil::LatencyHistogram& h) {
  state.counters["wake_p50_us"] = static_cast<double>(h.percentile_ns(0.5)) * 1e-3;
  state.counters["wake_p99_us"] = static_cast<double>(h.percentile_ns(0.99)) * 1e-3;
  state.counters["wake_p999_us"] = static_cast<double>(h.percentile_ns(0.999)) * 1e-3;
  state.counters["wake_max_us"] = static_cast<double>(h.max_ns()) * 1e-3;
}

/// The floor: what clock_nanosleep gives a SCHED_FIFO thread on this machine, with the same
/// deadline and overrun rules as the controller's loop (sim_controller/src/loop.cpp).
struct RawLoop {
  vigil::LatencyHistogram wake;
  std::uint64_t cycles = 0, overruns = 0;
  vigil::rt::RtSetup rt;

  void run(double seconds) {
    rt = vigil::rt::setup_realtime(kLoopPriority);  // this thread only (and mlockall)
    const std::int64_t start = vigil::monotonic_ns();
    const auto end = start + static_cast<std::int64_t>(seconds * 1e9);
    std::int64_t deadline = start + kPeriodNs;
    while (deadline <= end) {
      const timespec ts{static_cast<time_t>(deadline / 1'000'000'000),
                        static_cast<long>(deadline % 1'000'000'000)};
      while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
      }
      const std::int64_t woke = vigil::monotonic_ns();
      wake.record_ns(woke - deadline);
      ++cycles;
      deadline += kPeriodNs;
      if (woke > deadline) {  // the next deadline has passed: skip ahead, as the loop does
        ++overruns;
        deadline += ((woke - deadline) / kPeriodNs + 1) * kPeriodNs;
      }
    }
  }
};

void BM_RawClockNanosleep(benchmark::State& state) {
  const double seconds = run_seconds();
  RawLoop loop;
  for (auto _ : state) {
    std::thread t([&] { loop.run(seconds); });
    t.join();
    state.SetIterationTime(seconds);
  }
  put_wake(state, loop.wake);
  state.counters["duration_s"] = seconds;
  state.counters["cycles"] = static_cast<double>(loop.cycles);
  state.counters["overruns"] = static_cast<double>(loop.overruns);
  state.counters["sched_fifo"] = loop.rt.sched_fifo ? 1 : 0;
}
BENCHMARK(BM_RawClockNanosleep)->Iterations(1)->UseManualTime()->Unit(benchmark::kMillisecond);

/// Reads a report; false (with the benchmark skipped) when it is missing or not JSON.
bool read_report(benchmark::State& state, const std::filesystem::path& file, nlohmann::json& j) {
  std::ifstream in(file);
  j = nlohmann::json::parse(in, nullptr, false);
  std::filesystem::remove(file);
  if (j.is_discarded() || !j.is_object()) {
    state.SkipWithError(("unreadable report " + file.string()).c_str());
    return false;
  }
  return true;
}

void put_controller(benchmark::State& state, const nlohmann::json& j, double seconds) {
  const auto& w = j["wake_latency_us"];
  const auto& c = j["compute_us"];
  state.counters["duration_s"] = seconds;
  state.counters["cycles"] = j["cycles"].get<double>();
  state.counters["wake_p50_us"] = w["p50"].get<double>();
  state.counters["wake_p99_us"] = w["p99"].get<double>();
  state.counters["wake_p999_us"] = w["p999"].get<double>();
  state.counters["wake_max_us"] = w["max"].get<double>();
  state.counters["compute_p50_us"] = c["p50"].get<double>();
  state.counters["compute_p99_us"] = c["p99"].get<double>();
  state.counters["compute_max_us"] = c["max"].get<double>();
  state.counters["overruns"] = j["overruns"].get<double>();
  state.counters["sched_fifo"] = j["rt"]["sched_fifo"].get<bool>() ? 1 : 0;
}

void BM_ControllerJitter(benchmark::State& state) {
  if (long_run_s() > 0) {
    state.SkipWithError("skipped in the long-run mode (VIGIL_BENCH_LONG)");
    return;
  }
  const double seconds = run_seconds();
  const auto report = temp_file("controller");
  nlohmann::json j;
  for (auto _ : state) {
    const std::string cmd = "'" + (bin_dir() / "vigil-controller").string() + "' --duration " +
                            std::to_string(seconds) + " --report '" + report.string() +
                            "' >/dev/null 2>&1";
    if (std::system(cmd.c_str()) != 0) {
      state.SkipWithError("vigil-controller failed");
      return;
    }
    if (!read_report(state, report, j)) return;
    state.SetIterationTime(j["wall_s"].get<double>());
  }
  put_controller(state, j, seconds);
}
BENCHMARK(BM_ControllerJitter)->Iterations(1)->UseManualTime()->Unit(benchmark::kMillisecond);

/// The watchdog starts first and ends after the controller, so that every cycle the controller
/// measures has the link busy (discovery and the security handshake take well under a second).
std::string pair_command(double seconds, const std::filesystem::path& c_report,
                         const std::filesystem::path& w_report) {
  const std::string dom = " --domain " + std::to_string(kDomain);
  const std::string w = "'" + (bin_dir() / "vigil-watchdog").string() + "'" + dom +
                        " --quiet --duration " + std::to_string(seconds + 2.0) + " --report '" +
                        w_report.string() + "' >/dev/null 2>&1";
  const std::string c = "'" + (bin_dir() / "vigil-controller").string() + "'" + dom +
                        " --duration " + std::to_string(seconds) + " --report '" +
                        c_report.string() + "' >/dev/null 2>&1";
  return "env -u CYCLONEDDS_URI sh -c \"" + w + " & sleep 1; " + c +
         "; rc=\\$?; wait; exit \\$rc\"";
}

void BM_ControllerJitterWithWatchdog(benchmark::State& state) {
  const double seconds = run_seconds();
  const auto c_report = temp_file("pair_controller");
  const auto w_report = temp_file("pair_watchdog");
  nlohmann::json c, w;
  // The witness: the raw loop again, in this process, all through the pair's run (its own
  // SCHED_FIFO thread at the controller's priority and period). It is the floor with DDS active
  // on the same machine at the same moments: a stall both see is the machine's (a vCPU the
  // hypervisor held, a kernel stall), one only the controller sees is the controller's.
  RawLoop witness;
  for (auto _ : state) {
    std::thread wt([&] { witness.run(seconds + 1.5); });
    const int rc = std::system(pair_command(seconds, c_report, w_report).c_str());
    wt.join();
    if (rc != 0) {
      state.SkipWithError("vigil-controller beside vigil-watchdog failed");
      return;
    }
    if (!read_report(state, c_report, c) || !read_report(state, w_report, w)) return;
    state.SetIterationTime(c["wall_s"].get<double>());
  }
  put_controller(state, c, seconds);
  // The link was busy: heartbeats taken by the controller, states seen by the watchdog.
  state.counters["heartbeats_received"] = c.value("heartbeats_received", 0.0);
  state.counters["states_received"] = w.value("states_received", 0.0);
  state.counters["witness_wake_p99_us"] =
      static_cast<double>(witness.wake.percentile_ns(0.99)) * 1e-3;
  state.counters["witness_wake_p999_us"] =
      static_cast<double>(witness.wake.percentile_ns(0.999)) * 1e-3;
  state.counters["witness_wake_max_us"] = static_cast<double>(witness.wake.max_ns()) * 1e-3;
  state.counters["witness_overruns"] = static_cast<double>(witness.overruns);
  state.counters["witness_sched_fifo"] = witness.rt.sched_fifo ? 1 : 0;
  if (w.contains("rtt_us")) {
    state.counters["rtt_p50_us"] = w["rtt_us"].value("p50", 0.0);
    state.counters["rtt_p99_us"] = w["rtt_us"].value("p99", 0.0);
  }
}
BENCHMARK(BM_ControllerJitterWithWatchdog)
    ->Iterations(1)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
