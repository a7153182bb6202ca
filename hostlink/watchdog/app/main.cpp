// vigil-watchdog: the PC-side process (docs/tools/vigil-watchdog.md).
#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <optional>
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

/// The value after option args[i] as a number in [lo, hi] (i moves past it); false after the
/// message when it is missing or not such a number.
bool number_value(const std::vector<std::string>& args, std::size_t& i, double lo, double hi,
                  double& out) {
  const std::string& a = args[i];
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
}

/// --rt-priority N, N in [0, 99].
bool rt_priority_value(const std::vector<std::string>& args, std::size_t& i, int& out) {
  const std::string& a = args[i];
  if (i + 1 >= args.size()) {
    std::fprintf(stderr, "vigil-watchdog: --rt-priority: missing value\n");
    return false;
  }
  const auto p = vigil::parse_int<int>(args[i + 1], 0, 99);
  if (!p) {
    std::fprintf(
        stderr, "vigil-watchdog: %s\n",
        vigil::describe_number_error(a, args[i + 1], p.error(), "an integer in [0, 99]").c_str());
    return false;
  }
  out = *p;
  ++i;
  return true;
}

/// A file name after option args[i] (i moves past it); `allow_empty` false refuses "".
bool file_value(const std::vector<std::string>& args, std::size_t& i, bool allow_empty,
                std::string& out) {
  if (i + 1 >= args.size() || (!allow_empty && args[i + 1].empty())) {
    std::fprintf(stderr, "vigil-watchdog: %s: missing file name\n", args[i].c_str());
    return false;
  }
  out = args[++i];
  return true;
}

/// The runtime's own options (those of the link, then the loop's); the rest go to the
/// monitor. An exit code when main must end now (0 after --help, 2 on a bad option).
std::optional<int> parse_options(const std::vector<std::string>& args,
                                 vigil::watchdog::RuntimeOptions& opt) {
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
    if (a == "-h" || a == "--help") {
      usage();
      return 0;
    } else if (a == "--duration") {
      if (!number_value(args, i, 0.001, 1e7, opt.duration_s)) return 2;
    } else if (a == "--status-interval") {
      if (!number_value(args, i, 0.05, 3600, opt.status_interval_s)) return 2;
    } else if (a == "--heartbeat-period-ms") {
      double ms = 0;
      if (!number_value(args, i, 1, 1000, ms)) return 2;
      opt.link.heartbeat_period_ns = static_cast<std::int64_t>(ms * 1e6);
    } else if (a == "--rt-priority") {
      if (!rt_priority_value(args, i, opt.rt_priority)) return 2;
    } else if (a == "--report") {
      if (!file_value(args, i, false, opt.report_file)) return 2;
    } else if (a == "--events") {
      if (!file_value(args, i, true, opt.events_file)) return 2;
    } else if (a == "--frozen-after-ms") {
      if (!number_value(args, i, 1, 60000, opt.frozen_after_ms)) return 2;
    } else if (a == "--quiet") {
      opt.quiet = true;
    } else {
      opt.monitor_args.push_back(a);
    }
  }
  return std::nullopt;
}

}  // namespace

int main(int argc, char** argv) {
  const std::vector<std::string> args(argv + 1, argv + argc);
  vigil::watchdog::RuntimeOptions opt;
  if (const auto code = parse_options(args, opt)) return *code;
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
