// Scenario runs: process orchestration, faults, reports, plots.
#include "vigil/scenario/runner.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

#include <yaml-cpp/yaml.h>

#include "vigil/cell/cell_model.hpp"
#include "vigil/config/yaml_limits.hpp"
#include "vigil/core/text_file.hpp"
#include "vigil/program/template.hpp"
#include "vigil/scenario/plot.hpp"
#include "vigil/scenario/process.hpp"
#include "vigil/text/csv.hpp"

namespace vigil::scenario {

using program::format_number;
using text::CsvTable;
using text::read_csv;

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

bool cancelled(const RunnerOptions& o) { return o.cancel != nullptr && o.cancel->load(); }

void append_security_args(std::vector<std::string>& a, const RunnerOptions& o) {
  if (!o.security_dir.empty()) a.insert(a.end(), {"--security", o.security_dir});
  if (o.insecure) a.push_back("--insecure");
}

void append_link_args(std::vector<std::string>& a, const LinkSettings& l) {
  // "rx:0.95": the value for one direction of the impaired process only (docs/link.md).
  const std::string dir = l.direction == LinkDirection::Both
                              ? std::string()
                              : std::string(to_string(l.direction)) + ":";
  if (l.delay_ms > 0.0) a.insert(a.end(), {"--link-delay-ms", dir + format_number(l.delay_ms)});
  if (l.jitter_ms > 0.0) a.insert(a.end(), {"--link-jitter-ms", dir + format_number(l.jitter_ms)});
  if (l.loss > 0.0) a.insert(a.end(), {"--link-loss", dir + format_number(l.loss)});
  if (l.burst > 1.0) a.insert(a.end(), {"--link-burst", dir + format_number(l.burst)});
  for (const auto& o : l.outages) a.insert(a.end(), {"--link-outage", dir + o});
  if (!l.timeline.empty()) a.insert(a.end(), {"--link-timeline", l.timeline.string()});
  if (l.impaired()) a.insert(a.end(), {"--link-seed", std::to_string(l.seed)});
}

/// A template (program or pendant script) of at most kMaxProgramFileBytes.
Result<std::string, FileErrorInfo> read_template(const std::filesystem::path& p) {
  return read_text_file(p, kMaxProgramFileBytes);
}

void merge_watchdog(WatchdogReport& into, const WatchdogReport& w) {
  if (!w.present) return;
  if (!into.present) {
    into = w;
    return;
  }
  const auto add = [](std::optional<std::uint64_t>& a, const std::optional<std::uint64_t>& b) {
    if (b) a = a.value_or(0) + *b;
  };
  add(into.warnings, w.warnings);
  add(into.speed_requests, w.speed_requests);
  add(into.estops, w.estops);
  add(into.states_received, w.states_received);
  add(into.states_lost, w.states_lost);
  add(into.frozen_alarms, w.frozen_alarms);
  add(into.samples_over_period, w.samples_over_period);
  add(into.budget_exhausted_samples, w.budget_exhausted_samples);
  for (const auto& [k, n] : w.stops_by_cause) into.stops_by_cause[k] += n;
  for (const auto& [k, n] : w.slowdowns_by_cause) into.slowdowns_by_cause[k] += n;
  if (into.first_decision.empty()) into.first_decision = w.first_decision;
  if (w.min_predicted_clearance_mm &&
      (!into.min_predicted_clearance_mm ||
       *w.min_predicted_clearance_mm < *into.min_predicted_clearance_mm))
    into.min_predicted_clearance_mm = w.min_predicted_clearance_mm;
  if (w.query_us_max && (!into.query_us_max || *w.query_us_max > *into.query_us_max))
    into.query_us_max = w.query_us_max;
}

void log_line(const std::filesystem::path& log, const std::string& line) {
  std::ofstream out(log, std::ios::app);
  out << line << '\n';
}

/// commands.txt: a shell script that starts the run's processes again as the runner did (the
/// busy load processes, the watchdog in the background, then the controller, then wait), for
/// `sh commands.txt`. Faults (kill, stop, restart) are listed as comments, not replayed.
void write_commands_script(const std::filesystem::path& file, const std::string& watchdog_cmd,
                           const std::string& controller_cmd, int load = 0) {
  std::ofstream out(file, std::ios::trunc);
  out << "#!/bin/sh\n# This run's processes, as vigil-scenario started them: sh commands.txt\n";
  if (load > 0) {
    out << "# load: " << load << " busy processes (CPU spin, nice 0) beside both executables\n"
        << "load_pids=\"\"\nfor i in $(seq " << load
        << "); do nice -n 0 sh -c 'while :; do :; done' & "
        << "load_pids=\"$load_pids $!\"; done\ntrap 'kill $load_pids' EXIT\n";
  }
  if (!watchdog_cmd.empty()) {
    out << watchdog_cmd << " &\nwatchdog=$!\n" << controller_cmd << "\nwait \"$watchdog\"\n";
  } else {
    out << controller_cmd << "\n";
  }
  out << "# faults (not replayed):\n";
  std::error_code ec;
  std::filesystem::permissions(
      file, std::filesystem::perms::owner_exec | std::filesystem::perms::group_exec,
      std::filesystem::perm_options::add, ec);
}

}  // namespace

std::filesystem::path default_bin_dir() {
  if (const char* env = std::getenv("VIGIL_BIN_DIR"); env != nullptr && *env != '\0') return env;
  std::error_code ec;
  const auto self = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) return self.parent_path();
  return "build/bin";
}

int default_domain_base() {
  if (const char* env = std::getenv("VIGIL_SCENARIO_DOMAIN"); env != nullptr && *env != '\0')
    return std::atoi(env);
  return 100 + static_cast<int>(::getpid() % 60);
}

Result<std::filesystem::path, ScenarioErr> instantiate_input(const Scenario& s,
                                                             const std::filesystem::path& dir) {
  if (s.input == InputKind::Default) return std::filesystem::path{};
  const auto text = read_template(s.input_template);
  if (!text) return ScenarioErr{ScenarioError::FileNotFound, text.error().message};
  auto rendered = program::render_template(*text, s.vars, s.input_template.string());
  if (!rendered) return ScenarioErr{ScenarioError::Template, rendered.error().message};
  std::string ext = s.input_template.extension().string();
  if (ext == ".tmpl" || ext == ".in") ext = s.input_template.stem().extension().string();
  auto out = dir / ((s.input == InputKind::Program ? "program" : "pendant") + ext);
  auto w = write_text_file(out, *rendered);
  if (!w) return w.error();
  return out;
}

Result<std::filesystem::path, ScenarioErr> instantiate_params(const Scenario& s,
                                                              const std::filesystem::path& dir) {
  if (s.initial_joints_deg.empty()) return s.params_file;
  std::filesystem::path base = s.params_file;
  if (base.empty()) {
    std::filesystem::path cell = s.cell_dir;
    if (cell.empty()) {
      cell = cell::reference_cell_dir();
    }
    base = cell / "params.yaml";
  }
  YAML::Node root;
  {
    // The same rule as every executable: the params file must exist, be regular and bounded.
    auto text = config::read_config_file(base);
    if (!text) return ScenarioErr{ScenarioError::FileNotFound, text.error().message};
    if (auto st = config::check_yaml_limits(*text, base.string()); !st) {
      return ScenarioErr{ScenarioError::Parse, st.error().message};
    }
    try {
      root = YAML::Load(*text);
    } catch (const YAML::Exception& e) {
      return ScenarioErr{ScenarioError::Parse,
                         base.string() + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg};
    }
  }
  if (!root.IsMap()) root = YAML::Node(YAML::NodeType::Map);
  YAML::Node joints(YAML::NodeType::Sequence);
  for (double q : s.initial_joints_deg) joints.push_back(q);
  joints.SetStyle(YAML::EmitterStyle::Flow);
  root["controller"]["initial_joints_deg"] = joints;
  YAML::Emitter out;
  out << root;
  const auto file = dir / "params.yaml";
  auto w = write_text_file(file, std::string("# ") + base.string() +
                                     " with the scenario's start pose\n" + out.c_str() + "\n");
  if (!w) return w.error();
  return file;
}

std::vector<std::string> controller_command(const Scenario& s, const RunnerOptions& o,
                                            const std::filesystem::path& dir,
                                            const std::filesystem::path& input,
                                            const std::filesystem::path& params, bool with_watchdog,
                                            int domain) {
  std::vector<std::string> a{(o.bin_dir / "vigil-controller").string()};
  if (!s.cell_dir.empty()) a.insert(a.end(), {"--cell", s.cell_dir.string()});
  if (!params.empty()) a.insert(a.end(), {"--params", params.string()});
  if (s.input == InputKind::Program) a.insert(a.end(), {"--program", input.string()});
  if (s.input == InputKind::Pendant) a.insert(a.end(), {"--pendant", input.string()});
  a.insert(a.end(), {"--duration", format_number(s.duration_s), "--report",
                     (dir / "controller.json").string(), "--trace", (dir / "trace.csv").string()});
  if (with_watchdog) {
    a.insert(a.end(), {"--domain", std::to_string(domain)});
    append_security_args(a, o);
    if (s.link.side != LinkSide::Watchdog) append_link_args(a, s.link);
  } else if (o.baseline_virtual_time) {
    a.push_back("--virtual-time");  // no network, no heartbeat script: supervision off
  } else {
    a.push_back("--no-heartbeat");
  }
  a.insert(a.end(), s.controller_args.begin(), s.controller_args.end());
  return a;
}

const char* watchdog_executable(const Scenario& s) noexcept {
  const bool link_flags =
      std::any_of(s.watchdog_args.begin(), s.watchdog_args.end(),
                  [](const std::string& a) { return a.rfind("--link-", 0) == 0; });
  const bool impaired = (s.link.side != LinkSide::Controller && s.link.impaired()) || link_flags;
  return impaired ? "vigil-watchdog-impaired" : "vigil-watchdog";
}

std::vector<std::string> watchdog_command(const Scenario& s, const RunnerOptions& o,
                                          const std::filesystem::path& dir, int domain,
                                          double duration_s, const std::string& report_name) {
  std::vector<std::string> a{(o.bin_dir / watchdog_executable(s)).string()};
  if (!s.cell_dir.empty()) a.insert(a.end(), {"--cell", s.cell_dir.string()});
  if (!s.params_file.empty()) a.insert(a.end(), {"--params", s.params_file.string()});
  a.insert(a.end(), {"--domain", std::to_string(domain), "--duration", format_number(duration_s),
                     "--report", (dir / (report_name + ".json")).string(), "--quiet", "--trace",
                     (dir / (report_name + "-trace.csv")).string(), "--events",
                     (dir / (report_name + "-events.txt")).string()});
  append_security_args(a, o);
  if (s.link.side != LinkSide::Controller) append_link_args(a, s.link);
  a.insert(a.end(), s.watchdog_args.begin(), s.watchdog_args.end());
  return a;
}

/// Empty when `exe` exists, else why the run cannot start (the harness watchdog is built, never
/// installed: a package's vigil-scenario runs only scenarios that leave the watchdog's link alone).
std::string missing_executable(const std::string& exe) {
  std::error_code ec;
  if (std::filesystem::exists(exe, ec)) return {};
  std::string why = exe + ": not found";
  if (exe.ends_with("vigil-watchdog-impaired")) {
    why +=
        " (the run impairs the watchdog's link: vigil-watchdog-impaired is a harness "
        "executable of the build tree, not installed; docs/link.md)";
  }
  return why;
}

/// Report/trace file stem of the index-th watchdog of a run (a restart fault starts a second).
std::string watchdog_name(int index) {
  return index == 1 ? std::string("watchdog") : "watchdog-" + std::to_string(index);
}

/// A clean run folder with the rendered input and parameter files; false (r.failure) if not.
bool prepare_run(const Scenario& s, const std::filesystem::path& dir, RunOutcome& r,
                 std::filesystem::path& input, std::filesystem::path& params) {
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
  std::filesystem::create_directories(dir, ec);
  auto in = instantiate_input(s, dir);
  if (!in) {
    r.failure = in.error().message;
    return false;
  }
  auto pa = instantiate_params(s, dir);
  if (!pa) {
    r.failure = pa.error().message;
    return false;
  }
  input = *in;
  params = *pa;
  return true;
}

/// The controller's report and exit code into r (the first failure is kept).
void read_controller_outcome(const std::filesystem::path& dir, RunOutcome& r) {
  auto rep = read_controller_report(dir / "controller.json");
  if (!rep) {
    if (r.failure.empty()) r.failure = rep.error().message;
    return;
  }
  r.controller = *rep;
  if (r.failure.empty() && r.controller_exit != 0)
    r.failure = "controller exited with " + std::to_string(r.controller_exit) + " (see " +
                (dir / "controller.log").string() + ")";
  if (r.failure.empty() && !r.controller.present) r.failure = "controller wrote no report";
}

RunOutcome run_without_watchdog(const Scenario& s, const RunnerOptions& o,
                                const std::filesystem::path& dir) {
  RunOutcome r;
  r.with_watchdog = false;
  r.dir = dir;
  const auto t0 = Clock::now();
  std::filesystem::path input, params;
  if (!prepare_run(s, dir, r, input, params)) return r;
  const auto cmd = controller_command(s, o, dir, input, params, false, 0);
  write_commands_script(dir / "commands.txt", "", command_line(cmd));
  auto p = Process::spawn(cmd, dir / "controller.log");
  if (!p) {
    r.failure = p.error().message;
    return r;
  }
  const double limit =
      (o.baseline_virtual_time ? s.duration_s * 0.5 + 30.0 : s.duration_s) + o.slack_s;
  while (!p->wait_for(0.05)) {
    if (cancelled(o) || seconds_since(t0) > limit) break;
  }
  if (p->running()) {
    p->kill_and_reap();
    r.failure = cancelled(o)
                    ? "cancelled"
                    : "controller did not finish within " + format_number(limit) + " s (killed)";
  }
  r.controller_exit = p->exit_code();
  r.wall_s = seconds_since(t0);
  read_controller_outcome(dir, r);
  r.ran = r.failure.empty();
  return r;
}

namespace {

/// What a fault of a run with the watchdog acts on: the controller, the current watchdog (a
/// restart replaces it, keeping the old one to reap) and how to start the next one.
struct FaultTargets {
  const Scenario& s;
  const RunnerOptions& o;
  const std::filesystem::path& dir;
  int domain;
  double wd_duration;  ///< the first watchdog's --duration, s
  int& wd_index;       ///< number of the current watchdog (1 = the first)
  Process& ctl;
  Process& wd;
  std::vector<Process>& old_watchdogs;
};

/// Injects fault f, due at t s of the controller's run, and logs it.
void apply_fault(const Fault& f, double t, FaultTargets& x) {
  if (f.target == FaultTarget::Controller) {
    x.ctl.signal(f.kind == FaultKind::Stop ? SIGSTOP : SIGCONT);  // only stop/cont (scenario.cpp)
    log_line(x.dir / "faults.txt", format_number(t) + " " + to_string(f.kind) + " controller");
    log_line(x.dir / "commands.txt",
             "#   " + format_number(t) + " s: " + to_string(f.kind) + " the controller");
    return;
  }
  switch (f.kind) {
    case FaultKind::Kill:
      x.wd.signal(SIGKILL);
      break;
    case FaultKind::Stop:
      x.wd.signal(SIGSTOP);
      break;
    case FaultKind::Cont:
      x.wd.signal(SIGCONT);
      break;
    case FaultKind::Restart: {
      x.old_watchdogs.push_back(std::move(x.wd));
      x.old_watchdogs.back().kill_and_reap();
      ++x.wd_index;
      const auto rcmd = watchdog_command(x.s, x.o, x.dir, x.domain, x.wd_duration - f.at_s,
                                         watchdog_name(x.wd_index));
      log_line(x.dir / "commands.txt",
               "#   " + format_number(f.at_s) + " s: restart: " + command_line(rcmd));
      auto nw = Process::spawn(rcmd, x.dir / "watchdog.log");
      if (nw) x.wd = std::move(*nw);
      break;
    }
  }
  log_line(x.dir / "faults.txt", format_number(t) + " " + to_string(f.kind));
  if (f.kind != FaultKind::Restart) {
    log_line(x.dir / "commands.txt",
             "#   " + format_number(t) + " s: " + to_string(f.kind) + " the watchdog");
  }
}

/// The controller's report and the reports of watchdogs 1..wd_count; a watchdog that failed
/// (or wrote nothing) without a fault meant to kill it is the run's failure.
void read_run_reports(const Scenario& s, const std::filesystem::path& dir, int wd_count,
                      RunOutcome& r) {
  read_controller_outcome(dir, r);
  for (int i = 1; i <= wd_count; ++i) {
    auto w = read_watchdog_report(dir / (watchdog_name(i) + ".json"));
    if (w)
      merge_watchdog(r.watchdog, *w);
    else if (r.failure.empty())
      r.failure = w.error().message;
  }
  const bool killed_on_purpose = std::any_of(s.faults.begin(), s.faults.end(), [](const Fault& f) {
    return f.target == FaultTarget::Watchdog;
  });
  if (r.failure.empty() && !killed_on_purpose && r.watchdog_exit != 0 &&
      r.watchdog_exit != 128 + SIGINT)
    r.failure = "watchdog exited with " + std::to_string(r.watchdog_exit) + " (see " +
                (dir / "watchdog.log").string() + ")";
  if (r.failure.empty() && !r.watchdog.present && !killed_on_purpose)
    r.failure = "watchdog wrote no report";
}

}  // namespace

RunOutcome run_with_watchdog(const Scenario& s, const RunnerOptions& o,
                             const std::filesystem::path& dir, int domain) {
  RunOutcome r;
  r.with_watchdog = true;
  r.dir = dir;
  const auto t0 = Clock::now();
  std::filesystem::path input, params;
  if (!prepare_run(s, dir, r, input, params)) return r;
  // The watchdog outlives the controller (grace) so that the end of the run is not a heartbeat
  // loss.
  const double wd_duration = s.duration_s + o.watchdog_grace_s + 2.0;
  int wd_index = 1;
  const auto wcmd = watchdog_command(s, o, dir, domain, wd_duration, watchdog_name(wd_index));
  if (r.failure = missing_executable(wcmd.front()); !r.failure.empty()) return r;
  const auto ccmd = controller_command(s, o, dir, input, params, true, domain);
  const int load_n = std::max(s.load, o.load);
  write_commands_script(dir / "commands.txt", command_line(wcmd), command_line(ccmd), load_n);
  // The load runs beside both executables for the whole run and is reaped with it.
  auto load = BusyLoad::start(load_n);
  if (!load) {
    r.failure = load.error().message;
    return r;
  }
  r.load_processes = static_cast<int>(load->size());
  if (load_n > 0) {
    std::string pids;
    for (const pid_t p : load->pids()) pids += " " + std::to_string(p);
    log_line(dir / "commands.txt", "# load processes (this run's pids):" + pids);
  }
  auto wd = Process::spawn(wcmd, dir / "watchdog.log");
  if (!wd) {
    r.failure = wd.error().message;
    return r;
  }
  std::vector<Process> old_watchdogs;
  auto ctl = Process::spawn(ccmd, dir / "controller.log");
  if (!ctl) {
    r.failure = ctl.error().message;
    return r;  // wd is killed by its destructor
  }
  FaultTargets targets{s, o, dir, domain, wd_duration, wd_index, *ctl, *wd, old_watchdogs};
  const auto c0 = Clock::now();
  std::size_t next_fault = 0;
  const double limit = s.duration_s + o.slack_s;
  while (ctl->running()) {
    const double t = seconds_since(c0);
    while (next_fault < s.faults.size() && s.faults[next_fault].at_s <= t)
      apply_fault(s.faults[next_fault++], t, targets);
    if (cancelled(o)) {
      r.failure = "cancelled";
      break;
    }
    if (t > limit) {
      r.failure = "controller did not finish within " + format_number(limit) + " s (killed)";
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  if (ctl->running()) ctl->kill_and_reap();
  r.controller_exit = ctl->exit_code();
  // Let the watchdog end on its own terms (SIGINT: clean shutdown, report written).
  wd->signal(SIGCONT);
  wd->signal(SIGINT);
  if (!wd->wait_for(o.watchdog_grace_s + 2.0)) {
    wd->kill_and_reap();
    if (r.failure.empty()) r.failure = "watchdog did not exit after SIGINT (killed)";
  }
  r.watchdog_exit = wd->exit_code();
  load->stop();
  r.wall_s = seconds_since(t0);
  read_run_reports(s, dir, wd_index, r);
  r.ran = r.failure.empty();
  return r;
}

void read_trace_facts(RunOutcome& run) {
  std::error_code ec;
  if (auto events = read_text_file(run.dir / "watchdog-events.txt", kMaxProgramFileBytes); events) {
    std::uint64_t resumed = 0;
    std::istringstream lines(*events);
    for (std::string line; std::getline(lines, line);)
      if (line.find(" resumed new state seq ") != std::string::npos) ++resumed;
    run.frozen_resumed = resumed;
  }
  if (!std::filesystem::is_regular_file(run.dir / "trace.csv", ec)) return;
  auto t = read_csv(run.dir / "trace.csv");
  if (!t) return;
  const int mc = t->column({"moving"}),
            ec2 = t->column({"monitor_eff_pct", "monitor_speed_eff_pct"});
  if (mc < 0 || ec2 < 0) return;
  const auto moving = t->numbers(mc), eff = t->numbers(ec2);
  double m = 100.0;
  for (std::size_t i = 0; i < moving.size(); ++i)
    if (moving[i] > 0.5 && std::isfinite(eff[i])) m = std::min(m, eff[i]);
  run.monitor_speed_min_moving = m;
}

std::filesystem::path write_plot(const Scenario& s, RunOutcome& run, const std::string& verdict) {
  std::error_code ec;
  const auto trace = run.dir / "trace.csv";
  if (!std::filesystem::is_regular_file(trace, ec)) return {};
  auto ct = read_csv(trace);
  if (!ct) {
    log_line(run.dir / "plot-error.txt", ct.error().message);
    return {};
  }
  Result<CsvTable, text::CsvErr> wt = text::CsvErr{text::CsvError::FileNotFound, ""};
  if (run.with_watchdog && std::filesystem::is_regular_file(run.dir / "watchdog-trace.csv", ec))
    wt = read_csv(run.dir / "watchdog-trace.csv");
  auto data = plot_data_from_traces(*ct, wt ? &*wt : nullptr);
  if (!data) {
    log_line(run.dir / "plot-error.txt", data.error().message);
    return {};
  }
  // The closest pairs relative to their thresholds (a plot without them still shows the minimum).
  if (auto st = add_pair_series(*ct, s.cell_dir, s.params_file, 2, *data); !st)
    log_line(run.dir / "plot-error.txt", st.error().message);
  run.closest_relative = closest_relative(data->pairs);
  data->title =
      s.name + (run.with_watchdog ? "  (with watchdog)" : "  (without watchdog)") + "  " + verdict;
  std::ostringstream sub;
  sub << (s.input == InputKind::Pendant ? "pendant " : "program ") << s.speed_label << " "
      << format_number(s.speed_pct) << " %, link " << s.link_label;
  if (run.controller.contacts) sub << ", contacts " << *run.controller.contacts;
  if (run.controller.min_true_clearance_mm)
    sub << ", min true clearance "
        << format_number(std::round(*run.controller.min_true_clearance_mm * 10) / 10) << " mm";
  if (!run.controller.min_true_clearance_pair.empty())
    sub << " (" << run.controller.min_true_clearance_pair << ")";
  if (run.with_watchdog && run.watchdog.estops) sub << ", e-stops " << *run.watchdog.estops;
  data->subtitle = sub.str();
  if (run.with_watchdog)
    for (const auto& f : s.faults)
      data->events.emplace_back(f.at_s, std::string(to_string(f.target)) + " " + to_string(f.kind));
  auto out = run.dir / "plot.svg";
  if (!write_text_file(out, render_svg(*data))) return {};
  run.plot = out;
  return out;
}

std::vector<ScenarioResult> run_battery(const std::vector<Scenario>& scenarios,
                                        const RunnerOptions& o, const BatteryOptions& b) {
  std::vector<ScenarioResult> results;
  std::map<std::string, RunOutcome> baselines;
  int run_index = 0;
  for (std::size_t i = 0; i < scenarios.size(); ++i) {
    if (cancelled(o)) break;
    const Scenario& s = scenarios[i];
    ScenarioResult res;
    res.scenario = s;
    const auto dir = o.out_dir / s.name;
    if (b.without_watchdog) {
      const std::string key = s.baseline_key() + "|" + format_number(s.speed_pct);
      auto it = baselines.find(key);
      if (it == baselines.end()) {
        RunOutcome base = run_without_watchdog(s, o, dir / "without");
        write_plot(s, base,
                   base.ran ? (base.controller.contacts.value_or(0) > 0 ? "CONTACT" : "no contact")
                            : "ERROR");
        it = baselines.emplace(key, std::move(base)).first;
      }
      res.without = it->second;
      res.has_without = true;
    }
    if (b.with_watchdog && !cancelled(o)) {
      const int domain = o.domain_base + (run_index++ % std::max(1, o.domain_count));
      res.with = run_with_watchdog(s, o, dir / "with", domain);
      read_trace_facts(res.with);
      res.has_with = true;
    }
    res.judgement =
        judge(s, res.has_with ? &res.with : nullptr, res.has_without ? &res.without : nullptr);
    if (res.has_with) write_plot(s, res.with, to_string(res.judgement.verdict));
    if (b.on_result) b.on_result(res, i, scenarios.size());
    results.push_back(std::move(res));
  }
  return results;
}

}  // namespace vigil::scenario
