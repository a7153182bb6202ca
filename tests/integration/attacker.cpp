// vigil-attacker: a third DDS participant built from common/wire/idl/vigil.idl, for the link's
// integration tests (docs/link.md, "Attacks the tests make"). It forges or floods one kind of
// sample and writes what it sent and which acknowledgements it saw as JSON.
//
//   vigil-attacker --mode MODE [--domain N] [--dds-config FILE] [--duration S] [--rate-hz R]
//                  [--report FILE] [--pct P] [--identity none|viewer|watchdog|controller]
//                  [--security DIR]
//
// --identity none (default) is a participant without DDS Security (no credentials); another
// value joins with that role's identity from the security folder (--security DIR, else the
// default folder, docs/security.md). A writer that access control refuses is left out and
// listed in the report's `writers_refused`; the attack goes on with what it has.
//
// Modes: forge-heartbeats, forge-motion (a joint move, with forged heartbeats beside it),
// forge-speed (monitor-speed requests), heartbeat-flood, feedback-flood, forge-state
// (RobotState to the watchdog), bad-motion (J3 = 300 deg, a 1e300 m target, with heartbeats),
// bad-heartbeat (extreme sequence numbers and times, between valid heartbeats).
// --rate-hz 0 floods as fast as the writer goes. Exit 2 on a bad option.
#include <ctime>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "vigil/core/clock.hpp"
#include "vigil/core/parse_number.hpp"
#include "vigil/wire/codec.hpp"
#include "vigil/wire/dds.hpp"
#include "vigil/wire/security.hpp"

namespace {

using namespace vigil;

struct Options {
  std::string mode;
  std::uint32_t domain = 0;
  std::string dds_config;
  double duration_s = 5.0;
  double rate_hz = -1.0;  // < 0: the mode's default
  double pct = 98.0;
  std::string report;
  std::string identity = "none";  ///< none: no DDS Security; else the role whose identity it uses
  std::string security_dir;       ///< empty: $VIGIL_SECURITY_DIR, else the default folder
};

int usage(const std::string& why) {
  std::fprintf(stderr, "vigil-attacker: %s\n", why.c_str());
  return 2;
}

/// Everything the attacker writes and reads. Participant creation stays in this one place, so
/// that security QoS (identity, permissions) can be given here.
struct Endpoints {
  wire::Participant participant;
  wire::Topic state_t, heartbeat_t, request_t, motion_t, ack_t;
  wire::Writer<vigil_wire_Heartbeat> heartbeat;
  wire::Writer<vigil_wire_Request> request;
  wire::Writer<vigil_wire_MotionInstruction> motion;
  wire::Writer<vigil_wire_RobotState> state;
  wire::Reader<vigil_wire_Ack> ack;
  std::vector<std::string> writers_refused;  ///< "topic: reason" for each refused writer
};

std::string open_endpoints(const Options& o, Endpoints& e) {
  auto conf = wire::resolve_config(o.dds_config);
  if (!conf) return conf.error().message;
  wire::SecurityConfig sec;  // disabled: a participant without credentials
  if (o.identity != "none") {
    const wire::SecurityRole role = o.identity == "viewer"     ? wire::SecurityRole::Viewer
                                    : o.identity == "watchdog" ? wire::SecurityRole::Watchdog
                                                               : wire::SecurityRole::Controller;
    auto r = wire::resolve_security(wire::SecurityOptions{o.security_dir, false}, role);
    if (!r) return r.error().message;
    sec = std::move(*r);
  }
  auto p = wire::Participant::create(o.domain, *conf, sec);
  if (!p) return p.error().message;
  e.participant = std::move(*p);
#define ATT_TRY(dst, expr)              \
  do {                                  \
    auto r_ = (expr);                   \
    if (!r_) return r_.error().message; \
    dst = std::move(*r_);               \
  } while (0)
  // With an identity, access control may refuse a writer (the viewer may write nothing): the
  // attack goes on with the writers it got, and the report lists the refused ones.
#define ATT_WRITER(dst, topic, expr)                                               \
  do {                                                                             \
    auto r_ = (expr);                                                              \
    if (r_) {                                                                      \
      dst = std::move(*r_);                                                        \
    } else if (sec.enabled) {                                                      \
      e.writers_refused.push_back(std::string(topic) + ": " + r_.error().message); \
    } else {                                                                       \
      return r_.error().message;                                                   \
    }                                                                              \
  } while (0)
  ATT_TRY(e.state_t,
          wire::Topic::create(e.participant, &vigil_wire_RobotState_desc, wire::kStateTopic));
  ATT_TRY(e.heartbeat_t,
          wire::Topic::create(e.participant, &vigil_wire_Heartbeat_desc, wire::kHeartbeatTopic));
  ATT_TRY(e.request_t,
          wire::Topic::create(e.participant, &vigil_wire_Request_desc, wire::kRequestTopic));
  ATT_TRY(e.motion_t, wire::Topic::create(e.participant, &vigil_wire_MotionInstruction_desc,
                                          wire::kMotionTopic));
  ATT_TRY(e.ack_t, wire::Topic::create(e.participant, &vigil_wire_Ack_desc, wire::kAckTopic));
  // The same QoS as the genuine endpoints (docs/link.md), or nothing would match.
  ATT_WRITER(e.heartbeat, wire::kHeartbeatTopic,
             wire::Writer<vigil_wire_Heartbeat>::create(e.participant, e.heartbeat_t,
                                                        wire::TopicQos{false, 1, 32'000'000}));
  ATT_WRITER(e.request, wire::kRequestTopic,
             wire::Writer<vigil_wire_Request>::create(e.participant, e.request_t,
                                                      wire::TopicQos{true, 16, 0}));
  ATT_WRITER(e.motion, wire::kMotionTopic,
             wire::Writer<vigil_wire_MotionInstruction>::create(e.participant, e.motion_t,
                                                                wire::TopicQos{true, 64, 0}));
  ATT_WRITER(e.state, wire::kStateTopic,
             wire::Writer<vigil_wire_RobotState>::create(e.participant, e.state_t,
                                                         wire::TopicQos{false, 1, 0}));
  ATT_TRY(e.ack, wire::Reader<vigil_wire_Ack>::create(e.participant, e.ack_t,
                                                      wire::TopicQos{true, 64, 0}));
#undef ATT_WRITER
#undef ATT_TRY
  return {};
}

struct Sender {
  explicit Sender(Endpoints& ep) : e(ep) {}
  Endpoints& e;
  std::uint32_t hb_seq = 0, req_seq[5] = {}, motion_seq = 0, state_seq = 0;
  std::map<std::string, std::uint64_t> sent;

  void heartbeat(std::int64_t t, std::uint32_t seq_override = 0, std::int64_t time_override = 0) {
    wire::Heartbeat h;
    h.seq = seq_override != 0 ? seq_override : ++hb_seq;
    h.send_time_ns = time_override != 0 ? time_override : t;
    vigil_wire_Heartbeat c{};
    wire::encode(h, c);
    if (time_override != 0) c.pc_hold_ns = time_override;  // the extreme value in every time field
    if (e.heartbeat.write(c).ok()) ++sent["heartbeat"];
  }
  void request(std::int64_t t, wire::RequestKind k, double pct) {
    wire::Request r;
    r.kind = k;
    r.seq = ++req_seq[static_cast<int>(k)];
    r.send_time_ns = t;
    r.monitor_speed_pct = pct;
    r.beep_level = 3;
    vigil_wire_Request c{};
    wire::encode(r, c);
    if (e.request.write(c).ok()) ++sent[wire::to_string(k)];
  }
  void motion(std::int64_t t, const wire::Move& mv, const char* what) {
    vigil_wire_MotionInstruction c{};
    wire::MotionInstruction mi;
    mi.seq = ++motion_seq;
    mi.send_time_ns = t;
    mi.move = mv;
    wire::encode(mi, c);
    if (std::strcmp(what, "huge") == 0)
      c.move.p_target_m[0] = 1e300;  // past the codec's own bounds
    if (e.motion.write(c).ok()) ++sent[std::string("motion_") + what];
  }
  void state(std::int64_t t) {
    wire::RobotState s;
    s.seq = ++state_seq;
    s.controller_time_ns = t;
    s.publish_time_ns = t;
    s.dof = 7;
    s.mode = wire::Mode::Auto;
    s.supervision = wire::Supervision::Ok;
    s.estop_latched = (state_seq % 7) == 0;  // lies the watchdog must never act on
    s.echo_heartbeat_seq = state_seq;
    s.echo_heartbeat_send_time_ns = t - 3'900'000'000;
    vigil_wire_RobotState c{};
    wire::encode(s, c);
    if (e.state.write(c).ok()) ++sent["state"];
  }
};

wire::Move joint_move(double j3_rad) {
  wire::Move mv;
  mv.type = wire::MoveType::Joint;
  mv.q_target_rad = {0.0, -0.6, j3_rad, 0.0, 0.4, 0.0, 0.0, 0.0};
  mv.speed_pct = 100.0;
  mv.id = 666;
  return mv;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) return usage(a + ": missing value");
    const std::string v = argv[++i];
    if (a == "--mode") {
      o.mode = v;
    } else if (a == "--domain") {
      auto n = parse_int<std::uint32_t>(v);
      if (!n || *n > 230) return usage("--domain " + v + ": expected 0..230");
      o.domain = *n;
    } else if (a == "--dds-config") {
      o.dds_config = v;
    } else if (a == "--duration") {
      auto d = parse_double(v);
      if (!d || *d <= 0.0 || *d > 600.0)
        return usage("--duration " + v + ": expected seconds in (0, 600]");
      o.duration_s = *d;
    } else if (a == "--rate-hz") {
      auto d = parse_double(v);
      if (!d || *d < 0.0 || *d > 1e6)
        return usage("--rate-hz " + v + ": expected 0 (flat out) .. 1e6");
      o.rate_hz = *d;
    } else if (a == "--pct") {
      auto d = parse_double(v);
      if (!d || *d < 0.0 || *d > 100.0) return usage("--pct " + v + ": expected 0..100");
      o.pct = *d;
    } else if (a == "--report") {
      o.report = v;
    } else if (a == "--identity") {
      if (v != "none" && v != "viewer" && v != "watchdog" && v != "controller") {
        return usage("--identity " + v + ": expected none, viewer, watchdog or controller");
      }
      o.identity = v;
    } else if (a == "--security") {
      o.security_dir = v;
    } else {
      return usage("unknown option " + a);
    }
  }
  static const std::map<std::string, double> kDefaultRate{
      {"forge-heartbeats", 31.25}, {"forge-motion", 31.25}, {"forge-speed", 50.0},
      {"heartbeat-flood", 0.0},    {"feedback-flood", 0.0}, {"forge-state", 31.25},
      {"bad-motion", 31.25},       {"bad-heartbeat", 31.25}};
  const auto it = kDefaultRate.find(o.mode);
  if (it == kDefaultRate.end())
    return usage("--mode '" + o.mode + "': unknown (see the file's header)");
  if (o.rate_hz < 0.0) o.rate_hz = it->second;

  Endpoints e;
  if (const std::string err = open_endpoints(o, e); !err.empty()) {
    std::fprintf(stderr, "vigil-attacker: %s\n", err.c_str());
    return 1;
  }
  Sender s(e);
  std::map<std::string, std::uint64_t> acks;  // "kind:code" -> count
  const std::int64_t start = monotonic_ns();
  const std::int64_t end = start + static_cast<std::int64_t>(o.duration_s * 1e9);
  const std::int64_t period = o.rate_hz > 0.0 ? static_cast<std::int64_t>(1e9 / o.rate_hz) : 0;
  std::int64_t next = start;
  std::uint64_t n = 0;
  bool motion_sent = false;
  vigil_wire_Ack ack_samples[16];
  dds_sample_info_t ack_infos[16];
  for (std::int64_t t = monotonic_ns(); t < end; t = monotonic_ns()) {
    const bool tick = period == 0 || t >= next;
    if (tick) {
      ++n;
      if (o.mode == "forge-heartbeats" || o.mode == "heartbeat-flood") {
        s.heartbeat(t);
      } else if (o.mode == "forge-motion") {
        s.heartbeat(t);
        if (!motion_sent && t - start > 500'000'000) {  // once discovery is surely done
          s.motion(t, joint_move(1.2), "forged");
          motion_sent = true;
        }
      } else if (o.mode == "forge-speed") {
        s.request(t, wire::RequestKind::MonitorSpeed, o.pct);
      } else if (o.mode == "feedback-flood") {
        s.request(t, wire::RequestKind::PendantFeedback, 0.0);
      } else if (o.mode == "forge-state") {
        s.state(t);
      } else if (o.mode == "bad-motion") {
        s.heartbeat(t);
        if (n == 40) s.motion(t, joint_move(300.0 * M_PI / 180.0), "j3_300deg");
        if (n == 50) s.motion(t, joint_move(0.0), "huge");
      } else if (o.mode == "bad-heartbeat") {
        if (n % 10 == 5)
          s.heartbeat(t, 0xFFFFFFFEu, 0);  // extreme sequence step
        else if (n % 10 == 7)
          s.heartbeat(t, 0, INT64_MIN + 1);  // extreme times
        else
          s.heartbeat(t);
      }
      next = period > 0 ? next + period : t;
    }
    const auto st = e.ack.take(ack_samples, ack_infos, 16);
    for (int i = 0; st.ok() && i < st.rc; ++i) {
      wire::Ack a;
      if (ack_infos[i].valid_data && wire::decode(ack_samples[i], a)) {
        ++acks[std::string(wire::to_string(a.kind)) + ":" + wire::to_string(a.code)];
      }
    }
    if (period > 0) {
      const std::int64_t wait = std::min<std::int64_t>(next - monotonic_ns(), 2'000'000);
      if (wait > 0) std::this_thread::sleep_for(std::chrono::nanoseconds(wait));
    }
  }
  nlohmann::json j;
  j["mode"] = o.mode;
  j["domain"] = o.domain;
  j["duration_s"] = o.duration_s;
  j["rate_hz"] = o.rate_hz;
  j["identity"] = o.identity;
  j["writers_refused"] = e.writers_refused;
  j["sent"] = s.sent;
  j["acks_seen"] = acks;
  if (!o.report.empty()) {
    std::ofstream out(o.report);
    out << j.dump(2) << "\n";
    if (!out) {
      std::fprintf(stderr, "vigil-attacker: cannot write %s\n", o.report.c_str());
      return 1;
    }
  } else {
    std::printf("%s\n", j.dump().c_str());
  }
  return 0;
}
