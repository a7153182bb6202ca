// Heartbeat script: periodic heartbeats with timed gaps, delays and a final stop.
#include "vigil/sim/heartbeat_script.hpp"

#include <cmath>
#include <sstream>

#include "vigil/program/line_text.hpp"

namespace vigil::sim {
namespace text = program::text;

const char* to_string(HeartbeatScriptError e) noexcept {
  switch (e) {
    case HeartbeatScriptError::FileNotFound:
      return "file not found";
    case HeartbeatScriptError::Syntax:
      return "syntax error";
    case HeartbeatScriptError::OutOfRange:
      return "value out of range";
  }
  return "unknown heartbeat script error";
}

namespace {
using Err = Error<HeartbeatScriptError>;
std::int64_t s2ns(double s) { return static_cast<std::int64_t>(std::llround(s * 1e9)); }
std::string fmt(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}
}  // namespace

Result<HeartbeatScript, Error<HeartbeatScriptError>> parse_heartbeat_script_text(
    const std::string& text, const std::string& origin) {
  HeartbeatScript s;
  double max_delay_ms = 0.0;
  std::size_t max_delay_line = 0;
  const auto ls = text::lines(text);
  for (std::size_t i = 0; i < ls.size(); ++i) {
    const std::size_t n = i + 1;
    auto err = [&](HeartbeatScriptError c, const std::string& why) {
      return Err{c, origin + ":" + std::to_string(n) + ": " + why};
    };
    std::string_view l = text::trim(text::strip_comment(text::strip_comment(ls[i], '#'), ';'));
    if (l.empty()) continue;
    const auto w = text::words(l);
    const std::string cmd = text::upper(w[0]);
    std::vector<double> v;
    for (std::size_t k = 1; k < w.size(); ++k) {
      const auto x = text::number(w[k]);
      if (!x) return err(HeartbeatScriptError::Syntax, "'" + w[k] + "' is not a number");
      v.push_back(*x);
    }
    auto want = [&](std::size_t c, const char* usage) -> std::optional<Err> {
      if (v.size() != c) return err(HeartbeatScriptError::Syntax, std::string("usage: ") + usage);
      return std::nullopt;
    };
    auto window = [&](double start_s, double dur_s) -> std::optional<Err> {
      if (start_s < 0.0 || start_s > 1e6) {
        return err(HeartbeatScriptError::OutOfRange,
                   "start " + fmt(start_s) + " s is outside [0, 1e6]");
      }
      if (dur_s <= 0.0 || dur_s > 1e6) {
        return err(HeartbeatScriptError::OutOfRange,
                   "duration " + fmt(dur_s) + " s is outside (0, 1e6]");
      }
      return std::nullopt;
    };
    if (cmd == "PERIOD") {
      if (auto e = want(1, "period MS")) return *e;
      if (v[0] < 1.0 || v[0] > 10000.0) {
        return err(HeartbeatScriptError::OutOfRange,
                   "period " + fmt(v[0]) + " ms is outside [1, 10000]");
      }
      s.period_ns = s2ns(v[0] * 1e-3);
    } else if (cmd == "START") {
      if (auto e = want(1, "start S")) return *e;
      if (v[0] < 0.0 || v[0] > 1e6) {
        return err(HeartbeatScriptError::OutOfRange,
                   "start " + fmt(v[0]) + " s is outside [0, 1e6]");
      }
      s.start_ns = s2ns(v[0]);
    } else if (cmd == "STOP") {
      if (auto e = want(1, "stop S")) return *e;
      if (v[0] < 0.0 || v[0] > 1e6) {
        return err(HeartbeatScriptError::OutOfRange,
                   "stop " + fmt(v[0]) + " s is outside [0, 1e6]");
      }
      s.stop_ns = s2ns(v[0]);
    } else if (cmd == "GAP") {
      if (auto e = want(2, "gap START_S DURATION_S")) return *e;
      if (auto e = window(v[0], v[1])) return *e;
      s.gaps.push_back({s2ns(v[0]), s2ns(v[0] + v[1]), 0});
    } else if (cmd == "DELAY") {
      if (auto e = want(3, "delay START_S DURATION_S MS")) return *e;
      if (auto e = window(v[0], v[1])) return *e;
      if (v[2] <= 0.0 || v[2] > 10000.0) {
        return err(HeartbeatScriptError::OutOfRange,
                   "delay " + fmt(v[2]) + " ms is outside (0, 10000]");
      }
      if (v[2] > max_delay_ms) {
        max_delay_ms = v[2];
        max_delay_line = n;
      }
      s.delays.push_back({s2ns(v[0]), s2ns(v[0] + v[1]), s2ns(v[2] * 1e-3)});
    } else {
      return err(HeartbeatScriptError::Syntax,
                 "unknown command '" + w[0] + "' (period, start, stop, gap, delay)");
    }
  }
  // Heartbeats in flight must fit the fixed delay queue.
  const double in_flight = max_delay_ms * 1e6 / static_cast<double>(s.period_ns) + 2.0;
  if (in_flight > static_cast<double>(kLinkQueueCapacity)) {
    return Err{HeartbeatScriptError::OutOfRange,
               origin + ":" + std::to_string(max_delay_line) + ": delay " + fmt(max_delay_ms) +
                   " ms holds more than " + std::to_string(kLinkQueueCapacity) +
                   " heartbeats in flight at this period"};
  }
  return s;
}

Result<HeartbeatScript, Error<HeartbeatScriptError>> parse_heartbeat_script(
    const std::filesystem::path& file) {
  auto t = text::read_file(file.string(), kMaxScriptFileBytes);
  if (!t) return Err{HeartbeatScriptError::FileNotFound, "heartbeat script " + t.error().message};
  return parse_heartbeat_script_text(*t, file.string());
}

ScriptedHeartbeatLink::ScriptedHeartbeatLink(const HeartbeatScript& script,
                                             std::uint32_t publish_every_cycles)
    : script_(script),
      publish_every_(publish_every_cycles == 0 ? 1 : publish_every_cycles),
      next_send_ns_(script.start_ns) {}

void ScriptedHeartbeatLink::poll(
    std::int64_t now_ns,
    FixedVector<firmware::HostMessage, kMaxHostMessagesPerCycle>& inbox) noexcept {
  // Send everything due by now (bounded: one per period since the last call, capped).
  for (int guard = 0; next_send_ns_ <= now_ns && guard < 100000; ++guard) {
    const std::int64_t t = next_send_ns_;
    next_send_ns_ += script_.period_ns;
    if (t >= script_.stop_ns) {
      next_send_ns_ = INT64_MAX;
      break;
    }
    bool gap = false;
    for (const auto& g : script_.gaps) gap = gap || (t >= g.start_ns && t < g.end_ns);
    if (gap) continue;
    std::int64_t delay = 0;
    for (const auto& d : script_.delays) {
      if (t >= d.start_ns && t < d.end_ns && d.delay_ns > delay) delay = d.delay_ns;
    }
    ++seq_;
    if (!pending_.push_back(Pending{t + delay, t, seq_, state_seq_})) ++dropped_;
  }
  // Deliver in arrival order (ties: sending order), as many as the inbox takes.
  while (!inbox.full()) {
    std::size_t best = pending_.size();
    for (std::size_t i = 0; i < pending_.size(); ++i) {
      if (pending_[i].deliver_ns > now_ns) continue;
      if (best == pending_.size() || pending_[i].deliver_ns < pending_[best].deliver_ns ||
          (pending_[i].deliver_ns == pending_[best].deliver_ns &&
           pending_[i].seq < pending_[best].seq)) {
        best = i;
      }
    }
    if (best == pending_.size()) break;
    firmware::HostMessage m;
    m.kind = firmware::HostMessageKind::Heartbeat;
    m.seq = pending_[best].seq;
    m.send_time_ns = pending_[best].send_ns;
    m.last_state_seq = pending_[best].last_state_seq;
    (void)inbox.push_back(m);
    pending_.erase(best);
  }
}

std::uint32_t ScriptedHeartbeatLink::publish(std::int64_t, const firmware::StepOutput&) noexcept {
  if (cycles_++ % publish_every_ != 0) return 0;
  return ++state_seq_;
}

}  // namespace vigil::sim
