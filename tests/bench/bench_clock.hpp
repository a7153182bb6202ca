// Clocks and per-sample timing counters of the benchmarks. The thread-CPU clock: on a shared
// machine preemption inflates the wall clock's tail, the thread's CPU time shows the work itself
// (about 1 us per reading, a system call).
#pragma once

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <string>
#include <vector>

namespace vigil::bench {

using Clock = std::chrono::steady_clock;

inline double thread_cpu_us() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e6 + static_cast<double>(ts.tv_nsec) * 1e-3;
}

/// The value at quantile q (0..1, 1 is the largest) of v, which is sorted in place; 0 when empty.
inline double quantile(std::vector<double>& v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
}

/// Per-sample timing -> median / p99 / mean / max counters on the wall clock (`*_us`) and, when
/// given, on the thread-CPU clock (`cpu_*_us`), plus the number of samples as `count_name`.
class Timings {
 public:
  explicit Timings(std::size_t n) {
    t_.reserve(n);
    cpu_.reserve(n);
  }
  void add(Clock::duration d) {
    t_.push_back(std::chrono::duration<double, std::micro>(d).count());
  }
  void add_cpu(double us) { cpu_.push_back(us); }
  void report(benchmark::State& state, const char* count_name = "queries") {
    put(state, t_, "");
    put(state, cpu_, "cpu_");
    if (!t_.empty()) state.counters[count_name] = static_cast<double>(t_.size());
  }

 private:
  static void put(benchmark::State& state, std::vector<double> s, const std::string& prefix) {
    if (s.empty()) return;
    double sum = 0;
    for (double x : s) sum += x;
    state.counters[prefix + "median_us"] = quantile(s, 0.5);
    state.counters[prefix + "p99_us"] = quantile(s, 0.99);
    state.counters[prefix + "mean_us"] = sum / static_cast<double>(s.size());
    state.counters[prefix + "max_us"] = s.back();
  }
  std::vector<double> t_, cpu_;
};

}  // namespace vigil::bench
