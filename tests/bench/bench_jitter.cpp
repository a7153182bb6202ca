// Real-time jitter of vigil-controller: runs `vigil-controller --duration S --report` (the real
// process, real 16 ms clock) and reports its wake-latency and compute percentiles as counters.
//   env: VIGIL_JITTER_S (default 10 s; 2 s with VIGIL_BENCH_QUICK=1)
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

namespace {

std::filesystem::path controller_path() {
  char buf[4096];
  const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) return "vigil-controller";
  buf[n] = '\0';
  return std::filesystem::path(buf).parent_path() / "vigil-controller";
}

void BM_ControllerJitter(benchmark::State& state) {
  double seconds = std::getenv("VIGIL_BENCH_QUICK") ? 2.0 : 10.0;
  if (const char* s = std::getenv("VIGIL_JITTER_S")) seconds = std::atof(s);
  const auto report = std::filesystem::temp_directory_path() /
                      ("vigil_jitter_" + std::to_string(::getpid()) + ".json");
  nlohmann::json j;
  for (auto _ : state) {
    const std::string cmd = "'" + controller_path().string() + "' --duration " +
                            std::to_string(seconds) + " --report '" + report.string() +
                            "' >/dev/null 2>&1";
    if (std::system(cmd.c_str()) != 0) {
      state.SkipWithError("vigil-controller failed");
      return;
    }
    std::ifstream in(report);
    j = nlohmann::json::parse(in, nullptr, false);
    if (j.is_discarded()) {
      state.SkipWithError("unreadable report");
      return;
    }
    state.SetIterationTime(j["wall_s"].get<double>());
  }
  std::filesystem::remove(report);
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
BENCHMARK(BM_ControllerJitter)->Iterations(1)->UseManualTime()->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
