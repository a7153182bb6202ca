// vigil-watchdog: the PC-side process (docs/tools/vigil-watchdog.md).
#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "vigil/core/parse_number.hpp"
#include "vigil/link_options/link_options.hpp"
#include "vigil/watchdog/monitor.hpp"
#include "vigil/watchdog/runtime.hpp"

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop.store(true); }

void usage() {
  std::printf(
      "usage: vigil-watchdog [OPTIONS]\n"
      "  --duration S               stop S seconds after start (CLOCK_MONOTONIC, as the\n"
      "                             controller's --duration in real time; default: until "
      "SIGINT/SIGTERM)\n"
      "  --report FILE              write the JSON report at exit\n"
      "  --quiet                    no live status line (event lines and the exit summary still "
      "print)\n"
      "  --events FILE              also write the event lines (one per decision change) to FILE\n"
      "  --frozen-after-ms MS       frozen-controller alarm after MS without a new state\n"
      "                             (default: params watchdog.frozen_after_ms, 3 periods + 50 ms)\n"
      "  --status-interval S        status line period (default 0.5)\n"
      "  --heartbeat-period-ms MS   heartbeat period, = the state period (default 32)\n"
      "  --rt-priority N            SCHED_FIFO priority when permitted (default 70; 0: do not "
      "ask)\n"
      "%s%s"
      "Exit status (docs/cli.md): 0 ok, 1 run-time failure (link, report), 2 bad option or value,\n"
      "3 bad input file (cell, params), 4 the controller runs another cell (fingerprint "
      "mismatch).\n",
      vigil::wire::link_options_help().c_str(), vigil::watchdog::monitor_usage());
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  vigil::watchdog::RuntimeOptions opt;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    std::string err;
    const int used = vigil::wire::parse_link_option(args, i, opt.link.link, err);
    if (used < 0) {
      std::fprintf(stderr, "vigil-watchdog: %s\n", err.c_str());
      return 2;
    }
    if (used > 0) {
      i += static_cast<std::size_t>(used) - 1;
      continue;
    }
    const auto value = [&](double lo, double hi, double& out) {
      char range[80];
      std::snprintf(range, sizeof range, "a number in [%g, %g]", lo, hi);
      if (i + 1 >= args.size()) {
        std::fprintf(stderr, "vigil-watchdog: %s: missing value (expected %s)\n", a.c_str(), range);
        return false;
      }
      const auto r = vigil::parse_double(args[i + 1], lo, hi);
      if (!r) {
        std::fprintf(stderr, "vigil-watchdog: %s\n",
                     vigil::describe_number_error(a, args[i + 1], r.error(), range).c_str());
        return false;
      }
      out = *r;
      ++i;
      return true;
    };
    if (a == "-h" || a == "--help") {
      usage();
      return 0;
    } else if (a == "--duration") {
      if (!value(0.001, 1e7, opt.duration_s)) return 2;
    } else if (a == "--status-interval") {
      if (!value(0.05, 3600, opt.status_interval_s)) return 2;
    } else if (a == "--heartbeat-period-ms") {
      double ms = 0;
      if (!value(1, 1000, ms)) return 2;
      opt.link.heartbeat_period_ns = static_cast<std::int64_t>(ms * 1e6);
    } else if (a == "--rt-priority") {
      if (i + 1 >= args.size()) {
        std::fprintf(stderr, "vigil-watchdog: --rt-priority: missing value\n");
        return 2;
      }
      const auto p = vigil::parse_int<int>(args[i + 1], 0, 99);
      if (!p) {
        std::fprintf(
            stderr, "vigil-watchdog: %s\n",
            vigil::describe_number_error(a, args[i + 1], p.error(), "an integer in [0, 99]")
                .c_str());
        return 2;
      }
      opt.rt_priority = *p;
      ++i;
    } else if (a == "--report") {
      if (i + 1 >= args.size() || args[i + 1].empty()) {
        std::fprintf(stderr, "vigil-watchdog: --report: missing file name\n");
        return 2;
      }
      opt.report_file = args[++i];
    } else if (a == "--events") {
      if (i + 1 >= args.size()) {
        std::fprintf(stderr, "vigil-watchdog: --events: missing file name\n");
        return 2;
      }
      opt.events_file = args[++i];
    } else if (a == "--frozen-after-ms") {
      if (!value(1, 60000, opt.frozen_after_ms)) return 2;
    } else if (a == "--quiet") {
      opt.quiet = true;
    } else {
      opt.monitor_args.push_back(a);
    }
  }
  auto monitor = vigil::watchdog::make_monitor(opt.monitor_args);
  if (!monitor) {
    // docs/cli.md: a bad option exits 2, a bad input file (cell, params) 3.
    const bool usage_error = monitor.error().code == vigil::watchdog::MonitorError::BadArgument;
    std::fprintf(stderr, "vigil-watchdog: %s%s\n", monitor.error().message.c_str(),
                 usage_error ? " (see --help)" : "");
    return usage_error ? 2 : 3;
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  return vigil::watchdog::run(opt, **monitor, g_stop);
}
