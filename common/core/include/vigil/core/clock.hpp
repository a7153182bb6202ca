// The one read of the monotonic clock, in nanoseconds (the time base of the loop, the link and
// the ground truth; the same clock the watchdog's --duration counts in).
#pragma once

#include <time.h>

#include <cstdint>

namespace vigil {

/// CLOCK_MONOTONIC now, ns. A vDSO call (no system call), so the loop may use it every cycle.
[[nodiscard]] inline std::int64_t monotonic_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000LL + ts.tv_nsec;
}

}  // namespace vigil
