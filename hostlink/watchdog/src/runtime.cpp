// The vigil-watchdog loop (runtime.hpp).
#include "vigil/watchdog/runtime.hpp"

#include <pthread.h>
#include <sched.h>

#include <cerrno>
#include <cinttypes>
#include <cstring>
#include <cstdio>
#include <ctime>
#include <fstream>

#include <nlohmann/json.hpp>

namespace vigil::watchdog {
namespace {

std::int64_t mono_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

double us(std::int64_t ns) { return static_cast<double>(ns) / 1000.0; }

/// Turns the Monitor's wishes into requests, without repeating what the controller has.
class ActionSender {
 public:
  /// The e-stop is re-sent on every state sample that still wants it until the state shows it
  /// latched (at most every `estop_resend_ns`): a lost request costs one sample period, which
  /// is what the horizon's retry_periods assumes (docs/watchdog.md, "Horizon").
  explicit ActionSender(std::int64_t estop_resend_ns) noexcept : estop_resend_ns_(estop_resend_ns) {}
  void apply(link::WatchdogLink& l, const wire::RobotState& s, const Actions& a, std::int64_t now) noexcept {
    if (a.beep_level != sent_beep_ || a.message_code != sent_code_) {
      (void)l.send_feedback(now, a.beep_level, a.message_code);
      sent_beep_ = a.beep_level;
      sent_code_ = a.message_code;
      ++feedback_requests;
    }
    if (a.set_monitor_speed && s.mode == wire::Mode::Auto) {
      const bool differs = !have_speed_ || a.monitor_speed_pct != sent_speed_pct_ ||
                           (s.monitor_speed_cmd_pct != a.monitor_speed_pct && now - sent_speed_ns_ > 200'000'000);
      if (differs) {
        (void)l.send_monitor_speed(now, a.monitor_speed_pct);
        have_speed_ = true;
        sent_speed_pct_ = a.monitor_speed_pct;
        sent_speed_ns_ = now;
        ++speed_requests;
      }
    }
    if (a.estop && !s.estop_latched && now - sent_estop_ns_ >= estop_resend_ns_) {
      (void)l.send_estop(now);
      sent_estop_ns_ = now;
      ++estop_requests;
    }
  }
  std::uint64_t feedback_requests = 0, speed_requests = 0, estop_requests = 0;

 private:
  std::uint8_t sent_beep_ = 0;
  std::uint16_t sent_code_ = 0;
  bool have_speed_ = false;
  double sent_speed_pct_ = 100.0;
  std::int64_t sent_speed_ns_ = 0;
  std::int64_t sent_estop_ns_ = INT64_MIN / 2;
  std::int64_t estop_resend_ns_;
};

void status_line(const link::LinkStats& st, const wire::RobotState* s, double t_s, bool connected) {
  if (s == nullptr) {
    std::fprintf(stderr, "\r[vigil-watchdog] t=%6.1fs %s, no state yet, heartbeats %" PRIu64 "      ", t_s,
                 connected ? "matched" : "discovering", st.heartbeats_sent);
    return;
  }
  std::fprintf(stderr,
               "\r[vigil-watchdog] t=%6.1fs seq %u rx %" PRIu64 " lost %" PRIu64 " hb %" PRIu64
               " rtt %.0f/%.0f us %s %s speed %5.1f%% hb-age %5.1f ms %s  ",
               t_s, s->seq, st.states_received, st.states_lost, st.heartbeats_sent, us(st.rtt_p50_ns),
               us(st.rtt_max_ns), wire::to_string(s->mode), wire::to_string(s->supervision), s->monitor_speed_eff_pct,
               static_cast<double>(s->heartbeat_age_ns) / 1e6,
               s->stop_reason != wire::StopReason::None ? wire::to_string(s->stop_reason) : "");
}

}  // namespace

int run(const RuntimeOptions& opt, Monitor& monitor, const std::atomic<bool>& stop) {
  // Before the link exists, so that Cyclone's threads inherit it: heartbeats must leave on time
  // even when the machine is busy.
  if (opt.rt_priority > 0) {
    sched_param sp{};
    sp.sched_priority = opt.rt_priority;
    const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
    if (!opt.quiet) {
      if (rc == 0) {
        std::fprintf(stderr, "[vigil-watchdog] SCHED_FIFO priority %d\n", opt.rt_priority);
      } else {
        std::fprintf(stderr, "[vigil-watchdog] real-time scheduling not permitted (%s): normal scheduling\n",
                     std::strerror(rc));
      }
    }
  }
  const std::int64_t t0 = mono_ns();
  auto created = link::WatchdogLink::create(opt.link, t0);
  if (!created) {
    std::fprintf(stderr, "vigil-watchdog: link: %s\n", created.error().message.c_str());
    return 1;
  }
  link::WatchdogLink& l = **created;
  if (!opt.quiet) {
    std::fprintf(stderr, "[vigil-watchdog] domain %u, DDS config: %s, monitor: %s\n", opt.link.link.domain_id,
                 l.dds_config().origin.c_str(), monitor.name());
    if (opt.link.link.plan.active(wire::Direction::Tx) || opt.link.link.plan.active(wire::Direction::Rx)) {
      std::fprintf(stderr, "[vigil-watchdog] link impairment: %s\n", wire::describe(opt.link.link.plan).c_str());
    }
  }
  const std::int64_t end_ns =
      opt.duration_s > 0 ? t0 + static_cast<std::int64_t>(opt.duration_s * 1e9) : INT64_MAX;
  const auto status_every = static_cast<std::int64_t>(opt.status_interval_s * 1e9);
  std::int64_t next_status = t0;
  wire::RobotState latest{};
  bool have_latest = false;
  ActionSender sender(opt.link.heartbeat_period_ns / 2);
  std::uint64_t acks_seen = 0, monitor_calls = 0, monitor_estops = 0;
  std::uint8_t max_beep = 0;
  double min_speed_target = 100.0;

  std::int64_t now = t0;
  while (!stop.load(std::memory_order_relaxed) && now < end_ns) {
    const std::int64_t wake = std::min({l.next_due_ns(), end_ns, next_status});
    l.wait(wake);
    now = mono_ns();
    wire::RobotState s;
    while (l.next_state(now, s)) {
      const link::LinkStats st = l.stats(now);
      const Actions a = monitor.on_state(s, st, now);
      ++monitor_calls;
      if (a.estop) ++monitor_estops;
      if (a.beep_level > max_beep) max_beep = a.beep_level;
      if (a.set_monitor_speed && a.monitor_speed_pct < min_speed_target) min_speed_target = a.monitor_speed_pct;
      sender.apply(l, s, a, now);
      latest = s;
      have_latest = true;
    }
    wire::Ack ack;
    while (l.next_ack(now, ack)) ++acks_seen;
    l.service(now);
    if (!opt.quiet && now >= next_status) {
      status_line(l.stats(now), have_latest ? &latest : nullptr, static_cast<double>(now - t0) / 1e9, l.connected());
      next_status = now + status_every;
    }
  }
  if (!opt.quiet) std::fputc('\n', stderr);

  const link::LinkStats st = l.stats(now);
  const link::WireCounters wc = l.counters();
  const double duration_s = static_cast<double>(now - t0) / 1e9;
  if (!opt.quiet) {
    std::fprintf(stderr,
                 "[vigil-watchdog] %.1f s: states %" PRIu64 " (lost %" PRIu64 ", duplicate %" PRIu64 ", stale %" PRIu64
                 "), heartbeats %" PRIu64 ", rtt p50 %.0f us p99 %.0f us max %.0f us\n",
                 duration_s, st.states_received, st.states_lost, st.states_duplicate, st.states_stale,
                 st.heartbeats_sent, us(st.rtt_p50_ns), us(st.rtt_p99_ns), us(st.rtt_max_ns));
  }
  monitor.at_exit();
  if (!opt.report_file.empty()) {
    const auto imp = [](const wire::ImpairmentStats& x) {
      return nlohmann::json{{"offered", x.offered},         {"delivered", x.delivered},
                            {"lost", x.lost},               {"outage_dropped", x.outage_dropped},
                            {"duplicated", x.duplicated},   {"reordered", x.reordered},
                            {"overflow", x.overflow}};
    };
    nlohmann::json j;
    j["duration_s"] = duration_s;
    j["states_received"] = st.states_received;
    j["states_lost"] = st.states_lost;
    j["states_duplicate"] = st.states_duplicate;
    j["states_stale"] = st.states_stale;
    j["controller_restarts"] = st.controller_restarts;
    j["heartbeats_sent"] = st.heartbeats_sent;
    j["requests_sent"] = st.requests_sent;
    j["acks_received"] = acks_seen;
    j["acks_accepted"] = st.acks_accepted;
    j["acks_rejected"] = st.acks_rejected;
    j["rtt_us"] = {{"p50", us(st.rtt_p50_ns)},
                   {"p99", us(st.rtt_p99_ns)},
                   {"max", us(st.rtt_max_ns)},
                   {"mean", l.rtt().mean_ns() / 1000.0},
                   {"count", l.rtt().count()}};
    j["link"] = {{"domain", opt.link.link.domain_id},
                 {"dds_config", l.dds_config().origin},
                 {"heartbeat_period_ms", static_cast<double>(opt.link.heartbeat_period_ns) / 1e6},
                 {"impairment", wire::describe(opt.link.link.plan)},
                 {"tx", imp(wc.tx)},
                 {"rx", imp(wc.rx)},
                 {"write_errors", wc.write_errors},
                 {"take_errors", wc.take_errors},
                 {"malformed", wc.malformed},
                 {"heartbeat_echo_unknown", wc.heartbeat_echo_unknown},
                 {"controller_bindings", wc.controller_bindings},
                 {"controller_lost", wc.controller_lost},
                 {"controller_ended", wc.controller_ended},
                 {"controller_intruders", wc.controller_intruders},
                 {"foreign_states", wc.foreign_states},
                 {"unknown_writer", wc.unknown_writer},
                 {"state_ring_overflow", wc.state_ring_overflow}};
    {
      nlohmann::json rj = nlohmann::json::object();
      for (std::size_t r = 1; r < wire::kRejectReasons; ++r) {
        rj[wire::to_string(static_cast<wire::RejectReason>(r))] = wc.rejected[r];
      }
      j["link"]["rejected"] = rj;
    }
    j["monitor_name"] = monitor.name();
    j["monitor_calls"] = monitor_calls;
    j["feedback_requests"] = sender.feedback_requests;
    j["speed_requests"] = sender.speed_requests;
    j["estop_requests"] = sender.estop_requests;
    j["monitor_estop_samples"] = monitor_estops;
    j["max_beep_level"] = max_beep;
    j["min_monitor_speed_target_pct"] = min_speed_target;
    if (have_latest) {
      j["last_state"] = {{"seq", latest.seq},
                         {"mode", wire::to_string(latest.mode)},
                         {"supervision", wire::to_string(latest.supervision)},
                         {"stop_reason", wire::to_string(latest.stop_reason)},
                         {"monitor_speed_eff_pct", latest.monitor_speed_eff_pct},
                         {"instructions_done", latest.instructions_done}};
    }
    monitor.write_report(j);
    std::ofstream out(opt.report_file);
    out << j.dump(2) << "\n";
    if (!out) {
      std::fprintf(stderr, "vigil-watchdog: %s: cannot write the report\n", opt.report_file.c_str());
      return 1;
    }
  }
  return 0;
}

}  // namespace vigil::watchdog
