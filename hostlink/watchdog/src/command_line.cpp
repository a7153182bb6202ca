// vigil-watchdog's command line and main (command_line.hpp; docs/tools/vigil-watchdog.md).
#include "vigil/watchdog/command_line.hpp"

#include <atomic>
#include <csignal>
#include <cstdio>
#include <string>
#include <vector>

#include "vigil/core/parse_number.hpp"
#include "vigil/link_options/link_options.hpp"
#include "vigil/watchdog/monitor.hpp"

namespace vigil::watchdog {

const char* to_string(OptionError e) noexcept {
  switch (e) {
    case OptionError::BadValue:
      return "bad_value";
  }
  return "invalid";
}

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop.store(true); }

void usage(std::span<RuntimeExtension* const> extensions, const char* program) {
  std::string extra;
  for (const RuntimeExtension* e : extensions) extra += e->help();
  std::printf(
      "usage: %s [OPTIONS]\n"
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
      "%s%s%s"
      "Exit status (docs/cli.md): 0 ok, 1 run-time failure (link, report), 2 bad option or value,\n"
      "3 bad input file (cell, params), 4 the controller runs another cell (fingerprint "
      "mismatch).\n",
      program, wire::link_options_help().c_str(), extra.c_str(), monitor_usage());
}

/// The value after option args[i] as a number in [lo, hi] (i moves past it); false after the
/// message when it is missing or not such a number.
bool number_value(std::span<const std::string> args, std::size_t& i, double lo, double hi,
                  double& out) {
  const std::string& a = args[i];
  char range[80];
  std::snprintf(range, sizeof range, "a number in [%g, %g]", lo, hi);
  if (i + 1 >= args.size()) {
    std::fprintf(stderr, "vigil-watchdog: %s: missing value (expected %s)\n", a.c_str(), range);
    return false;
  }
  const auto r = parse_double(args[i + 1], lo, hi);
  if (!r) {
    std::fprintf(stderr, "vigil-watchdog: %s\n",
                 describe_number_error(a, args[i + 1], r.error(), range).c_str());
    return false;
  }
  out = *r;
  ++i;
  return true;
}

/// --rt-priority N, N in [0, 99].
bool rt_priority_value(std::span<const std::string> args, std::size_t& i, int& out) {
  const std::string& a = args[i];
  if (i + 1 >= args.size()) {
    std::fprintf(stderr, "vigil-watchdog: --rt-priority: missing value\n");
    return false;
  }
  const auto p = parse_int<int>(args[i + 1], 0, 99);
  if (!p) {
    std::fprintf(stderr, "vigil-watchdog: %s\n",
                 describe_number_error(a, args[i + 1], p.error(), "an integer in [0, 99]").c_str());
    return false;
  }
  out = *p;
  ++i;
  return true;
}

/// A file name after option args[i] (i moves past it); `allow_empty` false refuses "".
bool file_value(std::span<const std::string> args, std::size_t& i, bool allow_empty,
                std::string& out) {
  if (i + 1 >= args.size() || (!allow_empty && args[i + 1].empty())) {
    std::fprintf(stderr, "vigil-watchdog: %s: missing file name\n", args[i].c_str());
    return false;
  }
  out = args[++i];
  return true;
}

/// args[i] when the link's or an extension's: how many arguments it used (0: neither), or -1
/// after the message. Without an extension that takes them, the --link-* flags are refused:
/// link impairment is the harness build's (docs/link.md, "Link impairment").
int link_or_extension_option(std::span<const std::string> args, std::size_t i, RuntimeOptions& opt,
                             std::span<RuntimeExtension* const> extensions) {
  auto used = wire::parse_link_option(args, i, opt.link.link);
  if (!used) {
    std::fprintf(stderr, "vigil-watchdog: %s\n", used.error().message.c_str());
    return -1;
  }
  if (*used > 0) return static_cast<int>(*used);
  for (RuntimeExtension* e : extensions) {
    auto n = e->parse(args, i);
    if (!n) {
      std::fprintf(stderr, "vigil-watchdog: %s\n", n.error().message.c_str());
      return -1;
    }
    if (*n > 0) return static_cast<int>(*n);
  }
  if (args[i].rfind("--link-", 0) == 0) {
    std::fprintf(stderr,
                 "vigil-watchdog: %s: link impairment is not in this build (the --link-* flags "
                 "belong to the test harness's vigil-watchdog-impaired, docs/link.md)\n",
                 args[i].c_str());
    return -1;
  }
  return 0;
}

}  // namespace

std::optional<int> parse_options(std::span<const std::string> args, RuntimeOptions& opt,
                                 std::span<RuntimeExtension* const> extensions,
                                 const char* program) {
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    const int used = link_or_extension_option(args, i, opt, extensions);
    if (used < 0) return 2;
    if (used > 0) {
      i += static_cast<std::size_t>(used) - 1;
      continue;
    }
    if (a == "-h" || a == "--help") {
      usage(extensions, program);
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
  for (RuntimeExtension* e : extensions) e->configure(opt);
  return std::nullopt;
}

int watchdog_main(std::span<const std::string> args, std::span<RuntimeExtension* const> extensions,
                  const char* program) {
  RuntimeOptions opt;
  if (const auto code = parse_options(args, opt, extensions, program)) return *code;
  auto monitor = make_monitor(opt.monitor_args);
  if (!monitor) {
    // docs/cli.md: a bad option exits 2, a bad input file (cell, params) 3.
    const bool usage_error = monitor.error().code == MonitorError::BadArgument;
    std::fprintf(stderr, "vigil-watchdog: %s%s\n", monitor.error().message.c_str(),
                 usage_error ? " (see --help)" : "");
    return usage_error ? 2 : 3;
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  return run(opt, **monitor, g_stop);
}

}  // namespace vigil::watchdog
