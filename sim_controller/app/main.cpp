// vigil-controller: the emulated robot controller process (docs/controller.md).
#include <signal.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "vigil/cell/cell_model.hpp"
#include "vigil/cell/fingerprint.hpp"
#include "vigil/firmware/controller.hpp"
#include "vigil/harness/alloc_counter.hpp"
#include "vigil/params/controller_params.hpp"
#include "vigil/program/program.hpp"
#include "vigil/servo/servo_model.hpp"
#include "vigil/sim/dds_host_link.hpp"
#include "vigil/sim/firmware_core.hpp"
#include "vigil/sim/ground_truth.hpp"
#include "vigil/sim/heartbeat_script.hpp"
#include "vigil/sim/loop.hpp"
#include "vigil/sim/options.hpp"
#include "vigil/sim/pendant.hpp"
#include "vigil/sim/report.hpp"
#include "vigil/sim/trace.hpp"

namespace {

using namespace vigil;
using namespace vigil::sim;
using namespace vigil::program;

std::atomic<bool> g_stop{false};

extern "C" void on_signal(int) { g_stop.store(true); }

/// Why the controller stops before or after its run (exit status, docs/cli.md).
enum class RunError : std::uint8_t {
  BadInput,  ///< a cell, params, program, pendant or heartbeat script is wrong: exit 3
  RunTime,   ///< the link, trace, report, or the firmware refused something: exit 1
};
using Failure = Error<RunError>;

constexpr int kExitCommandLine = 2;

int exit_code(RunError e) { return e == RunError::BadInput ? 3 : 1; }

int fail(const std::string& msg, int code) {
  std::fprintf(stderr, "vigil-controller: %s\n", msg.c_str());
  return code;
}

int fail(const Failure& f) { return fail(f.message, exit_code(f.code)); }

Failure bad_input(std::string message) { return {RunError::BadInput, std::move(message)}; }
Failure run_time(std::string message) { return {RunError::RunTime, std::move(message)}; }

void install_signal_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: the sleep returns EINTR and the loop checks the flag
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

/// The cell and its parameters, checked before anything runs.
struct CellInputs {
  std::filesystem::path cell_dir;
  std::filesystem::path params_file;
  cell::CellModel cell;
  cell::CellFingerprint fingerprint;
  vigil::params::ControllerParams params;
};

/// What the run follows: program, pendant script, heartbeat script.
struct Scripts {
  std::filesystem::path program_file;
  Program program;
  PendantScript pendant;
  HeartbeatScript heartbeat;
};

/// The host link chosen for the run and whether it delivers heartbeats.
struct LinkChoice {
  std::unique_ptr<HostLink> link;
  bool heartbeats = false;
};

Result<CellInputs, Failure> load_cell_inputs(const Options& opt) {
  CellInputs in;
  in.cell_dir = opt.cell_dir.empty() ? cell::reference_cell_dir() : opt.cell_dir;
  auto cell_r = cell::load_cell(in.cell_dir);
  if (!cell_r.ok()) return bad_input("cell: " + cell_r.error().message);
  in.cell = std::move(cell_r).value();
  in.params_file =
      opt.params_file.empty() ? vigil::params::default_params_file(in.cell_dir) : opt.params_file;
  // A cell folder without params.yaml is an error, as in vigil-watchdog and vigil-check:
  // built-in defaults would run without the cell's native obstacles (docs/params.md).
  auto params_r = vigil::params::load_controller_params(in.params_file, in.cell);
  if (!params_r.ok()) return bad_input("params: " + params_r.error().message);
  // What the watchdog checks before it heartbeats (docs/cell.md, "Cell fingerprint").
  auto fingerprint = cell::cell_fingerprint(in.cell, in.params_file);
  if (!fingerprint.ok()) return bad_input("cell fingerprint: " + fingerprint.error().message);
  in.fingerprint = std::move(fingerprint).value();
  std::fprintf(stderr, "vigil-controller: cell %s (fingerprint %s), params %s\n",
               in.cell_dir.string().c_str(), in.fingerprint.short_hex().c_str(),
               in.params_file.string().c_str());
  in.params = std::move(params_r).value();
  return in;
}

Result<Scripts, Failure> load_scripts(const Options& opt, const CellInputs& in) {
  Scripts s;
  const firmware::ControllerConfig& cfg = in.params.controller;
  s.program_file = opt.program_file;
  if (s.program_file.empty() && opt.pendant_file.empty())
    s.program_file = in.cell_dir / "programs" / "default.prg";
  if (!s.program_file.empty()) {
    auto p = parse_program(s.program_file, program_context(cfg));
    if (!p.ok()) return bad_input("program: " + p.error().message);
    s.program = std::move(p).value();
  }
  if (!opt.pendant_file.empty()) {
    auto p = parse_pendant(opt.pendant_file, cfg.dof);
    if (!p.ok()) return bad_input("pendant: " + p.error().message);
    s.pendant = std::move(p).value();
  }
  if (!opt.heartbeat_script.empty()) {
    auto h = parse_heartbeat_script(opt.heartbeat_script);
    if (!h.ok()) return bad_input("heartbeat script: " + h.error().message);
    s.heartbeat = std::move(h).value();
  }
  return s;
}

/// An extension's link (DDS), else the heartbeat script, else nothing.
Result<LinkChoice, Failure> choose_link(const Options& opt, const CellInputs& in,
                                        const Scripts& scripts,
                                        std::span<OptionExtension* const> extensions,
                                        RunInfo& info) {
  for (auto* e : extensions) {
    LinkContext ctx{opt, in.params};
    ctx.cell_fingerprint = in.fingerprint.sha256;
    ctx.cell_label = cell::cell_label(in.cell_dir);
    auto l = e->make_link(ctx);
    if (!l.ok()) return run_time("link: " + l.error().message);
    if (l.value()) {
      info.heartbeat_source = "link extension";
      return LinkChoice{std::move(l).value(), e->provides_heartbeats()};
    }
  }
  if (!opt.heartbeat_script.empty()) {
    info.heartbeat_source = "script " + opt.heartbeat_script.string();
    return LinkChoice{std::make_unique<ScriptedHeartbeatLink>(scripts.heartbeat,
                                                              in.params.link.publish_every_cycles),
                      true};
  }
  info.heartbeat_source = "none";
  return LinkChoice{std::make_unique<NullHostLink>(), false};
}

/// Heartbeat supervision needs a heartbeat source; say what the run will do.
void settle_heartbeat_supervision(const Options& opt, bool link_heartbeats,
                                  firmware::ControllerConfig& cfg, RunInfo& info) {
  if (!link_heartbeats && cfg.heartbeat.enabled) {
    cfg.heartbeat.enabled = false;
    std::fprintf(stderr, "vigil-controller: no heartbeat source (%s): heartbeat supervision off\n",
                 opt.virtual_time ? "virtual time without --heartbeat-script"
                                  : "no link and no --heartbeat-script");
  }
  info.heartbeat_supervision = cfg.heartbeat.enabled ? "on" : "off";
  if (cfg.heartbeat.enabled && !opt.virtual_time) {
    std::fprintf(
        stderr,
        "vigil-controller: waiting for heartbeats (%s): nothing moves until the first arrives\n",
        info.heartbeat_source.c_str());
  }
}

/// The native obstacles in force, as read, as JSON: a report shows that none vanished.
std::string native_obstacles_json(const vigil::params::ControllerParams& params) {
  nlohmann::json obs = nlohmann::json::array();
  static constexpr const char* kKind[] = {"box", "cylinder", "sphere", "frustum"};
  const auto& list = params.controller.native_obstacles;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const auto& o = list[i];
    nlohmann::json e;
    e["name"] = i < params.obstacle_names.size() ? params.obstacle_names[i] : std::to_string(i);
    e["kind"] = kKind[static_cast<std::size_t>(o.kind) % 4];
    e["center_mm"] = {o.center_m[0] * 1e3, o.center_m[1] * 1e3, o.center_m[2] * 1e3};
    if (o.kind == firmware::NativeObstacleKind::Box) {
      e["size_mm"] = {o.half_extents_m[0] * 2e3, o.half_extents_m[1] * 2e3,
                      o.half_extents_m[2] * 2e3};
    } else {
      e["radius_mm"] = o.radius_m * 1e3;
    }
    if (o.kind == firmware::NativeObstacleKind::Frustum) e["radius_top_mm"] = o.radius_top_m * 1e3;
    if (o.kind == firmware::NativeObstacleKind::Cylinder ||
        o.kind == firmware::NativeObstacleKind::Frustum) {
      e["height_mm"] = o.height_m * 1e3;
    }
    obs.push_back(std::move(e));
  }
  return obs.dump();
}

Result<std::unique_ptr<FirmwareCore>, Failure> make_core(const firmware::ControllerConfig& cfg,
                                                         const Scripts& scripts) {
  if (auto why = firmware::check_config(cfg); !why.ok())
    return run_time("controller config: " + why.error().message);
  auto core = std::make_unique<FirmwareCore>(cfg);
  const auto& moves = scripts.program.moves;
  if (!moves.empty() && !core->controller().load_program(moves.data(), moves.size())) {
    return run_time("program: " + scripts.program_file.string() +
                    ": the controller refused the program (" + std::to_string(moves.size()) +
                    " instructions)");
  }
  return core;
}

LoopConfig loop_config(const Options& opt, const firmware::ControllerConfig& cfg,
                       const Program& program) {
  LoopConfig lc;
  lc.cycle_ns = cfg.cycle_ns;
  lc.dof = cfg.dof;
  lc.virtual_time = opt.virtual_time;
  if (opt.cycles) lc.max_cycles = *opt.cycles;
  if (opt.duration_s) lc.max_duration_ns = static_cast<std::int64_t>(*opt.duration_s * 1e9);
  lc.stop_when_done = opt.virtual_time && !opt.cycles && !opt.duration_s;
  lc.program_instructions = program.moves.size();
  return lc;
}

void describe_inputs(const Options& opt, const CellInputs& in, const Scripts& scripts,
                     RunInfo& info) {
  info.cell_dir = in.cell_dir.string();
  info.cell_fingerprint = in.fingerprint.hex();
  info.virtual_time = opt.virtual_time;
  info.period_ms = static_cast<double>(in.params.controller.cycle_ns) * 1e-6;
  info.program = scripts.program_file.string();
  info.pendant = opt.pendant_file.string();
  info.program_instructions = scripts.program.moves.size();
  info.params = in.params_file.string();
  info.native_obstacles_json = native_obstacles_json(in.params);
}

/// Ground truth (docs/scenarios.md): the robot's true clearance every cycle, outside the
/// firmware. A start pose in collision is an error at load (docs/cell.md, "Bring your own cell").
Result<std::unique_ptr<GroundTruth>, Failure> prime_ground_truth(const CellInputs& in) {
  const firmware::ControllerConfig& cfg = in.params.controller;
  auto truth = GroundTruth::create(in.cell);
  if (!truth.ok()) return run_time(truth.error().message);
  truth.value()->set_cycle_s(static_cast<double>(cfg.cycle_ns) * 1e-9);
  const GroundTruthSample start = truth.value()->prime(cfg.initial_q_rad);
  if (start.contact) {
    char depth[48];
    std::snprintf(depth, sizeof depth, "%.1f mm", -start.clearance_m * 1000.0);
    return bad_input(
        in.cell_dir.string() +
        ": the start pose (controller.initial_joints_deg, else the SRDF home) is in "
        "collision: " +
        (start.pair >= 0 ? truth.value()->pair_name(start.pair) : std::string("a pair")) +
        " overlap by " + depth);
  }
  return std::move(truth).value();
}

/// The one-line summary on stdout (and the wake latency in real time).
void print_summary(const Options& opt, const CellInputs& in, const Scripts& scripts,
                   const RunStats& stats, const RunInfo& info, LoopEnd end, const GroundTruth& gt) {
  const auto& cfg = in.params.controller;
  const auto& o = stats.last;
  const bool waited = cfg.heartbeat.enabled && stats.heartbeats_received == 0;
  std::string heartbeat_text = "heartbeat supervision " + info.heartbeat_supervision;
  if (waited) heartbeat_text = "WAITED FOR HEARTBEATS the whole run (none received: no watchdog?)";
  char contacts_text[160];
  const double gt_min_mm = gt.min_clearance_m() * 1000.0;
  std::snprintf(contacts_text, sizeof contacts_text,
                "ground truth contacts %llu (min clearance %.1f mm, %s)",
                static_cast<unsigned long long>(gt.contacts()),
                std::isfinite(gt_min_mm) ? gt_min_mm : 0.0, gt.min_pair_name().c_str());
  const std::size_t n_moves = scripts.program.moves.size();
  std::printf(
      "vigil-controller: %llu cycles (%.3f s %s), ended by %s; program %s (%u/%zu), mode %s, stop "
      "%s, monitor speed min %.1f %%, %s, %s, allocations after init %lld; cell %s (fingerprint "
      "%s)\n",
      static_cast<unsigned long long>(stats.cycles),
      static_cast<double>(stats.cycles) * info.period_ms * 1e-3,
      opt.virtual_time ? "virtual" : "real", to_string(end),
      n_moves == 0 ? "none" : (stats.program_completed ? "completed" : "not completed"),
      o.instructions_done, n_moves, firmware::to_string(o.mode),
      waited ? "none (never started: waiting for heartbeats)" : firmware::to_string(o.stop_reason),
      stats.monitor_speed_min_pct, heartbeat_text.c_str(), contacts_text,
      static_cast<long long>(info.heap_allocations_after_init), in.cell_dir.string().c_str(),
      in.fingerprint.short_hex().c_str());
  if (!opt.virtual_time && stats.wake_latency.count() > 0) {
    std::printf(
        "vigil-controller: wake latency us p50 %.1f p99 %.1f p999 %.1f max %.1f; overruns %llu\n",
        static_cast<double>(stats.wake_latency.percentile_ns(0.5)) * 1e-3,
        static_cast<double>(stats.wake_latency.percentile_ns(0.99)) * 1e-3,
        static_cast<double>(stats.wake_latency.percentile_ns(0.999)) * 1e-3,
        static_cast<double>(stats.wake_latency.max_ns()) * 1e-3,
        static_cast<unsigned long long>(stats.overruns));
  }
}

/// Everything after the command line: load, build, run, report. The exit status.
int run_controller(const Options& opt, std::span<OptionExtension* const> extensions,
                   std::chrono::steady_clock::time_point wall_start) {
  auto in_r = load_cell_inputs(opt);
  if (!in_r.ok()) return fail(in_r.error());
  CellInputs in = std::move(in_r).value();
  auto scripts_r = load_scripts(opt, in);
  if (!scripts_r.ok()) return fail(scripts_r.error());
  const Scripts scripts = std::move(scripts_r).value();
  auto& cfg = in.params.controller;

  RunInfo info;
  auto link_r = choose_link(opt, in, scripts, extensions, info);
  if (!link_r.ok()) return fail(link_r.error());
  LinkChoice link = std::move(link_r).value();
  settle_heartbeat_supervision(opt, link.heartbeats, cfg, info);
  describe_inputs(opt, in, scripts, info);

  auto core = make_core(cfg, scripts);
  if (!core.ok()) return fail(core.error());
  servo::ServoModel plant(cfg.dof, static_cast<double>(cfg.cycle_ns) * 1e-9,
                          in.params.servo_bandwidth_hz, cfg.initial_q_rad);
  PendantSampler pendant(scripts.pendant);
  std::unique_ptr<TraceWriter> trace;
  if (!opt.trace_file.empty()) {
    auto t = TraceWriter::open(opt.trace_file, cfg.dof, opt.virtual_time);
    if (!t.ok()) return fail("trace: " + t.error().message, 1);
    trace = std::move(t).value();
  }
  auto stats = std::make_unique<RunStats>();
  if (!opt.virtual_time) {
    info.rt = setup_realtime(opt.rt_priority);
    std::fprintf(stderr, "vigil-controller: %s\n", info.rt.note.c_str());
  } else {
    info.rt.note = "virtual time: no sleeping, no real-time scheduling";
  }
  Loop loop(loop_config(opt, cfg, scripts.program), *core.value(), *link.link, plant,
            opt.pendant_file.empty() ? nullptr : &pendant, trace.get());
  auto truth = prime_ground_truth(in);
  if (!truth.ok()) return fail(truth.error());
  const GroundTruth& gt = *truth.value();
  loop.set_ground_truth(truth.value().get());
  info.ground_truth = &gt;
  const std::uint64_t allocs_before = alloc::counted();
  alloc::begin_counting_this_thread();
  const LoopEnd end = loop.run(g_stop, *stats);
  alloc::end_counting_this_thread();
  const std::uint64_t allocs = alloc::counted() - allocs_before;

  // ---- Shutdown: trace, report, summary -----------------------------------------------
  stats->end_reason = to_string(end);
  if (const auto* dds = dynamic_cast<const DdsHostLink*>(link.link.get())) {
    info.link_json = link_report_json(*dds);
    info.heartbeat_source = "dds";
  }
  if (trace) {
    trace->close();
    info.trace_dropped = trace->dropped();
    info.trace_written = trace->written();
  }
  info.heap_allocations_after_init =
      alloc::hook_installed() ? static_cast<std::int64_t>(allocs) : -1;
  info.wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  if (!opt.report_file.empty()) {
    if (auto w = write_report(opt.report_file, *stats, info); !w.ok())
      return fail("report: " + w.error().message, 1);
  }
  print_summary(opt, in, scripts, *stats, info, end, gt);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const auto wall_start = std::chrono::steady_clock::now();
  // First: a SIGTERM during start-up must still end in a clean shutdown (and a report).
  install_signal_handlers();
  std::vector<std::string> args(argv + 1, argv + argc);
  auto extensions = link_extensions();
  auto parsed = parse_options(args, extensions);
  if (!parsed.ok()) return fail(parsed.error().message + " (see --help)", kExitCommandLine);
  const Options opt = std::move(parsed).value();
  if (opt.help) {
    std::fputs(usage(extensions).c_str(), stdout);
    return 0;
  }
  return run_controller(opt, extensions, wall_start);
}
