// The vigil-watchdog loop (runtime.hpp).
#include "vigil/watchdog/runtime.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include <pthread.h>
#include <sched.h>
#include <semaphore.h>

#include <nlohmann/json.hpp>

#include "vigil/cell/fingerprint.hpp"
#include "vigil/core/clock.hpp"
#include "vigil/core/histogram.hpp"
#include "vigil/rt/realtime.hpp"
#include "vigil/watchdog/action_sender.hpp"
#include "vigil/watchdog/service_notify.hpp"
#include "vigil/wire/spsc_ring.hpp"

namespace vigil::watchdog {
namespace {

double us(std::int64_t ns) { return static_cast<double>(ns) / 1000.0; }

std::string hex(const std::array<std::uint8_t, kCellFingerprintBytes>& f) {
  cell::CellFingerprint c;
  c.sha256 = f;
  return c.hex();
}

double mm(Scalar m) { return std::isfinite(m) ? 1e3 * m : std::nan(""); }

/// Event lines (one per decision change), to stderr whatever --quiet says, and to the events
/// file. Also keeps the stops and slow-downs for the report (reserved once, bounded).
///
/// The loop never writes them itself: a line goes into a fixed ring and a writer thread (default
/// scheduler) puts it on stderr and in the file. A write can block for tens of milliseconds (a
/// busy disk, a full pipe), and on the loop thread that would hold the next heartbeat back: the
/// controller would see a late heartbeat and slow down for nothing. A line that finds the ring
/// full is counted (lines_dropped), never waited for.
class EventLog {
 public:
  struct Kept {
    const char* kind = "";
    Cause cause = Cause::None;
    char pair[128] = {};
    double time_s = 0.0, now_mm = 0.0, predicted_mm = 0.0, d_low_mm = 0.0, horizon_s = 0.0;
  };

  explicit EventLog(std::FILE* file) : file_(file) {
    kept_.reserve(kMaxKeptEvents);
    sem_ok_ = sem_init(&sem_, 0, 0) == 0;
    if (sem_ok_) writer_ = std::thread([this] { write_lines(); });
  }
  ~EventLog() { finish(); }
  EventLog(const EventLog&) = delete;
  EventLog& operator=(const EventLog&) = delete;

  /// `what` describes the event; the pair fields are appended when `a` names a pair; `t_s` is the
  /// sample's controller time (NaN: none, e.g. the frozen alarm).
  void line(double pc_s, double t_s, const Actions* a, const char* kind, const char* what) {
    char pair[256] = "";
    if (a != nullptr && a->pair != nullptr) {
      std::snprintf(
          pair, sizeof pair,
          " pair \"%s\" now %.1f mm predicted >= %.1f mm d_low %.1f mm horizon %.3f s queries %u",
          a->pair, mm(a->pair_now_m), mm(a->pair_predicted_m), mm(a->pair_d_low_m), a->horizon_s,
          static_cast<unsigned>(a->queries));
    }
    char t[64];
    if (std::isfinite(t_s)) {
      std::snprintf(t, sizeof t, "t=%.3fs (pc %.3fs)", t_s, pc_s);
    } else {
      std::snprintf(t, sizeof t, "pc %.3fs", pc_s);
    }
    Line l;
    // The live status line is on stderr without its newline: the event line ends it first.
    l.end_status = status_open;
    status_open = false;
    std::snprintf(l.text, sizeof l.text, "[vigil-watchdog] event %s %s%s%s%s\n", t, kind,
                  what[0] ? " " : "", what, pair);
    ++lines;
    if (!sem_ok_) {  // no writer thread: write here rather than lose the line
      write(l);
      return;
    }
    if (!ring_.push(l)) {
      ++lines_dropped;
      return;
    }
    (void)sem_post(&sem_);
  }
  /// Writes every line still queued and ends the writer (before the summary, at exit).
  void finish() {
    if (!writer_.joinable()) return;
    stop_.store(true, std::memory_order_release);
    (void)sem_post(&sem_);
    writer_.join();
    sem_destroy(&sem_);
    sem_ok_ = false;
  }
  void keep(const char* kind, const Actions& a) noexcept {
    if (kept_.size() >= kMaxKeptEvents) {
      ++dropped;
      return;
    }
    Kept k;
    k.kind = kind;
    k.cause = a.cause;
    std::snprintf(k.pair, sizeof k.pair, "%s", a.pair ? a.pair : "");
    k.time_s = a.time_s;
    k.now_mm = mm(a.pair_now_m);
    k.predicted_mm = mm(a.pair_predicted_m);
    k.d_low_mm = mm(a.pair_d_low_m);
    k.horizon_s = a.horizon_s;
    kept_.push_back(k);  // within the reserve: no allocation
  }
  [[nodiscard]] const std::vector<Kept>& kept() const noexcept { return kept_; }
  std::uint64_t lines = 0, dropped = 0;
  std::uint64_t lines_dropped = 0;  ///< event lines that found the writer's ring full
  bool status_open = false;         ///< the live status line is on stderr without its newline

 private:
  struct Line {
    bool end_status = false;
    char text[640] = {};
  };
  void write(const Line& l) {
    if (l.end_status) std::fputc('\n', stderr);
    std::fputs(l.text, stderr);
    if (file_ != nullptr) {
      std::fputs(l.text + std::strlen("[vigil-watchdog] event "), file_);
      std::fflush(file_);
    }
  }
  void write_lines() {
    // Created by the loop thread after its real-time set-up, this thread inherited SCHED_FIFO:
    // a writer waiting on a disk or a pipe has no business at the loop's priority.
    sched_param sp{};
    (void)pthread_setschedparam(pthread_self(), SCHED_OTHER, &sp);
    Line l;
    for (;;) {
      while (sem_wait(&sem_) != 0 && errno == EINTR) {
      }
      while (ring_.pop(l)) write(l);
      if (stop_.load(std::memory_order_acquire)) {
        while (ring_.pop(l)) write(l);
        return;
      }
    }
  }

  std::FILE* file_;
  std::vector<Kept> kept_;
  wire::SpscRing<Line, 64> ring_;
  sem_t sem_{};
  bool sem_ok_ = false;
  std::atomic<bool> stop_{false};
  std::thread writer_;
};

/// Counts by cause and the decision changes, from the Monitor's Actions and the states.
struct Tracker {
  std::array<std::uint64_t, kCauseCount> stops{}, slowdowns{};
  std::uint64_t frozen_alarms = 0, late_samples = 0, controller_stops_other = 0;
  std::int64_t sample_max_ns = 0;
  std::uint8_t beep = 0;
  bool estop = false, slowing = false, latched = false, frozen = false, have_state = false;
  wire::Supervision supervision = wire::Supervision::Off;
  double min_speed_pct = 100.0;
  std::array<std::uint64_t, 8> controller_stops{};  ///< by wire::StopReason value

  void on_sample(EventLog& log, const wire::RobotState& s, const Actions& a, double pc_s) {
    char what[160];
    if (a.estop && !estop && !s.estop_latched) {
      ++stops[static_cast<std::size_t>(a.cause)];
      std::snprintf(what, sizeof what, "cause %s", to_string(a.cause));
      log.line(pc_s, a.time_s, &a, "e-stop", what);
      log.keep("e-stop", a);
    }
    estop = a.estop;
    if (a.slowing && !slowing) {
      ++slowdowns[static_cast<std::size_t>(a.cause)];
      min_speed_pct = a.monitor_speed_pct;
      std::snprintf(what, sizeof what, "to %.0f %% cause %s", a.monitor_speed_pct,
                    to_string(a.cause));
      log.line(pc_s, a.time_s, &a, "slow-down", what);
      log.keep("slow-down", a);
    } else if (a.slowing && a.set_monitor_speed &&
               (a.monitor_speed_pct <= min_speed_pct - 10.0 ||
                (a.monitor_speed_pct == 0.0 && min_speed_pct > 0.0))) {
      min_speed_pct =
          a.monitor_speed_pct;  // 10 points deeper (or a halt): one line, same slow-down
      std::snprintf(what, sizeof what, "to %.0f %% cause %s", a.monitor_speed_pct,
                    to_string(a.cause));
      log.line(pc_s, a.time_s, &a, "slow-down", what);
    } else if (!a.slowing && slowing) {
      std::snprintf(what, sizeof what, "speed back to %.0f %%", a.monitor_speed_pct);
      log.line(pc_s, a.time_s, nullptr, "release", what);
    }
    if (!a.slowing) min_speed_pct = 100.0;
    slowing = a.slowing;
    if (a.beep_level != beep) {
      std::snprintf(what, sizeof what, "%u -> %u", beep, a.beep_level);
      log.line(pc_s, a.time_s, a.beep_level > beep ? &a : nullptr, "beep", what);
      beep = a.beep_level;
    }
    // What the controller itself did: its latch (and why), its heartbeat supervision.
    if (have_state && s.estop_latched && !latched) {
      const char* reason = wire::to_string(s.stop_reason);
      if (s.stop_reason == wire::StopReason::HeartbeatLost) {
        ++stops[static_cast<std::size_t>(Cause::LinkFault)];
      } else if (s.stop_reason != wire::StopReason::EStopHost) {
        ++controller_stops[static_cast<std::size_t>(s.stop_reason) % controller_stops.size()];
      }
      std::snprintf(what, sizeof what, "controller stop reason %s", reason);
      log.line(pc_s, a.time_s, nullptr, "latched", what);
    } else if (have_state && !s.estop_latched && latched) {
      log.line(pc_s, a.time_s, nullptr, "release", "e-stop latch reset");
    }
    latched = s.estop_latched;
    if (have_state && s.supervision != supervision &&
        (s.supervision == wire::Supervision::Late || s.supervision == wire::Supervision::Lost)) {
      if (supervision == wire::Supervision::Ok)
        ++slowdowns[static_cast<std::size_t>(Cause::LinkFault)];
      std::snprintf(what, sizeof what, "controller heartbeat supervision %s -> %s (link fault)",
                    wire::to_string(supervision), wire::to_string(s.supervision));
      log.line(pc_s, a.time_s, nullptr, "supervision", what);
    } else if (have_state && s.supervision == wire::Supervision::Ok &&
               (supervision == wire::Supervision::Late || supervision == wire::Supervision::Lost)) {
      std::snprintf(what, sizeof what, "controller heartbeat supervision %s -> ok",
                    wire::to_string(supervision));
      log.line(pc_s, a.time_s, nullptr, "supervision", what);
    }
    supervision = s.supervision;
    have_state = true;
  }
};

/// `held`: heartbeats are held for the cell check (no state with the guarded fingerprint yet);
/// `fingerprint` is then the guarded one, shortened.
void status_line(const link::LinkStats& st, const wire::RobotState* s, const Actions& a, double t_s,
                 bool connected, double frozen_s, bool held, const std::string& fingerprint) {
  char hb[160];
  if (held) {
    std::snprintf(hb, sizeof hb, "heartbeats HELD until the controller shows cell fingerprint %s",
                  fingerprint.c_str());
  } else {
    std::snprintf(hb, sizeof hb, "heartbeats %" PRIu64, st.heartbeats_sent);
  }
  if (s == nullptr) {
    std::fprintf(stderr, "\r[vigil-watchdog] t=%6.1fs %s, no state yet, %s      ", t_s,
                 connected ? "matched" : "discovering", hb);
    return;
  }
  char closest[200] = "";
  if (a.closest_pair != nullptr) {
    std::snprintf(closest, sizeof closest, " closest %s %.1f mm (d_low %.1f, %+.1f)",
                  a.closest_pair, mm(a.closest_m), mm(a.closest_d_low_m),
                  mm(a.closest_m - a.closest_d_low_m));
  }
  char sup[64];
  if (frozen_s > 0.0) {
    std::snprintf(sup, sizeof sup, "FROZEN: no state for %.1f s", frozen_s);
  } else {
    std::snprintf(sup, sizeof sup, "%s", wire::to_string(s->supervision));
  }
  std::fprintf(stderr,
               "\r[vigil-watchdog] t=%6.1fs seq %u rx %" PRIu64 " lost %" PRIu64
               " rtt %.0f/%.0f us %s %s speed %5.1f%% beep %2u%s %s%s%s  ",
               t_s, s->seq, st.states_received, st.states_lost, us(st.rtt_p50_ns),
               us(st.rtt_max_ns), wire::to_string(s->mode), sup, s->monitor_speed_eff_pct,
               a.beep_level, closest,
               s->stop_reason != wire::StopReason::None ? wire::to_string(s->stop_reason) : "",
               held ? " " : "", held ? hb : "");
}

/// The STATUS= line of the systemd service (systemctl status): one short sentence.
std::string service_status(const wire::RobotState* s, const Actions& a, bool connected,
                           bool frozen) {
  if (s == nullptr) return connected ? "matched, no state yet" : "discovering the controller";
  if (frozen) return "FROZEN: no new state from the controller";
  char text[200];
  char closest[120] = "";
  if (a.closest_pair != nullptr)
    std::snprintf(closest, sizeof closest, ", closest %s %.0f mm", a.closest_pair, mm(a.closest_m));
  std::snprintf(text, sizeof text, "guarding: %s, speed %.0f%%%s%s", wire::to_string(s->mode),
                s->monitor_speed_eff_pct, closest,
                s->stop_reason != wire::StopReason::None ? ", e-stop" : "");
  return text;
}

/// What the watchdog says about its link once it is up (security, domain, impairment).
void announce_link(const RuntimeOptions& opt, Monitor& monitor, link::WatchdogLink& l) {
  // The --insecure warning is printed on every start, --quiet or not.
  if (!l.security().enabled) std::fprintf(stderr, "vigil-watchdog: %s\n", wire::insecure_warning());
  if (!opt.quiet) {
    if (l.security().enabled)
      std::fprintf(stderr, "[vigil-watchdog] %s\n", wire::security_summary(l.security()).c_str());
    std::fprintf(stderr, "[vigil-watchdog] domain %u, DDS config: %s, monitor: %s\n",
                 opt.link.link.domain_id, l.dds_config().origin.c_str(), monitor.name());
    if (opt.link.faults.any()) {
      std::fprintf(stderr, "[vigil-watchdog] link impairment: %s\n",
                   opt.link.faults.description.c_str());
    }
  }
  if (!l.diagnostics_error().empty()) {
    std::fprintf(stderr,
                 "vigil-watchdog: warning: no diagnostics for viewers (%s); guarding as usual\n",
                 l.diagnostics_error().c_str());
  }
}

/// No heartbeat before the controller has shown the same cell fingerprint: a controller on
/// another cell (or other thresholds) never leaves standstill (docs/cell.md).
void hold_for_cell(link::WatchdogLink& l, const GuardedCell& guarded) {
  if (guarded.empty()) return;
  l.hold_heartbeats(true);
  std::fprintf(stderr, "[vigil-watchdog] cell %s (fingerprint %s), params %s\n",
               guarded.dir.c_str(), hex(guarded.fingerprint).substr(0, 16).c_str(),
               guarded.params_file.c_str());
  if (!guarded.default_threshold_note.empty()) {
    std::fprintf(stderr, "[vigil-watchdog] note: %s\n", guarded.default_threshold_note.c_str());
  }
}

/// "N (Cause n, ...)" of a count by cause, for the summary line.
std::string by_cause(const std::array<std::uint64_t, kCauseCount>& c) {
  std::string out;
  std::uint64_t total = 0;
  for (std::size_t i = 1; i < kCauseCount; ++i) {
    total += c[i];
    if (c[i] == 0) continue;
    out += (out.empty() ? "" : ", ") + std::string(to_string(static_cast<Cause>(i))) + " " +
           std::to_string(c[i]);
  }
  return std::to_string(total) + (out.empty() ? "" : " (" + out + ")");
}

nlohmann::json impairment_json(const wire::FaultStats& x) {
  nlohmann::json j = nlohmann::json::object();
  wire::for_each_counter(x, [&](const char* name, std::uint64_t v) { j[name] = v; });
  return j;
}

nlohmann::json causes_json(const std::array<std::uint64_t, kCauseCount>& c) {
  nlohmann::json o = nlohmann::json::object();
  for (std::size_t i = 1; i < kCauseCount; ++i) o[to_string(static_cast<Cause>(i))] = c[i];
  return o;
}

nlohmann::json percentiles_json(const LatencyHistogram& h) {
  return nlohmann::json{{"p50", us(h.percentile_ns(0.5))},
                        {"p99", us(h.percentile_ns(0.99))},
                        {"max", us(h.max_ns())},
                        {"count", h.count()}};
}

/// The round trips split at the controller's stamps (docs/link.md, "Round trip (RTT)").
nlohmann::json rtt_hops_json(const link::RttHops& hops) {
  return {{"heartbeat_in", percentiles_json(hops.heartbeat_in)},
          {"state_out", percentiles_json(hops.state_out)},
          {"watchdog_wake", percentiles_json(hops.watchdog_wake)},
          {"same_host_only", true}};
}

nlohmann::json decisions_json(const EventLog& log) {
  nlohmann::json decisions = nlohmann::json::array();
  for (const auto& k : log.kept()) {
    const auto n = [](double v) {
      return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
    };
    decisions.push_back({{"kind", k.kind},
                         {"time_s", n(k.time_s)},
                         {"cause", to_string(k.cause)},
                         {"pair", k.pair},
                         {"now_mm", n(k.now_mm)},
                         {"predicted_mm", n(k.predicted_mm)},
                         {"d_low_mm", n(k.d_low_mm)},
                         {"horizon_s", n(k.horizon_s)}});
  }
  return decisions;
}

/// One run of the loop: the link, the monitor, and everything counted for the summary and
/// the report.
class Session {
 public:
  Session(const RuntimeOptions& opt, Monitor& monitor, link::WatchdogLink& l,
          const GuardedCell& guarded, ServiceNotifier& service, std::FILE* events,
          const rt::RtSetup& rt_setup, std::int64_t t0)
      : opt_(opt),
        monitor_(monitor),
        l_(l),
        guarded_(guarded),
        check_cell_(!guarded.empty()),
        guarded_short_(hex(guarded.fingerprint).substr(0, 16)),
        service_(service),
        rt_setup_(rt_setup),
        log_(events),
        t0_(t0),
        period_ns_(opt.link.heartbeat_period_ns),
        frozen_ns_(opt.frozen_after_ms > 0 ? static_cast<std::int64_t>(opt.frozen_after_ms * 1e6)
                   : monitor.frozen_after_ns() > 0 ? monitor.frozen_after_ns()
                                                   : 3 * period_ns_ + 50'000'000),
        end_ns_(opt.duration_s > 0 ? t0 + static_cast<std::int64_t>(opt.duration_s * 1e9)
                                   : INT64_MAX),
        status_every_(static_cast<std::int64_t>(opt.status_interval_s * 1e9)),
        next_status_(t0),
        latest_pc_ns_(t0),
        sender_(opt.link.heartbeat_period_ns / 2),
        now_(t0),
        next_service_status_(t0) {}

  void loop(const std::atomic<bool>& stop);
  /// The lines after the loop: status line end, cell mismatch, link figures, summary, timing.
  void print_end();
  /// The --report JSON (docs/reports/watchdog-report.md) with the link figures print_end()
  /// took; false when it cannot be written.
  [[nodiscard]] bool write_report();
  [[nodiscard]] bool cell_mismatch() const noexcept { return cell_mismatch_; }

 private:
  /// False when the controller runs another cell (the loop ends).
  bool take(const wire::RobotState& s, std::int64_t due_ns);
  void process(const wire::RobotState& s, std::int64_t sample_start);
  void note_late(const wire::RobotState& s, const Actions& a, std::int64_t done);
  void check_frozen();
  void housekeeping();
  void print_summary();
  void report_link(nlohmann::json& j, const link::LinkStats& st);
  void report_counts(nlohmann::json& j);
  [[nodiscard]] double pc_s(std::int64_t t) const { return static_cast<double>(t - t0_) / 1e9; }

  const RuntimeOptions& opt_;
  Monitor& monitor_;
  link::WatchdogLink& l_;
  const GuardedCell& guarded_;
  const bool check_cell_;
  const std::string guarded_short_;
  ServiceNotifier& service_;
  const rt::RtSetup& rt_setup_;
  EventLog log_;
  Tracker track_;
  const std::int64_t t0_;
  const std::int64_t period_ns_;
  const std::int64_t frozen_ns_;
  const std::int64_t end_ns_;
  const std::int64_t status_every_;
  bool cell_mismatch_ = false, cell_matched_ = false;
  bool last_sample_late_ = false;  ///< the latest sample took longer than the state period
  wire::RobotState mismatched_{};
  std::int64_t next_status_;
  wire::RobotState latest_{};
  Actions last_actions_{};
  bool have_latest_ = false;
  std::int64_t latest_pc_ns_, frozen_since_ns_ = 0;
  ActionSender sender_;
  std::uint64_t acks_seen_ = 0, monitor_calls_ = 0, monitor_estops_ = 0;
  // The watchdog's own timing (docs/reports/watchdog-report.md, "timing_us"): how late each state
  // is processed after it was due, and how long its processing takes (Monitor + requests).
  LatencyHistogram wake_late_, processing_;
  std::uint8_t max_beep_ = 0;
  double min_speed_target_ = 100.0;
  // Discovery (docs/security.md): start to the first state, and to the first state that echoes
  // one of our heartbeats (both directions matched; with DDS Security, handshake included).
  std::int64_t first_state_ns_ = -1, first_echo_ns_ = -1;
  std::int64_t now_;
  std::int64_t next_service_status_;
  wire::Diagnostics diag_{};     // reused: the diagnostics topic, written after each decision
  link::LinkStats end_stats_{};  ///< at the end of the loop (print_end)
  link::WireCounters end_counters_{};
};

void Session::loop(const std::atomic<bool>& stop) {
  while (!stop.load(std::memory_order_relaxed) && now_ < end_ns_) {
    const std::int64_t wake = std::min({l_.next_due_ns(), end_ns_, next_status_});
    l_.wait(wake);
    now_ = monotonic_ns();
    wire::RobotState s;
    std::int64_t due_ns = 0;
    while (l_.next_state(now_, s, due_ns)) {
      if (!take(s, due_ns)) break;
    }
    check_frozen();
    if (cell_mismatch_) {
      l_.hold_heartbeats(true);
      // A controller that changed cell after heartbeats had started: stop it at once rather
      // than wait for the heartbeat loss (best effort, the process ends next).
      if (cell_matched_) (void)l_.send_estop(now_);
      l_.service(now_);
      break;
    }
    housekeeping();
  }
}

bool Session::take(const wire::RobotState& s, std::int64_t due_ns) {
  const std::int64_t sample_start = monotonic_ns();
  wake_late_.record_ns(std::max<std::int64_t>(0, sample_start - due_ns));
  if (first_state_ns_ < 0) first_state_ns_ = now_ - t0_;
  if (first_echo_ns_ < 0 && l_.rtt().count() > 0) first_echo_ns_ = now_ - t0_;
  if (check_cell_ && s.cell_fingerprint != guarded_.fingerprint) {
    cell_mismatch_ = true;
    mismatched_ = s;
    return false;
  }
  if (check_cell_ && !cell_matched_) {
    cell_matched_ = true;
    l_.hold_heartbeats(false);
    if (!opt_.quiet)
      std::fprintf(stderr, "[vigil-watchdog] the controller runs the same cell: heartbeating\n");
  }
  if (track_.frozen) {
    track_.frozen = false;
    char what[96];
    std::snprintf(what, sizeof what, "new state seq %u after %.3f s without one", s.seq,
                  pc_s(now_) - pc_s(latest_pc_ns_));
    log_.line(pc_s(now_), kNan, nullptr, "resumed", what);
  }
  process(s, sample_start);
  return true;
}

void Session::process(const wire::RobotState& s, std::int64_t sample_start) {
  const link::LinkStats st = l_.stats(now_);
  const Actions a = monitor_.on_state(s, st, now_);
  const std::int64_t done = monotonic_ns();
  ++monitor_calls_;
  note_late(s, a, done);
  if (a.estop) ++monitor_estops_;
  if (a.beep_level > max_beep_) max_beep_ = a.beep_level;
  if (a.set_monitor_speed && a.monitor_speed_pct < min_speed_target_)
    min_speed_target_ = a.monitor_speed_pct;
  track_.on_sample(log_, s, a, pc_s(now_));
  const Requests r = sender_.plan(s, a, now_);
  // The wish travels in every heartbeat too (docs/link.md, "Decision in the heartbeat").
  l_.set_estop_wanted(r.estop_wanted);
  if (r.feedback) (void)l_.send_feedback(now_, a.beep_level, a.message_code);
  if (r.monitor_speed) (void)l_.send_monitor_speed(now_, a.monitor_speed_pct);
  if (r.estop) (void)l_.send_estop(now_);
  processing_.record_ns(monotonic_ns() - sample_start);
  // After the decision and its requests: viewers get what the Monitor saw (never blocks).
  if (monitor_.diagnostics(s, a, diag_)) {
    diag_.publish_time_ns = monotonic_ns();
    l_.publish_diagnostics(diag_);
    monitor_.on_diagnostics(diag_);  // the trace keeps what the viewer drew (replay)
  }
  latest_ = s;
  last_actions_ = a;
  have_latest_ = true;
  latest_pc_ns_ = now_;
}

void Session::note_late(const wire::RobotState& s, const Actions& a, std::int64_t done) {
  // A sample that takes longer than the state period delays the next one: counted, and
  // the first few are event lines.
  track_.sample_max_ns = std::max(track_.sample_max_ns, done - now_);
  last_sample_late_ = done - now_ > period_ns_;
  if (done - now_ > period_ns_) {
    ++track_.late_samples;
    if (track_.late_samples <= 5) {
      char what[128];
      std::snprintf(what, sizeof what,
                    "sample seq %u took %.1f ms, longer than the %.0f ms state period%s", s.seq,
                    static_cast<double>(done - now_) / 1e6, static_cast<double>(period_ns_) / 1e6,
                    track_.late_samples == 5 ? " (further ones only counted)" : "");
      log_.line(pc_s(now_), a.time_s, &a, "late-sample", what);
    }
  }
}

void Session::check_frozen() {
  if (have_latest_ && !track_.frozen && now_ - latest_pc_ns_ > frozen_ns_) {
    track_.frozen = true;
    frozen_since_ns_ = latest_pc_ns_;
    ++track_.frozen_alarms;
    char what[160];
    std::snprintf(what, sizeof what,
                  "or lost controller: no new state for %.0f ms (last seq %u, %s)",
                  static_cast<double>(now_ - latest_pc_ns_) / 1e6, latest_.seq,
                  wire::to_string(latest_.supervision));
    log_.line(pc_s(now_), kNan, nullptr, "frozen", what);
  }
}

void Session::housekeeping() {
  wire::Ack ack;
  while (l_.next_ack(now_, ack)) ++acks_seen_;
  l_.service(now_);
  // Healthy: the loop runs and the latest sample was computed within the state period. A
  // frozen controller is not the watchdog's fault (a restart would not mend it): still healthy,
  // and the status says so.
  service_.tick(now_, !last_sample_late_);
  if (service_.active() && now_ >= next_service_status_) {
    service_.status(service_status(have_latest_ ? &latest_ : nullptr, last_actions_, l_.connected(),
                                   track_.frozen));
    next_service_status_ = now_ + 1'000'000'000;
  }
  if (!opt_.quiet && now_ >= next_status_) {
    status_line(l_.stats(now_), have_latest_ ? &latest_ : nullptr, last_actions_, pc_s(now_),
                l_.connected(), track_.frozen ? pc_s(now_) - pc_s(frozen_since_ns_) : 0.0,
                check_cell_ && !cell_matched_, guarded_short_);
    next_status_ = now_ + status_every_;
    log_.status_open = true;
  }
}

void Session::print_end() {
  if (!opt_.quiet && log_.status_open) std::fputc('\n', stderr);
  if (cell_mismatch_) service_.status("CELL MISMATCH: the controller runs another cell");
  service_.stopping();
  if (cell_mismatch_) {
    const bool none =
        std::all_of(mismatched_.cell_fingerprint.begin(), mismatched_.cell_fingerprint.end(),
                    [](std::uint8_t b) { return b == 0; });
    const std::string theirs = cell::label_text(mismatched_.cell_label);
    std::fprintf(stderr,
                 "vigil-watchdog: CELL MISMATCH: the controller runs cell %s (fingerprint %s), "
                 "this watchdog guards "
                 "cell %s with params %s (fingerprint %s). No heartbeat sent: the controller stays "
                 "at standstill. "
                 "Start both processes with the same --cell and --params (docs/cell.md, \"Cell "
                 "fingerprint\").\n",
                 theirs.empty() ? "<not published>" : theirs.c_str(),
                 none ? "<none published>" : hex(mismatched_.cell_fingerprint).c_str(),
                 guarded_.dir.c_str(), guarded_.params_file.c_str(),
                 hex(guarded_.fingerprint).c_str());
  }
  end_stats_ = l_.stats(now_);
  end_counters_ = l_.counters();
  const link::LinkStats& st = end_stats_;
  if (!opt_.quiet) {
    std::fprintf(
        stderr,
        "[vigil-watchdog] %.1f s: states %" PRIu64 " (lost %" PRIu64 ", duplicate %" PRIu64
        ", stale %" PRIu64 "), heartbeats %" PRIu64 ", rtt p50 %.0f us p99 %.0f us max %.0f us\n",
        pc_s(now_), st.states_received, st.states_lost, st.states_duplicate, st.states_stale,
        st.heartbeats_sent, us(st.rtt_p50_ns), us(st.rtt_p99_ns), us(st.rtt_max_ns));
  }
  print_summary();
}

void Session::print_summary() {
  log_.finish();  // every event line out before the summary
  // What the watchdog did, always (the runner starts it with --quiet).
  std::string ctl;
  for (std::size_t r = 0; r < track_.controller_stops.size(); ++r)
    if (track_.controller_stops[r] > 0)
      ctl += (ctl.empty() ? "" : ", ") +
             std::string(wire::to_string(static_cast<wire::StopReason>(r))) + " " +
             std::to_string(track_.controller_stops[r]);
  std::fprintf(stderr,
               "[vigil-watchdog] summary: %" PRIu64
               " samples, e-stops %s, slow-downs %s, controller's own stops %s, "
               "max beep %u, frozen-controller alarms %" PRIu64
               ", samples over the %.0f ms period %" PRIu64
               " (longest %.1f ms), speed requests %" PRIu64 ", event lines %" PRIu64 "\n",
               monitor_calls_, by_cause(track_.stops).c_str(), by_cause(track_.slowdowns).c_str(),
               ctl.empty() ? "none" : ctl.c_str(), max_beep_, track_.frozen_alarms,
               static_cast<double>(period_ns_) / 1e6, track_.late_samples,
               static_cast<double>(track_.sample_max_ns) / 1e6, sender_.speed_requests, log_.lines);
  std::fprintf(stderr,
               "[vigil-watchdog] timing: %s; wake-up late p50 %.0f us p99 %.0f us max %.0f us, "
               "processing p50 %.0f "
               "us p99 %.0f us max %.0f us (%" PRIu64 " samples)\n",
               rt_setup_.sched_fifo ? ("SCHED_FIFO " + std::to_string(rt_setup_.priority)).c_str()
                                    : "default scheduler",
               us(wake_late_.percentile_ns(0.5)), us(wake_late_.percentile_ns(0.99)),
               us(wake_late_.max_ns()), us(processing_.percentile_ns(0.5)),
               us(processing_.percentile_ns(0.99)), us(processing_.max_ns()), processing_.count());
}

void Session::report_link(nlohmann::json& j, const link::LinkStats& st) {
  const link::WireCounters& wc = end_counters_;
  j["rtt_us"] = {{"p50", us(st.rtt_p50_ns)},
                 {"p99", us(st.rtt_p99_ns)},
                 {"max", us(st.rtt_max_ns)},
                 {"mean", l_.rtt().mean_ns() / 1000.0},
                 {"count", l_.rtt().count()}};
  j["rtt_hops_us"] = rtt_hops_json(l_.rtt_hops());
  const wire::SecurityConfig& sec = l_.security();
  j["link"] = {{"domain", opt_.link.link.domain_id},
               {"dds_config", l_.dds_config().origin},
               {"security", sec.enabled ? nlohmann::json{{"mode", "secure"},
                                                         {"role", wire::to_string(sec.role)},
                                                         {"dir", sec.dir},
                                                         {"dir_origin", sec.dir_origin},
                                                         {"governance", sec.governance},
                                                         {"permissions", sec.permissions}}
                                        : nlohmann::json{{"mode", "insecure"},
                                                         {"warning", wire::insecure_warning()}}},
               {"heartbeat_period_ms", static_cast<double>(opt_.link.heartbeat_period_ns) / 1e6},
               {"impairment", opt_.link.faults.description},
               {"tx", impairment_json(wc.tx)},
               {"rx", impairment_json(wc.rx)},
               {"write_errors", wc.write_errors},
               {"take_errors", wc.take_errors},
               {"dds_errors", wc.dds_errors},
               {"malformed", wc.malformed},
               {"heartbeat_echo_unknown", wc.heartbeat_echo_unknown},
               {"controller_bindings", wc.controller_bindings},
               {"controller_lost", wc.controller_lost},
               {"controller_ended", wc.controller_ended},
               {"controller_intruders", wc.controller_intruders},
               {"foreign_states", wc.foreign_states},
               {"unknown_writer", wc.unknown_writer},
               {"state_ring_overflow", wc.state_ring_overflow},
               {"diagnostics_published", wc.diagnostics_published},
               {"diagnostics_write_errors", wc.diagnostics_write_errors}};
  nlohmann::json rj = nlohmann::json::object();
  for (std::size_t r = 1; r < wire::kRejectReasons; ++r) {
    rj[wire::to_string(static_cast<wire::RejectReason>(r))] = wc.rejected[r];
  }
  j["link"]["rejected"] = rj;
}

void Session::report_counts(nlohmann::json& j) {
  j["monitor_calls"] = monitor_calls_;
  j["feedback_requests"] = sender_.feedback_requests;
  j["speed_requests"] = sender_.speed_requests;
  j["estop_requests"] = sender_.estop_requests;
  j["monitor_estop_samples"] = monitor_estops_;
  j["max_beep_level"] = max_beep_;
  j["min_monitor_speed_target_pct"] = min_speed_target_;
  j["stops_by_cause"] = causes_json(track_.stops);
  j["slowdowns_by_cause"] = causes_json(track_.slowdowns);
  nlohmann::json ctl = nlohmann::json::object();
  for (std::size_t r = 0; r < track_.controller_stops.size(); ++r)
    if (track_.controller_stops[r] > 0)
      ctl[wire::to_string(static_cast<wire::StopReason>(r))] = track_.controller_stops[r];
  j["controller_stops"] = ctl;
  j["frozen_controller_alarms"] = track_.frozen_alarms;
  j["frozen_after_ms"] = static_cast<double>(frozen_ns_) / 1e6;
  j["timing_us"] = {{"wake_late", percentiles_json(wake_late_)},
                    {"processing", percentiles_json(processing_)}};
  j["rt"] = {{"sched_fifo", rt_setup_.sched_fifo},
             {"priority", rt_setup_.priority},
             {"memory_locked", rt_setup_.memory_locked},
             {"note", rt_setup_.note}};
  j["samples_over_period"] = track_.late_samples;
  j["sample_ms_max"] = static_cast<double>(track_.sample_max_ns) / 1e6;
  j["decisions"] = decisions_json(log_);
  j["decisions_dropped"] = log_.dropped;
  j["event_lines"] = log_.lines;
  j["event_lines_dropped"] = log_.lines_dropped;
}

bool Session::write_report() {
  const link::LinkStats& st = end_stats_;
  nlohmann::json j;
  j["duration_s"] = pc_s(now_);
  j["states_received"] = st.states_received;
  j["states_lost"] = st.states_lost;
  j["states_duplicate"] = st.states_duplicate;
  j["states_stale"] = st.states_stale;
  j["controller_restarts"] = st.controller_restarts;
  j["heartbeats_sent"] = st.heartbeats_sent;
  j["requests_sent"] = st.requests_sent;
  j["acks_received"] = acks_seen_;
  j["acks_accepted"] = st.acks_accepted;
  j["acks_rejected"] = st.acks_rejected;
  j["acks_missed"] = st.acks_missed;
  const auto ms_or_null = [](std::int64_t ns) {
    return ns < 0 ? nlohmann::json(nullptr) : nlohmann::json(static_cast<double>(ns) / 1e6);
  };
  j["discovery_ms"] = {{"first_state", ms_or_null(first_state_ns_)},
                       {"first_echo", ms_or_null(first_echo_ns_)}};
  report_link(j, st);
  j["monitor_name"] = monitor_.name();
  j["cell"] = check_cell_ ? nlohmann::json{{"dir", guarded_.dir},
                                           {"params_file", guarded_.params_file},
                                           {"fingerprint", hex(guarded_.fingerprint)}}
                          : nlohmann::json(nullptr);
  j["cell_mismatch"] =
      cell_mismatch_ ? nlohmann::json{{"controller_cell", cell::label_text(mismatched_.cell_label)},
                                      {"controller_fingerprint", hex(mismatched_.cell_fingerprint)}}
                     : nlohmann::json(nullptr);
  report_counts(j);
  if (!opt_.events_file.empty()) j["events_file"] = opt_.events_file;
  if (have_latest_) {
    j["last_state"] = {{"seq", latest_.seq},
                       {"mode", wire::to_string(latest_.mode)},
                       {"supervision", wire::to_string(latest_.supervision)},
                       {"stop_reason", wire::to_string(latest_.stop_reason)},
                       {"monitor_speed_eff_pct", latest_.monitor_speed_eff_pct},
                       {"instructions_done", latest_.instructions_done}};
  }
  monitor_.write_report(j);
  std::ofstream out(opt_.report_file);
  out << j.dump(2) << "\n";
  if (!out) {
    std::fprintf(stderr, "vigil-watchdog: %s: cannot write the report\n", opt_.report_file.c_str());
    return false;
  }
  return true;
}

}  // namespace

int run(const RuntimeOptions& opt, Monitor& monitor, const std::atomic<bool>& stop) {
  // Before the link exists, so that Cyclone's threads inherit it: heartbeats must leave on time
  // even when the machine is busy. The same set-up (and line) as vigil-controller's; what was not
  // permitted is said whatever --quiet says.
  const rt::RtSetup rt_setup = rt::setup_realtime(opt.rt_priority);
  const bool rt_partial = opt.rt_priority > 0 && !(rt_setup.sched_fifo && rt_setup.memory_locked);
  if (!opt.quiet || rt_partial)
    std::fprintf(stderr, "[vigil-watchdog] %s\n", rt_setup.note.c_str());
  const std::int64_t t0 = monotonic_ns();
  auto created = link::WatchdogLink::create(opt.link, t0);
  if (!created) {
    std::fprintf(stderr, "vigil-watchdog: link: %s\n", created.error().message.c_str());
    return 1;
  }
  link::WatchdogLink& l = **created;
  announce_link(opt, monitor, l);
  const GuardedCell guarded = monitor.guarded_cell();
  hold_for_cell(l, guarded);
  // Under systemd (docs/install.md): READY=1 now that the link is up, WATCHDOG=1 from this loop.
  ServiceNotifier service;
  {
    char text[160];
    std::snprintf(text, sizeof text, "link up on domain %u, waiting for the controller",
                  opt.link.link.domain_id);
    service.ready(text);
  }
  std::FILE* events = nullptr;
  if (!opt.events_file.empty()) {
    events = std::fopen(opt.events_file.c_str(), "w");
    if (events == nullptr) {
      std::fprintf(stderr, "vigil-watchdog: --events %s: cannot write (%s)\n",
                   opt.events_file.c_str(), std::strerror(errno));
      return 1;
    }
  }
  Session session(opt, monitor, l, guarded, service, events, rt_setup, t0);
  session.loop(stop);
  session.print_end();
  if (events != nullptr) std::fclose(events);
  monitor.at_exit();
  if (!opt.report_file.empty() && !session.write_report()) return 1;
  return session.cell_mismatch() ? kExitCellMismatch : 0;
}

}  // namespace vigil::watchdog
