// vigil-scenario: run one safety scenario or the whole battery and print verdicts.
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <string>
#include <vector>

#include "vigil/core/parse_number.hpp"
#include "vigil/scenario/plot.hpp"
#include "vigil/scenario/runner.hpp"
#include "vigil/scenario/scenario.hpp"

namespace {

using namespace vigil::scenario;

std::atomic<bool> g_cancel{false};

void on_signal(int) { g_cancel.store(true); }

int usage(int code) {
  std::fprintf(
      code == 0 ? stdout : stderr,
      "usage: vigil-scenario run NAME|FILE [--no-watchdog] [--no-baseline] [--out DIR] [options]\n"
      "       vigil-scenario battery [--json FILE] [--md FILE] [--html FILE] [--out DIR] [--filter "
      "PATTERN]\n"
      "                              [options]\n"
      "       vigil-scenario list [--filter PATTERN] [--dir DIR]\n"
      "options: --dir DIR (scenario folder, default %s)\n"
      "         --bin DIR (vigil-controller/vigil-watchdog, default: beside this executable)\n"
      "         --domain N (first DDS domain; runs count up from it)\n"
      "         --security DIR | --insecure (DDS Security of both processes, docs/security.md)\n"
      "         --load N (at least N busy processes beside both executables in every run with\n"
      "                   the watchdog; a scenario's 'load:' may ask for more; 0..16)\n"
      "NAME is a scenario file stem, an expanded name (base.speed.link) or a glob.\n"
      "--json FILE / --md FILE: the summary (default OUT/summary.json, OUT/summary.md); '-': "
      "stdout.\n"
      "--html FILE: the summary as one page, sortable and filterable, linking each run's plots\n"
      "             (default OUT/summary.html).\n"
      "Exit status (docs/cli.md): 0 every verdict PASS, 1 a verdict is not PASS, 2 bad option or\n"
      "value, 3 bad scenario file, 130 interrupted.\n",
      default_battery_dir().c_str());
  return code;
}

/// A bad option or value: one line on stderr, exit 2 (docs/cli.md).
int usage_error(const std::string& msg) {
  std::fprintf(stderr, "vigil-scenario: %s (see vigil-scenario --help)\n", msg.c_str());
  return 2;
}

struct Args {
  std::string cmd, target, json, md, html, filter;
  std::filesystem::path out, dir, bin;
  int domain = -1;
  int load = 0;
  bool no_watchdog = false, no_baseline = false;
  std::string security_dir;  // passed through to both processes
  bool insecure = false;
};

bool parse(int argc, char** argv, Args& a, std::string& err) {
  if (argc < 2) {
    err = "missing command";
    return false;
  }
  a.cmd = argv[1];
  for (int i = 2; i < argc; ++i) {
    const std::string s = argv[i];
    const auto value = [&](std::string& out) {
      if (i + 1 >= argc) {
        err = s + " needs a value";
        return false;
      }
      out = argv[++i];
      return true;
    };
    std::string v;
    if (s == "--no-watchdog")
      a.no_watchdog = true;
    else if (s == "--no-baseline")
      a.no_baseline = true;
    else if (s == "--json") {
      if (!value(a.json)) return false;
    } else if (s == "--md") {
      if (!value(a.md)) return false;
    } else if (s == "--html") {
      if (!value(a.html)) return false;
    } else if (s == "--filter") {
      if (!value(a.filter)) return false;
    } else if (s == "--out") {
      if (!value(v)) return false;
      a.out = v;
    } else if (s == "--dir") {
      if (!value(v)) return false;
      a.dir = v;
    } else if (s == "--bin") {
      if (!value(v)) return false;
      a.bin = v;
    } else if (s == "--security") {
      if (!value(a.security_dir)) return false;
    } else if (s == "--insecure")
      a.insecure = true;
    else if (s == "--domain") {
      if (!value(v)) return false;
      const auto d = vigil::parse_int<int>(v, 0, 200);
      if (!d) {
        err = vigil::describe_number_error("--domain", v, d.error(),
                                           "a first DDS domain id in 0..200");
        return false;
      }
      a.domain = *d;
    } else if (s == "--load") {
      if (!value(v)) return false;
      const auto n = vigil::parse_int<int>(v, 0, vigil::kMaxLoadProcesses);
      if (!n) {
        err = vigil::describe_number_error("--load", v, n.error(),
                                           "a number of busy processes in 0..16");
        return false;
      }
      a.load = *n;
    } else if (s == "-h" || s == "--help") {
      a.cmd = "help";
    } else if (!s.empty() && s[0] == '-') {
      err = "unknown option '" + s + "'";
      return false;
    } else if (a.target.empty()) {
      a.target = s;
    } else {
      err = "unexpected argument '" + s + "'";
      return false;
    }
  }
  return true;
}

std::string joined(int argc, char** argv) {
  std::string s = "vigil-scenario";
  for (int i = 1; i < argc; ++i) s += std::string(" ") + argv[i];
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  std::string err;
  if (!parse(argc, argv, a, err)) return usage_error(err);
  if (a.cmd == "help" || a.cmd == "-h" || a.cmd == "--help") return usage(0);
  if (a.cmd != "run" && a.cmd != "battery" && a.cmd != "list")
    return usage_error("unknown command '" + a.cmd + "'");
  const std::filesystem::path dir = a.dir.empty() ? default_battery_dir() : a.dir;

  vigil::Result<std::vector<Scenario>, ScenarioErr> loaded = ScenarioErr{};
  if (a.cmd == "run") {
    if (a.target.empty()) return usage_error("run: give a scenario NAME or FILE");
    loaded = resolve(a.target, dir);
  } else {
    loaded = a.target.empty() ? load_battery(dir) : resolve(a.target, dir);
  }
  if (!loaded) {
    std::fprintf(stderr, "vigil-scenario: %s: %s\n", to_string(loaded.error().code),
                 loaded.error().message.c_str());
    return 3;
  }
  std::vector<Scenario> scenarios;
  for (auto& s : *loaded)
    if (a.filter.empty() || glob_match(a.filter, s.name)) scenarios.push_back(std::move(s));
  if (scenarios.empty()) {
    std::fprintf(stderr, "vigil-scenario: no scenario matches '%s'\n", a.filter.c_str());
    return 1;
  }
  if (a.cmd == "list") {
    for (const auto& s : scenarios)
      std::printf("%-48s danger=%-5s %s %5.1f%%  link=%s%s%s\n", s.name.c_str(),
                  s.danger ? "true" : "false",
                  s.input == InputKind::Pendant ? "pendant" : "program", s.speed_pct,
                  s.link_label.c_str(), s.faults.empty() ? "" : "  (faults)",
                  s.load > 0 ? ("  load=" + std::to_string(s.load)).c_str() : "");
    std::printf("%zu scenarios\n", scenarios.size());
    return 0;
  }

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::signal(SIGPIPE, SIG_IGN);

  RunnerOptions o;
  o.security_dir = a.security_dir;
  o.insecure = a.insecure;
  o.load = a.load;
  if (a.insecure) {
    std::fprintf(stderr,
                 "vigil-scenario: WARNING: --insecure: both processes run without DDS Security "
                 "(docs/security.md); their reports say so\n");
  }
  o.bin_dir = a.bin.empty() ? default_bin_dir() : a.bin;
  o.out_dir = a.out.empty() ? std::filesystem::current_path() / "out" / "scenarios" : a.out;
  o.domain_base = a.domain >= 0 ? a.domain : default_domain_base();
  o.cancel = &g_cancel;
  BatteryOptions b;
  b.with_watchdog = !a.no_watchdog;
  b.without_watchdog = !a.no_baseline;
  if (!b.with_watchdog && !b.without_watchdog) {
    return usage_error("--no-watchdog and --no-baseline leave nothing to run");
  }
  b.on_result = [](const ScenarioResult& r, std::size_t i, std::size_t n) {
    std::printf("[%zu/%zu] %s\n", i + 1, n, verdict_line(r).c_str());
    if (r.has_with && !r.with.plot.empty())
      std::printf("    plot: %s\n", r.with.plot.c_str());
    else if (r.has_without && !r.without.plot.empty())
      std::printf("    plot: %s\n", r.without.plot.c_str());
    std::fflush(stdout);
  };
  std::printf("vigil-scenario: %zu scenario(s) from %s, output in %s\n", scenarios.size(),
              dir.c_str(), o.out_dir.c_str());
  std::fflush(stdout);
  const auto t0 = std::chrono::steady_clock::now();
  const auto results = run_battery(scenarios, o, b);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  const std::string command = joined(argc, argv);
  const std::string md = summary_markdown(results, wall, command);
  if (a.cmd == "battery" || results.size() > 1) std::printf("\n%s", md.c_str());
  const auto md_file = a.md.empty() ? o.out_dir / "summary.md" : std::filesystem::path(a.md);
  const auto json_file =
      a.json.empty() ? o.out_dir / "summary.json" : std::filesystem::path(a.json);
  // '-' writes to stdout (docs/cli.md, "--json FILE").
  const auto emit = [](const std::filesystem::path& f, const std::string& text) {
    if (f == "-") {
      std::fputs(text.c_str(), stdout);
    } else if (auto w = write_text_file(f, text); !w) {
      std::fprintf(stderr, "vigil-scenario: %s\n", w.error().message.c_str());
    }
  };
  emit(md_file, md);
  const nlohmann::json summary = summary_json(results, wall, command);
  emit(json_file, summary.dump(2) + "\n");
  const auto html_file =
      a.html.empty() ? o.out_dir / "summary.html" : std::filesystem::path(a.html);
  emit(html_file, summary_html(summary, html_file == "-" ? o.out_dir / "summary.html" : html_file));
  std::printf("summary: %s, %s, %s (%.1f s)\n", md_file.c_str(), json_file.c_str(),
              html_file.c_str(), wall);
  if (g_cancel.load()) return 130;
  bool ok = results.size() == scenarios.size();
  for (const auto& r : results) ok = ok && r.judgement.verdict == Verdict::Pass;
  return ok ? 0 : 1;
}
