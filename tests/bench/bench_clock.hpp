// Thread-CPU clock of the benchmarks: on a shared machine preemption inflates the wall clock's
// tail, the thread's CPU time shows the work itself (about 1 us per reading, a system call).
#pragma once

#include <ctime>

namespace vigil::bench {

inline double thread_cpu_us() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) * 1e6 + static_cast<double>(ts.tv_nsec) * 1e-3;
}

}  // namespace vigil::bench
