// vigil-controller: the emulated robot controller process (docs/controller.md).
#include <signal.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "vigil/cell/cell_model.hpp"
#include "vigil/cell/fingerprint.hpp"
#include "vigil/firmware/controller.hpp"
#include "vigil/harness/alloc_counter.hpp"
#include "vigil/program/program.hpp"
#include "vigil/sim/dds_host_link.hpp"
#include "vigil/sim/firmware_core.hpp"
#include "vigil/sim/ground_truth.hpp"
#include "vigil/sim/heartbeat_script.hpp"
#include "vigil/sim/loop.hpp"
#include "vigil/sim/options.hpp"
#include "vigil/sim/params.hpp"
#include "vigil/sim/pendant.hpp"
#include "vigil/sim/plant.hpp"
#include "vigil/sim/report.hpp"
#include "vigil/sim/trace.hpp"

namespace {

std::atomic<bool> g_stop{false};

extern "C" void on_signal(int) { g_stop.store(true); }

/// Exit codes (docs/cli.md): 0 ok, 1 run-time failure, 2 command line, 3 bad input file.
constexpr int kExitBadInput = 3;

int fail(const std::string& msg, int code = 1) {
  std::fprintf(stderr, "vigil-controller: %s\n", msg.c_str());
  return code;
}

void install_signal_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: the sleep returns EINTR and the loop checks the flag
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace vigil;
  using namespace vigil::sim;
  using namespace vigil::program;
  const auto wall_start = std::chrono::steady_clock::now();
  // First: a SIGTERM during start-up must still end in a clean shutdown (and a report).
  install_signal_handlers();

  // ---- Command line ----------------------------------------------------------------
  std::vector<std::string> args(argv + 1, argv + argc);
  auto extensions = link_extensions();
  auto parsed = parse_options(args, extensions);
  if (!parsed.ok()) return fail(parsed.error() + " (see --help)", 2);
  const Options opt = std::move(parsed).value();
  if (opt.help) {
    std::fputs(usage(extensions).c_str(), stdout);
    return 0;
  }

  // ---- Cell, parameters, inputs (everything is checked before anything runs) --------
  const std::filesystem::path cell_dir =
      opt.cell_dir.empty() ? cell::reference_cell_dir() : opt.cell_dir;
  auto cell_r = cell::load_cell(cell_dir);
  if (!cell_r.ok()) return fail("cell: " + cell_r.error().message, kExitBadInput);
  const cell::CellModel& cell = cell_r.value();

  LinkSectionHook link_hook;
  for (auto* e : extensions) {
    if (auto h = e->link_section_hook()) link_hook = h;
  }
  std::filesystem::path params_file = opt.params_file;
  if (params_file.empty()) params_file = default_params_file(cell_dir);
  // A cell folder without params.yaml is an error, as in vigil-watchdog and vigil-check:
  // built-in defaults would run without the cell's native obstacles (docs/params.md).
  config::ConfigResult<SimParams> params_r = load_params(params_file, cell, link_hook);
  if (!params_r.ok()) return fail("params: " + params_r.error().message, kExitBadInput);
  // What the watchdog checks before it heartbeats (docs/cell.md, "Cell fingerprint").
  auto fingerprint = cell::cell_fingerprint(cell, params_file);
  if (!fingerprint.ok())
    return fail("cell fingerprint: " + fingerprint.error().message, kExitBadInput);
  std::fprintf(stderr, "vigil-controller: cell %s (fingerprint %s), params %s\n",
               cell_dir.string().c_str(), fingerprint->short_hex().c_str(),
               params_file.string().c_str());
  SimParams params = std::move(params_r).value();
  auto& cfg = params.controller;

  std::filesystem::path program_file = opt.program_file;
  if (program_file.empty() && opt.pendant_file.empty())
    program_file = cell_dir / "programs" / "default.prg";
  Program program;
  if (!program_file.empty()) {
    const ProgramContext ctx = program_context(cfg);
    auto p = parse_program(program_file, ctx);
    if (!p.ok()) return fail("program: " + p.error().message, kExitBadInput);
    program = std::move(p).value();
  }
  PendantScript pendant_script;
  if (!opt.pendant_file.empty()) {
    auto p = parse_pendant(opt.pendant_file, cfg.dof);
    if (!p.ok()) return fail("pendant: " + p.error().message, kExitBadInput);
    pendant_script = std::move(p).value();
  }
  HeartbeatScript hb_script;
  if (!opt.heartbeat_script.empty()) {
    auto h = parse_heartbeat_script(opt.heartbeat_script);
    if (!h.ok()) return fail("heartbeat script: " + h.error().message, kExitBadInput);
    hb_script = std::move(h).value();
  }

  // ---- Host link: an extension (DDS), the heartbeat script, or nothing ---------------
  RunInfo info;
  std::unique_ptr<HostLink> link;
  bool link_heartbeats = false;
  for (auto* e : extensions) {
    LinkContext ctx{opt, params};
    ctx.cell_fingerprint = fingerprint->sha256;
    ctx.cell_label = cell::cell_label(cell_dir);
    auto l = e->make_link(ctx);
    if (!l.ok()) return fail("link: " + l.error());
    if (l.value()) {
      link = std::move(l).value();
      link_heartbeats = e->provides_heartbeats();
      info.heartbeat_source = "link extension";
      break;
    }
  }
  if (!link && !opt.heartbeat_script.empty()) {
    link = std::make_unique<ScriptedHeartbeatLink>(hb_script, params.link.publish_every_cycles);
    link_heartbeats = true;
    info.heartbeat_source = "script " + opt.heartbeat_script.string();
  }
  if (!link) {
    link = std::make_unique<NullHostLink>();
    info.heartbeat_source = "none";
  }
  if (!link_heartbeats && cfg.heartbeat.enabled) {
    cfg.heartbeat.enabled = false;
    std::fprintf(stderr, "vigil-controller: no heartbeat source (%s): heartbeat supervision off\n",
                 opt.virtual_time ? "virtual time without --heartbeat-script"
                                  : "no link and no --heartbeat-script");
  }
  info.heartbeat_supervision = cfg.heartbeat.enabled ? "on" : "off";
  info.cell_dir = cell_dir.string();
  info.cell_fingerprint = fingerprint->hex();
  if (cfg.heartbeat.enabled && !opt.virtual_time) {
    std::fprintf(
        stderr,
        "vigil-controller: waiting for heartbeats (%s): nothing moves until the first arrives\n",
        info.heartbeat_source.c_str());
  }

  if (const char* why = firmware::config_error(cfg))
    return fail(std::string("controller config: ") + why);
  auto core = std::make_unique<FirmwareCore>(cfg);
  if (!program.moves.empty() &&
      !core->controller().load_program(program.moves.data(), program.moves.size())) {
    return fail("program: " + program_file.string() + ": the controller refused the program (" +
                std::to_string(program.moves.size()) + " instructions)");
  }
  Plant plant(cfg.dof, static_cast<double>(cfg.cycle_ns) * 1e-9, params.servo_bandwidth_hz,
              cfg.initial_q_rad);
  PendantSampler pendant(pendant_script);

  std::unique_ptr<TraceWriter> trace;
  if (!opt.trace_file.empty()) {
    auto t = TraceWriter::open(opt.trace_file, cfg.dof, opt.virtual_time);
    if (!t.ok()) return fail("trace: " + t.error().message);
    trace = std::move(t).value();
  }

  LoopConfig lc;
  lc.cycle_ns = cfg.cycle_ns;
  lc.dof = cfg.dof;
  lc.virtual_time = opt.virtual_time;
  if (opt.cycles) lc.max_cycles = *opt.cycles;
  if (opt.duration_s) lc.max_duration_ns = static_cast<std::int64_t>(*opt.duration_s * 1e9);
  lc.stop_when_done = opt.virtual_time && !opt.cycles && !opt.duration_s;
  lc.program_instructions = program.moves.size();

  info.virtual_time = opt.virtual_time;
  info.period_ms = static_cast<double>(cfg.cycle_ns) * 1e-6;
  info.program = program_file.string();
  info.pendant = opt.pendant_file.string();
  info.program_instructions = program.moves.size();
  info.params = params_file.string();
  {
    // The obstacles in force, as read: a report shows that none vanished.
    nlohmann::json obs = nlohmann::json::array();
    static constexpr const char* kKind[] = {"box", "cylinder", "sphere", "frustum"};
    for (std::size_t i = 0; i < cfg.native_obstacles.size(); ++i) {
      const auto& o = cfg.native_obstacles[i];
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
      if (o.kind == firmware::NativeObstacleKind::Frustum)
        e["radius_top_mm"] = o.radius_top_m * 1e3;
      if (o.kind == firmware::NativeObstacleKind::Cylinder ||
          o.kind == firmware::NativeObstacleKind::Frustum) {
        e["height_mm"] = o.height_m * 1e3;
      }
      obs.push_back(std::move(e));
    }
    info.native_obstacles_json = obs.dump();
  }

  auto stats = std::make_unique<RunStats>();
  if (!opt.virtual_time) {
    info.rt = setup_realtime(opt.rt_priority);
    std::fprintf(stderr, "vigil-controller: %s\n", info.rt.note.c_str());
  } else {
    info.rt.note = "virtual time: no sleeping, no real-time scheduling";
  }

  Loop loop(lc, *core, *link, plant, opt.pendant_file.empty() ? nullptr : &pendant, trace.get());
  // Ground truth (docs/scenarios.md): the robot's true clearance every cycle, outside the firmware.
  auto truth = GroundTruth::create(cell);
  if (!truth.ok()) return fail(truth.error().message);
  truth.value()->set_cycle_s(static_cast<double>(cfg.cycle_ns) * 1e-9);
  // A start pose in collision is an error at load (docs/cell.md, "Bring your own cell").
  const GroundTruthSample start = truth.value()->prime(cfg.initial_q_rad);
  if (start.contact) {
    char depth[48];
    std::snprintf(depth, sizeof depth, "%.1f mm", -start.clearance_m * 1000.0);
    return fail(
        cell_dir.string() +
            ": the start pose (controller.initial_joints_deg, else the SRDF home) is in "
            "collision: " +
            (start.pair >= 0 ? truth.value()->pair_name(start.pair) : std::string("a pair")) +
            " overlap by " + depth,
        kExitBadInput);
  }
  loop.set_ground_truth(truth.value().get());
  info.ground_truth = truth.value().get();
  const std::uint64_t allocs_before = alloc::counted();
  alloc::begin_counting_this_thread();
  const LoopEnd end = loop.run(g_stop, *stats);
  alloc::end_counting_this_thread();
  const std::uint64_t allocs = alloc::counted() - allocs_before;

  // ---- Shutdown: trace, report, summary -----------------------------------------------
  stats->end_reason = to_string(end);
  if (const auto* dds = dynamic_cast<const DdsHostLink*>(link.get())) {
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
    std::string err;
    if (!write_report(opt.report_file, *stats, info, err)) return fail("report: " + err);
  }
  const auto& o = stats->last;
  const bool waited = cfg.heartbeat.enabled && stats->heartbeats_received == 0;
  std::string heartbeat_text = "heartbeat supervision " + info.heartbeat_supervision;
  if (waited) heartbeat_text = "WAITED FOR HEARTBEATS the whole run (none received: no watchdog?)";
  const GroundTruth& gt = *truth.value();
  char contacts_text[160];
  const double gt_min_mm = gt.min_clearance_m() * 1000.0;
  std::snprintf(contacts_text, sizeof contacts_text,
                "ground truth contacts %llu (min clearance %.1f mm, %s)",
                static_cast<unsigned long long>(gt.contacts()),
                std::isfinite(gt_min_mm) ? gt_min_mm : 0.0, gt.min_pair_name().c_str());
  std::printf(
      "vigil-controller: %llu cycles (%.3f s %s), ended by %s; program %s (%u/%zu), mode %s, stop "
      "%s, monitor speed min %.1f %%, %s, %s, allocations after init %lld; cell %s (fingerprint "
      "%s)\n",
      static_cast<unsigned long long>(stats->cycles),
      static_cast<double>(stats->cycles) * info.period_ms * 1e-3,
      opt.virtual_time ? "virtual" : "real", to_string(end),
      program.moves.empty() ? "none" : (stats->program_completed ? "completed" : "not completed"),
      o.instructions_done, program.moves.size(), firmware::to_string(o.mode),
      waited ? "none (never started: waiting for heartbeats)" : firmware::to_string(o.stop_reason),
      stats->monitor_speed_min_pct, heartbeat_text.c_str(), contacts_text,
      static_cast<long long>(info.heap_allocations_after_init), cell_dir.string().c_str(),
      fingerprint->short_hex().c_str());
  if (!opt.virtual_time && stats->wake_latency.count() > 0) {
    std::printf(
        "vigil-controller: wake latency us p50 %.1f p99 %.1f p999 %.1f max %.1f; overruns %llu\n",
        stats->wake_latency.percentile_ns(0.5) * 1e-3,
        stats->wake_latency.percentile_ns(0.99) * 1e-3,
        stats->wake_latency.percentile_ns(0.999) * 1e-3, stats->wake_latency.max_ns() * 1e-3,
        static_cast<unsigned long long>(stats->overruns));
  }
  return 0;
}
