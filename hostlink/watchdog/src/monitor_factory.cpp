// Which Monitor vigil-watchdog runs: the predictive collision monitor on a cell (default: the
// reference cell and its params.yaml), or `--monitor passive`, which never acts (link tests).
#include <cstdio>

#include <nlohmann/json.hpp>

#include "vigil/cell/fingerprint.hpp"
#include "vigil/watchdog/monitor.hpp"
#include "vigil/watchdog/predictive_monitor.hpp"
#include "vigil/watchdog/watchdog_params.hpp"

namespace vigil::watchdog {
namespace {

class PassiveMonitor final : public Monitor {
 public:
  [[nodiscard]] const char* name() const noexcept override { return "passive"; }
  [[nodiscard]] Actions on_state(const wire::RobotState&, const link::LinkStats&,
                                 std::int64_t) noexcept override {
    ++samples_;
    return {};
  }
  void write_report(nlohmann::json& report) const override {
    report["monitor"] = {{"name", name()}, {"samples", samples_}};
  }

 private:
  std::uint64_t samples_ = 0;
};

}  // namespace

const char* to_string(MonitorError e) noexcept {
  switch (e) {
    case MonitorError::BadArgument:
      return "bad_argument";
    case MonitorError::LoadFailed:
      return "load_failed";
  }
  return "invalid";
}

namespace {

/// Owns the cell, scene and oracle the predictive monitor refers to.
class OwningPredictive final : public Monitor {
 public:
  OwningPredictive(PredictiveSetup s, GuardedCell guarded)
      : s_(std::move(s)), guarded_(std::move(guarded)) {}
  [[nodiscard]] const char* name() const noexcept override { return s_.monitor->name(); }
  [[nodiscard]] GuardedCell guarded_cell() const override { return guarded_; }
  [[nodiscard]] Actions on_state(const wire::RobotState& st, const link::LinkStats& stats,
                                 std::int64_t now_ns) noexcept override {
    return s_.monitor->on_state(st, stats, now_ns);
  }
  [[nodiscard]] MotionVerdict check_motion(const wire::MotionInstruction& m,
                                           const wire::RobotState& latest) noexcept override {
    return s_.monitor->check_motion(m, latest);
  }
  [[nodiscard]] bool diagnostics(const wire::RobotState& st, const Actions& a,
                                 wire::Diagnostics& out) const noexcept override {
    return s_.monitor->diagnostics(st, a, out);
  }
  void on_diagnostics(const wire::Diagnostics& published) noexcept override {
    s_.monitor->on_diagnostics(published);
  }
  void at_exit() override { s_.monitor->at_exit(); }
  [[nodiscard]] std::int64_t frozen_after_ns() const noexcept override {
    return s_.monitor->frozen_after_ns();
  }
  void write_report(nlohmann::json& report) const override { s_.monitor->write_report(report); }

 private:
  PredictiveSetup s_;
  GuardedCell guarded_;
};

}  // namespace

Result<std::unique_ptr<Monitor>, Error<MonitorError>> make_monitor(
    std::span<const std::string> args) {
  std::string kind = "predictive";
  std::filesystem::path cell_dir = cell::reference_cell_dir();
  std::filesystem::path params, trace;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&](std::string& out) {
      if (i + 1 >= args.size()) return false;
      out = args[++i];
      return true;
    };
    std::string v;
    if (a == "--monitor") {
      if (!value(v) || (v != "predictive" && v != "passive"))
        return Error<MonitorError>{MonitorError::BadArgument,
                                   "--monitor: expected predictive or passive"};
      kind = v;
    } else if (a == "--cell") {
      if (!value(v))
        return Error<MonitorError>{MonitorError::BadArgument, "--cell: missing folder"};
      cell_dir = v;
    } else if (a == "--params") {
      if (!value(v))
        return Error<MonitorError>{MonitorError::BadArgument, "--params: missing file"};
      params = v;
    } else if (a == "--trace") {
      if (!value(v)) return Error<MonitorError>{MonitorError::BadArgument, "--trace: missing file"};
      trace = v;
    } else {
      return Error<MonitorError>{MonitorError::BadArgument, "unknown option '" + a + "'"};
    }
  }
  if (kind == "passive") {
    if (!trace.empty())
      return Error<MonitorError>{MonitorError::BadArgument, "--trace needs the predictive monitor"};
    return std::unique_ptr<Monitor>(std::make_unique<PassiveMonitor>());
  }
  if (params.empty()) params = cell_dir / "params.yaml";
  auto setup = make_predictive(cell_dir, params);
  if (!setup) return setup.error();
  auto fingerprint = cell::cell_fingerprint(*setup->cell, params);
  if (!fingerprint)
    return Error<MonitorError>{MonitorError::LoadFailed, fingerprint.error().message};
  GuardedCell guarded;
  guarded.fingerprint = fingerprint->sha256;
  guarded.dir = cell_dir.string();
  guarded.params_file = params.string();
  if (auto wp = load_watchdog_params(params, *setup->cell)) {
    std::string names;
    std::size_t n = 0;
    for (const auto& link : setup->cell->links) {
      if (link.collision.empty()) continue;
      bool named = false;
      for (const auto& p : wp->pairs)
        named = named || p.link_a == link.name || p.link_b == link.name;
      if (named) continue;
      names += (n++ ? ", " : "") + link.name;
    }
    if (n > 0) {
      char thresholds[96];
      std::snprintf(thresholds, sizeof thresholds, "the defaults d_low %.1f mm, d_high %.1f mm",
                    wp->default_d_low_m * 1e3, wp->default_d_high_m * 1e3);
      guarded.default_threshold_note = std::to_string(n) +
                                       " link(s) named in no watchdog.pairs entry use " +
                                       thresholds + " for every pair: " + names;
    }
  }
  if (!trace.empty()) {
    std::error_code ec;
    const auto parent = trace.parent_path();
    if (!parent.empty() && !std::filesystem::is_directory(parent, ec))
      return Error<MonitorError>{MonitorError::BadArgument,
                                 "--trace " + trace.string() + ": no such folder"};
    setup->monitor->enable_trace(trace);
  }
  return std::unique_ptr<Monitor>(
      std::make_unique<OwningPredictive>(std::move(setup.value()), std::move(guarded)));
}

const char* monitor_usage() noexcept {
  return "  --monitor predictive|passive  collision logic (default predictive; passive never "
         "acts)\n"
         "  --cell DIR                    cell folder (default: the reference cell)\n"
         "  --params FILE                 parameters (default: DIR/params.yaml, section "
         "watchdog:)\n"
         "  --trace FILE                  CSV row per state sample (prediction, clearance, "
         "decision),\n"
         "                                written at exit (docs/reports/watchdog-trace.md)\n";
}

}  // namespace vigil::watchdog
