// The vigil-watchdog loop: link in, Monitor on every accepted state, actions out, heartbeats
// at the state rate, a live status line and the JSON report (docs/tools/vigil-watchdog.md).
#pragma once

#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include "vigil/link/watchdog_link.hpp"
#include "vigil/watchdog/monitor.hpp"

namespace vigil::watchdog {

struct RuntimeOptions {
  double duration_s = 0.0;  ///< 0: until SIGINT/SIGTERM
  std::string report_file;  ///< empty: no report
  bool quiet = false;       ///< no live status line (event lines and the summary still print)
  std::string events_file;  ///< empty: event lines only on stderr
  double frozen_after_ms =
      0.0;  ///< frozen-controller alarm; 0: the Monitor's (params), else 3 periods + 50 ms
  double status_interval_s = 0.5;  ///< status line rate limit
  int rt_priority = 70;            ///< SCHED_FIFO priority when permitted; 0: do not ask
  link::WatchdogLinkConfig link{};
  std::vector<std::string> monitor_args;  ///< arguments for make_monitor()
};

/// Exit code when the controller's cell fingerprint is not the watchdog's (docs/cli.md).
inline constexpr int kExitCellMismatch = 4;

/// Runs until the duration has passed or `stop` is set. Returns the exit code (0 = fine).
int run(const RuntimeOptions& options, Monitor& monitor, const std::atomic<bool>& stop);

}  // namespace vigil::watchdog
