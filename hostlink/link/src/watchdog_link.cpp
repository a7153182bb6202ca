// PC side of the link (see watchdog_link.hpp).
#include "vigil/link/watchdog_link.hpp"

#include "vigil/core/fixed_fifo.hpp"
#include "vigil/wire/writer_identity.hpp"

#include <algorithm>
#include <array>
#include <cstring>
#include <ctime>
#include <mutex>

#include "vigil/wire/spsc_ring.hpp"

#include "vigil/wire/codec.hpp"
#include "vigil/wire/sequence.hpp"

namespace vigil::link {

const char* to_string(LinkError e) noexcept {
  switch (e) {
    case LinkError::Dds:
      return "dds";
    case LinkError::BadConfig:
      return "bad_config";
    case LinkError::Security:
      return "security";
  }
  return "invalid";
}

namespace {

enum RxTopic : std::uint8_t { kRxState = 0, kRxAck = 1 };
enum TxTopic : std::uint8_t { kTxHeartbeat = 0, kTxRequest = 1, kTxMotion = 2 };

struct RxPacket {
  std::uint8_t topic = kRxState;
  std::uint64_t writer = 0;
  std::uint64_t epoch =
      0;  ///< state: the binding it arrived under (a new binding restarts the sequence)
  std::int64_t arrival_ns =
      0;  ///< state: taken from DDS (listener, PC CLOCK_MONOTONIC); 0: unknown
  std::int64_t offered_ns = 0;  ///< handed to the rx channel (a fault delay counts from here)
  union {
    vigil_wire_RobotState state;
    vigil_wire_Ack ack;
  } u{};
};
struct TxPacket {
  std::uint8_t topic = kTxHeartbeat;
  union {
    vigil_wire_Heartbeat heartbeat;
    vigil_wire_Request request;
    vigil_wire_MotionInstruction motion;
  } u{};
};

Error<LinkError> dds_fail(const Error<wire::DdsError>& e) { return {LinkError::Dds, e.message}; }

std::int64_t mono_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

/// One controller at a time. Runs on Cyclone's threads only (the state reader's listeners),
/// under its own mutex: the watchdog loop never waits for it except in counters().
struct ControllerBinding {
  std::mutex mu;
  std::int64_t live_ns = 100'000'000, lost_ns = 1'000'000'000;
  std::uint64_t bound = 0, bound_writer = 0, first = 0, epoch = 0;
  std::int64_t last_ns = 0;
  wire::RecentHandles<kMaxIntruders> intruders{};
  /// State writers that left the domain: a late sample of theirs never binds a controller
  /// that is gone (its successor would be taken for an intruder).
  wire::RecentHandles<kMaxIntruders> ended_writers{};
  wire::WriterIdentityCache<16> writers{};
  WireCounters c{};
  std::uint64_t restarts = 0;

  bool intruder(std::uint64_t p) const noexcept { return intruders.contains(p); }
  /// True when a state of `writer` (participant p) arriving at t is the bound controller's.
  bool admit(std::uint64_t writer, std::uint64_t p, const std::array<std::uint8_t, 16>& guid,
             std::int64_t t) noexcept {
    if (bound != 0 && t - last_ns > lost_ns) {  // silent too long: the next one may bind
      bound = 0;
      ++c.controller_lost;
    }
    if (bound == 0) {
      if (intruder(p) || ended_writers.contains(writer)) {
        ++c.foreign_states;
        return false;
      }
      bound = p;
      ++epoch;
      ++c.controller_bindings;
      if (first == 0)
        first = p;
      else if (p != first)
        ++restarts;
      first = p;
      c.bound_guid = guid;
    }
    if (p != bound) {
      ++c.foreign_states;
      if (t - last_ns <= live_ns && intruders.insert(p)) ++c.controller_intruders;
      return false;
    }
    bound_writer = writer;
    last_ns = t;
    return true;
  }
};

}  // namespace

struct WatchdogLink::Impl {
  // Declared first, destroyed last: deleting the participant deletes every child entity.
  wire::Participant participant;
  wire::Topic state_topic, heartbeat_topic, request_topic, motion_topic, ack_topic,
      diagnostics_topic;
  wire::Reader<vigil_wire_RobotState> state_reader;
  wire::Reader<vigil_wire_Ack> ack_reader;
  wire::Writer<vigil_wire_Heartbeat> heartbeat_writer;
  wire::Writer<vigil_wire_Request> request_writer;
  wire::Writer<vigil_wire_MotionInstruction> motion_writer;
  wire::Writer<vigil_wire_Diagnostics> diagnostics_writer;
  vigil_wire_Diagnostics diagnostics_sample{};  ///< encoded into, reused (no heap per sample)
  wire::Entity waitset;
  wire::Entity wake;  ///< guard condition: the state listener took something
  ControllerBinding binding;
  wire::SpscRing<RxPacket, kStateRxRingCapacity>
      state_ring{};  ///< bound controller's states (listener -> loop)
  std::uint64_t epoch_seen = 0;

  /// Cyclone thread: every state is taken on arrival (a flood cannot overwrite the genuine one
  /// in the reader's history), the foreign ones dropped, the bound controller's queued.
  static void on_state(dds_entity_t reader, void* arg) {
    auto& m = *static_cast<Impl*>(arg);
    vigil_wire_RobotState samples[4];
    dds_sample_info_t infos[4];
    void* ptrs[4] = {&samples[0], &samples[1], &samples[2], &samples[3]};
    bool any = false;
    for (;;) {
      const dds_return_t n = dds_take(reader, ptrs, infos, 4, 4);
      if (n <= 0) break;
      const std::int64_t t = mono_ns();
      const std::lock_guard<std::mutex> lock(m.binding.mu);
      for (dds_return_t i = 0; i < n; ++i) {
        if (!infos[i].valid_data) continue;
        std::array<std::uint8_t, 16> guid{};
        const std::uint64_t p =
            m.binding.writers.participant_of(reader, infos[i].publication_handle, guid);
        if (p == 0) {
          ++m.binding.c.unknown_writer;
          continue;
        }
        if (!m.binding.admit(infos[i].publication_handle, p, guid, t)) continue;
        RxPacket pk;
        pk.topic = kRxState;
        pk.writer = infos[i].publication_handle;
        pk.epoch = m.binding.epoch;
        pk.arrival_ns = t;
        pk.u.state = samples[i];
        if (!m.state_ring.push(pk)) ++m.binding.c.state_ring_overflow;
        any = true;
      }
    }
    if (any && dds_set_guardcondition(m.wake.handle(), true) < 0) {
      ++m.binding.c.dds_errors;  // the loop still wakes at its own deadline
    }
  }
  static void on_state_matched(dds_entity_t, const dds_subscription_matched_status_t st,
                               void* arg) {
    auto& m = *static_cast<Impl*>(arg);
    if (st.current_count_change >= 0) return;
    const std::lock_guard<std::mutex> lock(m.binding.mu);
    (void)m.binding.ended_writers.insert(st.last_publication_handle);
    if (m.binding.bound != 0 && st.last_publication_handle == m.binding.bound_writer) {
      m.binding.bound = 0;
      ++m.binding.c.controller_ended;
    }
  }
  wire::FaultChannel<RxPacket> rx;
  wire::FaultChannel<TxPacket> tx;
  FixedFifo<wire::RobotState, 64> states;
  /// Per queued state: when it was due for processing (arrival + the rx fault delay).
  FixedFifo<std::int64_t, 64> state_due_ns;
  /// Requests awaiting their acknowledgement (kind, seq, send time); the oldest is dropped when
  /// full.
  struct Pending {
    wire::RequestKind kind = wire::RequestKind::MonitorSpeed;
    std::uint32_t seq = 0;
    std::int64_t sent_ns = 0;
    bool used = false;
  };
  std::array<Pending, kMaxPendingRequests> pending{};
  std::size_t pending_next = 0;
  FixedFifo<wire::Ack, 64> acks;
  /// Heartbeats sent (seq -> send time), to recognise this process's echoes.
  std::array<std::pair<std::uint32_t, std::int64_t>, 128> sent{};
  WireCounters counters{};
  std::array<vigil_wire_RobotState, 8> take_states{};
  std::array<vigil_wire_Ack, 8> take_acks{};
  std::array<dds_sample_info_t, 8> infos{};

  // Set-up steps of create(), in order.
  Status<Error<LinkError>> create_topics();
  Status<Error<LinkError>> create_state_reader();
  Status<Error<LinkError>> create_endpoints(std::int64_t heartbeat_period_ns);
  /// The viewers' writer; the error says why the watchdog runs without diagnostics.
  Status<Error<LinkError>> create_diagnostics_writer();
};

namespace {
// QoS per topic: docs/link.md, "Topics and QoS".
constexpr wire::TopicQos kStateQos{false, 1, 0};
constexpr wire::TopicQos kRequestQos{true, 16, 0};
constexpr wire::TopicQos kMotionQos{true, 64, 0};
constexpr wire::TopicQos kAckQos{true, 64, 0};
constexpr wire::TopicQos kDiagnosticsQos{false, 1, 0};  // best effort: a write never blocks

/// Moves a created entity into dst, or says why it could not be created.
template <typename T, typename R>
[[nodiscard]] bool take_into(T& dst, R&& r, Status<Error<LinkError>>& st) {
  if (!st.ok()) return false;
  if (!r) {
    st = dds_fail(r.error());
    return false;
  }
  dst = std::move(*r);
  return true;
}
}  // namespace

Status<Error<LinkError>> WatchdogLink::Impl::create_topics() {
  Status<Error<LinkError>> st;
  (void)take_into(state_topic,
                  wire::Topic::create(participant, &vigil_wire_RobotState_desc, wire::kStateTopic),
                  st);
  (void)take_into(
      heartbeat_topic,
      wire::Topic::create(participant, &vigil_wire_Heartbeat_desc, wire::kHeartbeatTopic), st);
  (void)take_into(request_topic,
                  wire::Topic::create(participant, &vigil_wire_Request_desc, wire::kRequestTopic),
                  st);
  (void)take_into(
      motion_topic,
      wire::Topic::create(participant, &vigil_wire_MotionInstruction_desc, wire::kMotionTopic), st);
  (void)take_into(ack_topic,
                  wire::Topic::create(participant, &vigil_wire_Ack_desc, wire::kAckTopic), st);
  return st;
}

Status<Error<LinkError>> WatchdogLink::Impl::create_state_reader() {
  const dds_entity_t gc = dds_create_guardcondition(participant.handle());
  if (gc < 0) return dds_fail(wire::make_dds_error("creating guard condition", gc));
  wake = wire::Entity(gc);
  auto listener = wire::Listener::create(this);
  if (!listener) return dds_fail(listener.error());
  if (auto st = listener->on_data_available(&Impl::on_state); !st) return dds_fail(st.error());
  if (auto st = listener->on_subscription_matched(&Impl::on_state_matched); !st) {
    return dds_fail(st.error());
  }
  Status<Error<LinkError>> st;
  (void)take_into(state_reader,
                  wire::Reader<vigil_wire_RobotState>::create(participant, state_topic, kStateQos,
                                                              listener->get()),
                  st);
  return st;
}

Status<Error<LinkError>> WatchdogLink::Impl::create_endpoints(std::int64_t heartbeat_period_ns) {
  const wire::TopicQos heartbeat_qos{false, 1, heartbeat_period_ns};
  Status<Error<LinkError>> st;
  (void)take_into(ack_reader, wire::Reader<vigil_wire_Ack>::create(participant, ack_topic, kAckQos),
                  st);
  (void)take_into(
      heartbeat_writer,
      wire::Writer<vigil_wire_Heartbeat>::create(participant, heartbeat_topic, heartbeat_qos), st);
  (void)take_into(request_writer,
                  wire::Writer<vigil_wire_Request>::create(participant, request_topic, kRequestQos),
                  st);
  (void)take_into(
      motion_writer,
      wire::Writer<vigil_wire_MotionInstruction>::create(participant, motion_topic, kMotionQos),
      st);
  if (!st.ok()) return st;
  const dds_entity_t rc = dds_create_readcondition(ack_reader.handle(), DDS_ANY_STATE);
  if (rc < 0) return dds_fail(wire::make_dds_error("creating read condition", rc));
  (void)take_into(waitset, wire::create_waitset(participant, {rc, wake.handle()}), st);
  return st;
}

Status<Error<LinkError>> WatchdogLink::Impl::create_diagnostics_writer() {
  // The viewers' topic is never a reason not to guard: a permissions document made before it
  // existed refuses the writer, and the watchdog then runs without diagnostics (said at start).
  auto t = wire::Topic::create(participant, &vigil_wire_Diagnostics_desc, wire::kDiagnosticsTopic);
  if (!t) return dds_fail(t.error());
  diagnostics_topic = std::move(*t);
  auto w =
      wire::Writer<vigil_wire_Diagnostics>::create(participant, diagnostics_topic, kDiagnosticsQos);
  if (!w) return dds_fail(w.error());
  diagnostics_writer = std::move(*w);
  return {};
}

Result<std::unique_ptr<WatchdogLink>, Error<LinkError>> WatchdogLink::create(
    const WatchdogLinkConfig& cfg, std::int64_t now_ns) {
  if (cfg.heartbeat_period_ns < 1'000'000 || cfg.heartbeat_period_ns > 1'000'000'000) {
    return Error<LinkError>{LinkError::BadConfig, "heartbeat period must be within 1..1000 ms"};
  }
  auto conf = wire::resolve_config(cfg.link.dds_config);
  if (!conf) return dds_fail(conf.error());
  auto sec = wire::resolve_security(cfg.link.security, wire::SecurityRole::Watchdog);
  if (!sec) return Error<LinkError>{LinkError::Security, "DDS Security: " + sec.error().message};
  auto pp = wire::Participant::create(cfg.link.domain_id, *conf, *sec);
  if (!pp) return dds_fail(pp.error());

  std::unique_ptr<WatchdogLink> self(new WatchdogLink());
  self->cfg_ = cfg;
  self->dds_config_ = *conf;
  self->security_ = *sec;
  self->impl_ = std::make_unique<Impl>();
  Impl& m = *self->impl_;
  m.participant = std::move(*pp);
  m.binding.live_ns = cfg.controller_live_ns;
  m.binding.lost_ns = cfg.controller_lost_ns;
  if (auto st = m.create_topics(); !st) return st.error();
  if (auto st = m.create_state_reader(); !st) return st.error();
  if (auto st = m.create_endpoints(cfg.heartbeat_period_ns); !st) return st.error();
  if (auto st = m.create_diagnostics_writer(); !st) self->diagnostics_error_ = st.error().message;

  m.rx.install(cfg.faults[wire::Direction::Rx], now_ns);
  m.tx.install(cfg.faults[wire::Direction::Tx], now_ns);
  self->next_heartbeat_ns_ = now_ns;
  return self;
}

WatchdogLink::~WatchdogLink() {
  // The state listener uses members declared after the participant: stop it first.
  if (impl_) impl_->participant.close();
}

bool WatchdogLink::connected() const noexcept {
  return impl_->state_reader.matched_writers() > 0 && impl_->heartbeat_writer.matched_readers() > 0;
}

std::int64_t WatchdogLink::next_due_ns() const noexcept {
  return std::min({next_heartbeat_ns_, impl_->rx.next_release_ns(), impl_->tx.next_release_ns()});
}

void WatchdogLink::wait(std::int64_t deadline_ns) noexcept {
  const std::int64_t rel = std::max<std::int64_t>(0, deadline_ns - mono_ns());
  dds_attach_t xs[2];
  // A failed wait returns at once: counted, and the loop runs its cycle early (never late).
  if (dds_waitset_wait(impl_->waitset.handle(), xs, 2, rel) < 0) ++impl_->counters.dds_errors;
}

void WatchdogLink::take_arrivals(std::int64_t now_ns) noexcept {
  Impl& m = *impl_;
  bool woke = false;
  if (dds_take_guardcondition(m.wake.handle(), &woke) < 0) ++m.counters.dds_errors;
  // Bounded: at most the ring's capacity per pass (the listener drops beyond it, counted).
  RxPacket sp;
  for (std::size_t i = 0; i < kStateRxRingCapacity && m.state_ring.pop(sp); ++i) {
    sp.offered_ns = now_ns;
    m.rx.offer(sp, now_ns);
  }
  if (!m.ack_reader.drain(m.take_acks.data(), m.infos.data(), m.take_acks.size(),
                          [&](const vigil_wire_Ack& a, const dds_sample_info_t& info) {
                            RxPacket p;
                            p.topic = kRxAck;
                            p.writer = info.publication_handle;
                            p.u.ack = a;
                            m.rx.offer(p, now_ns);
                          })) {
    ++m.counters.take_errors;
  }
}

bool WatchdogLink::decoded(const wire::DecodeStatus& d) noexcept {
  if (d) return true;
  ++impl_->counters.malformed;
  ++impl_->counters.rejected[static_cast<std::size_t>(d.reason)];
  return false;
}

void WatchdogLink::deliver_ack(const wire::Ack& a) noexcept {
  if (a.code == wire::AckCode::Accepted)
    ++stats_.acks_accepted;
  else
    ++stats_.acks_rejected;
  settle_request(a.kind, a.seq);
  (void)impl_->acks.push(a);
}

bool WatchdogLink::in_sequence(std::uint64_t writer, std::uint64_t epoch,
                               std::uint32_t seq) noexcept {
  Impl& m = *impl_;
  if (epoch != m.epoch_seen) {  // a new binding: its sequence starts afresh
    m.epoch_seen = epoch;
    state_seq_.reset();
  }
  std::uint32_t gap = 0;
  bool new_writer = false;
  switch (state_seq_.check(writer, seq, gap, new_writer)) {
    case wire::SeqVerdict::Duplicate:
      ++stats_.states_duplicate;
      return false;
    case wire::SeqVerdict::Stale:
      ++stats_.states_stale;
      return false;
    case wire::SeqVerdict::Jump:
      ++m.counters.malformed;
      ++m.counters.rejected[static_cast<std::size_t>(wire::RejectReason::SequenceJump)];
      return false;
    case wire::SeqVerdict::Accept:
      break;
  }
  stats_.states_lost += gap;
  return true;
}

void WatchdogLink::pump_rx(std::int64_t now_ns) noexcept {
  Impl& m = *impl_;
  // 1. Whatever DDS holds enters the rx channel at its arrival (now).
  take_arrivals(now_ns);
  // 2. What the rx channel releases by now is filtered by sequence and dispatched.
  RxPacket p;
  std::int64_t release_ns = 0;
  while (m.rx.pop_due(now_ns, p, &release_ns)) {
    if (p.topic == kRxAck) {
      wire::Ack a;
      if (decoded(wire::decode(p.u.ack, a))) deliver_ack(a);
      continue;
    }
    wire::RobotState s;
    if (!decoded(wire::decode(p.u.state, s))) continue;
    if (!in_sequence(p.writer, p.epoch, s.seq)) continue;
    ++stats_.states_received;
    stats_.state_interval_ns = last_state_delivery_ns_ >= 0 ? now_ns - last_state_delivery_ns_ : 0;
    last_state_delivery_ns_ = now_ns;
    last_state_controller_time_ns_ = s.controller_time_ns;
    record_echo(s, p.arrival_ns, now_ns);
    if (!m.states.push(s)) continue;
    // Due: when it reached this process, plus the delay an rx fault model meant to add.
    const std::int64_t arrived =
        p.arrival_ns > 0 ? std::min(p.arrival_ns, p.offered_ns) : p.offered_ns;
    (void)m.state_due_ns.push(arrived + std::max<std::int64_t>(0, release_ns - p.offered_ns));
  }
  expire_requests(now_ns);
}

void WatchdogLink::record_echo(const wire::RobotState& s, std::int64_t arrival_ns,
                               std::int64_t now_ns) noexcept {
  // Round trip: only for echoes of heartbeats this process sent, once per heartbeat.
  if (s.echo_heartbeat_seq == 0 || s.echo_heartbeat_seq == last_echo_seq_) return;
  const auto& slot = impl_->sent[s.echo_heartbeat_seq % impl_->sent.size()];
  if (slot.first != s.echo_heartbeat_seq || slot.second != s.echo_heartbeat_send_time_ns) {
    ++impl_->counters.heartbeat_echo_unknown;
    return;
  }
  last_echo_seq_ = s.echo_heartbeat_seq;
  const std::int64_t hold = std::max<std::int64_t>(0, s.echo_hold_ns);
  // A state the listener took after the loop read its clock is not older than its arrival:
  // the round trip never ends before the listener had the state.
  const std::int64_t taken = std::max(now_ns, arrival_ns);
  const std::int64_t rtt = taken - s.echo_heartbeat_send_time_ns - hold;
  if (rtt < 0) return;
  rtt_.record_ns(rtt);
  stats_.rtt_last_ns = rtt;
  // The same round trip at the controller's stamps: its listener took the heartbeat at
  // publish - hold, and published the state at publish_time (one clock only on one machine).
  if (arrival_ns <= 0) return;
  const std::int64_t controller_rx = s.publish_time_ns - hold;
  rtt_hops_.heartbeat_in.record_ns(controller_rx - s.echo_heartbeat_send_time_ns);
  rtt_hops_.state_out.record_ns(arrival_ns - s.publish_time_ns);
  rtt_hops_.watchdog_wake.record_ns(taken - arrival_ns);
}

void WatchdogLink::track_request(wire::RequestKind kind, std::uint32_t seq,
                                 std::int64_t now_ns) noexcept {
  Impl& m = *impl_;
  Impl::Pending& slot = m.pending[m.pending_next];
  if (slot.used) {  // the ring is full: the oldest counts as missed
    ++stats_.acks_missed;
    ++stats_.ack_miss_run;
  }
  slot = Impl::Pending{kind, seq, now_ns, true};
  m.pending_next = (m.pending_next + 1) % m.pending.size();
}

void WatchdogLink::settle_request(wire::RequestKind kind, std::uint32_t seq) noexcept {
  for (Impl::Pending& q : impl_->pending) {
    if (q.used && q.kind == kind && q.seq == seq) {
      q.used = false;
      stats_.ack_miss_run = 0;  // an acknowledgement came back in time: the run of misses ends
      return;
    }
  }
}

void WatchdogLink::expire_requests(std::int64_t now_ns) noexcept {
  // In time: two of the longest round trip measured plus two heartbeat periods; before the first
  // round trip nothing is known about the link: one second.
  const std::int64_t rtt =
      rtt_.count() > 0 ? std::max(stats_.rtt_last_ns, rtt_.max_ns()) : 500'000'000;
  const std::int64_t timeout = 2 * std::max<std::int64_t>(0, rtt) + 2 * cfg_.heartbeat_period_ns;
  for (Impl::Pending& q : impl_->pending) {
    if (q.used && now_ns - q.sent_ns > timeout) {
      q.used = false;
      ++stats_.acks_missed;
      ++stats_.ack_miss_run;
    }
  }
}

bool WatchdogLink::next_state(std::int64_t now_ns, wire::RobotState& out) noexcept {
  std::int64_t due = 0;
  return next_state(now_ns, out, due);
}

bool WatchdogLink::next_state(std::int64_t now_ns, wire::RobotState& out,
                              std::int64_t& due_ns) noexcept {
  pump_rx(now_ns);
  if (!impl_->states.pop(out)) return false;
  if (!impl_->state_due_ns.pop(due_ns)) due_ns = now_ns;
  return true;
}

bool WatchdogLink::next_ack(std::int64_t now_ns, wire::Ack& out) noexcept {
  pump_rx(now_ns);
  return impl_->acks.pop(out);
}

void WatchdogLink::enqueue_tx(int topic, const void* sample, std::int64_t now_ns) noexcept {
  TxPacket p;
  p.topic = static_cast<std::uint8_t>(topic);
  switch (topic) {
    case kTxHeartbeat:
      std::memcpy(&p.u.heartbeat, sample, sizeof p.u.heartbeat);
      break;
    case kTxRequest:
      std::memcpy(&p.u.request, sample, sizeof p.u.request);
      break;
    default:
      std::memcpy(&p.u.motion, sample, sizeof p.u.motion);
      break;
  }
  impl_->tx.offer(p, now_ns);
}

void WatchdogLink::send_heartbeat(std::int64_t now_ns) noexcept {
  wire::Heartbeat hb;
  hb.seq = ++heartbeat_seq_;
  hb.send_time_ns = now_ns;
  hb.last_state_seq = state_seq_.have() ? state_seq_.last() : 0;
  hb.echo_state_time_ns = last_state_controller_time_ns_;
  hb.pc_hold_ns = last_state_delivery_ns_ >= 0 ? now_ns - last_state_delivery_ns_ : 0;
  const auto last = [this](wire::RequestKind k) { return request_seq_[static_cast<int>(k)]; };
  hb.estop_request_seq = last(wire::RequestKind::EStop);
  hb.estop_wanted =
      estop_wanted_ && hb.estop_request_seq != 0;  // a wish names the request carrying it
  hb.monitor_speed_request_seq = last(wire::RequestKind::MonitorSpeed);
  hb.monitor_speed_target_pct = last_speed_pct_;
  hb.feedback_request_seq = last(wire::RequestKind::PendantFeedback);
  hb.beep_level = last_beep_level_;
  hb.message_code = last_message_code_;
  impl_->sent[hb.seq % impl_->sent.size()] = {hb.seq, hb.send_time_ns};
  vigil_wire_Heartbeat c{};
  wire::encode(hb, c);
  enqueue_tx(kTxHeartbeat, &c, now_ns);
  ++stats_.heartbeats_sent;
}

void WatchdogLink::service(std::int64_t now_ns) noexcept {
  if (now_ns >= next_heartbeat_ns_) {
    if (!heartbeats_held_) send_heartbeat(now_ns);
    // Fixed rate without drift; after a long pause (SIGSTOP) restart from now, no burst.
    next_heartbeat_ns_ += cfg_.heartbeat_period_ns;
    if (next_heartbeat_ns_ <= now_ns) next_heartbeat_ns_ = now_ns + cfg_.heartbeat_period_ns;
  }
  Impl& m = *impl_;
  TxPacket p;
  while (m.tx.pop_due(now_ns, p)) {
    wire::DdsStatus st{};
    switch (p.topic) {
      case kTxHeartbeat:
        st = m.heartbeat_writer.write(p.u.heartbeat);
        break;
      case kTxRequest:
        st = m.request_writer.write(p.u.request);
        break;
      default:
        st = m.motion_writer.write(p.u.motion);
        break;
    }
    if (!st.ok()) ++m.counters.write_errors;
  }
}

std::uint32_t WatchdogLink::send_monitor_speed(std::int64_t now_ns, double pct) noexcept {
  wire::Request r;
  r.kind = wire::RequestKind::MonitorSpeed;
  r.seq = ++request_seq_[static_cast<int>(r.kind)];
  r.send_time_ns = now_ns;
  r.monitor_speed_pct = pct;
  last_speed_pct_ = pct;
  track_request(r.kind, r.seq, now_ns);
  vigil_wire_Request c{};
  wire::encode(r, c);
  enqueue_tx(kTxRequest, &c, now_ns);
  ++stats_.requests_sent;
  service(now_ns);
  return r.seq;
}

std::uint32_t WatchdogLink::send_estop(std::int64_t now_ns) noexcept {
  wire::Request r;
  r.kind = wire::RequestKind::EStop;
  r.seq = ++request_seq_[static_cast<int>(r.kind)];
  r.send_time_ns = now_ns;
  track_request(r.kind, r.seq, now_ns);
  vigil_wire_Request c{};
  wire::encode(r, c);
  enqueue_tx(kTxRequest, &c, now_ns);
  ++stats_.requests_sent;
  service(now_ns);
  return r.seq;
}

std::uint32_t WatchdogLink::send_feedback(std::int64_t now_ns, std::uint8_t beep_level,
                                          std::uint16_t message_code) noexcept {
  wire::Request r;
  r.kind = wire::RequestKind::PendantFeedback;
  r.seq = ++request_seq_[static_cast<int>(r.kind)];
  r.send_time_ns = now_ns;
  r.beep_level = beep_level;
  r.message_code = message_code;
  last_beep_level_ = beep_level;
  last_message_code_ = message_code;
  track_request(r.kind, r.seq, now_ns);
  vigil_wire_Request c{};
  wire::encode(r, c);
  enqueue_tx(kTxRequest, &c, now_ns);
  ++stats_.requests_sent;
  service(now_ns);
  return r.seq;
}

std::uint32_t WatchdogLink::send_motion(std::int64_t now_ns, const wire::Move& move) noexcept {
  wire::MotionInstruction mi;
  mi.seq = ++request_seq_[static_cast<int>(wire::RequestKind::Motion)];
  mi.send_time_ns = now_ns;
  mi.move = move;
  vigil_wire_MotionInstruction c{};
  wire::encode(mi, c);
  enqueue_tx(kTxMotion, &c, now_ns);
  ++stats_.requests_sent;
  service(now_ns);
  return mi.seq;
}

LinkStats WatchdogLink::stats(std::int64_t now_ns) const noexcept {
  LinkStats s = stats_;
  s.rtt_p50_ns = rtt_.percentile_ns(0.50);
  s.rtt_p99_ns = rtt_.percentile_ns(0.99);
  s.rtt_max_ns = rtt_.max_ns();
  s.rtt_count = rtt_.count();
  s.state_age_ns = last_state_delivery_ns_ >= 0 ? now_ns - last_state_delivery_ns_ : 0;
  s.state_deadline_missed = impl_->state_reader.deadline_missed_total();
  {
    const std::lock_guard<std::mutex> lock(impl_->binding.mu);
    s.controller_restarts = impl_->binding.restarts;
  }
  return s;
}

void WatchdogLink::publish_diagnostics(const wire::Diagnostics& d) noexcept {
  // Straight to DDS, past the fault channels: the viewers' topic is not the control link.
  if (impl_->diagnostics_writer.handle() <= 0) return;  // no writer (diagnostics_error())
  wire::encode(d, impl_->diagnostics_sample);
  if (impl_->diagnostics_writer.write(impl_->diagnostics_sample).ok()) {
    ++impl_->counters.diagnostics_published;
  } else {
    ++impl_->counters.diagnostics_write_errors;
  }
}

WireCounters WatchdogLink::counters() const noexcept {
  WireCounters c = impl_->counters;
  {
    const std::lock_guard<std::mutex> lock(impl_->binding.mu);
    const WireCounters& b = impl_->binding.c;
    c.controller_bindings = b.controller_bindings;
    c.controller_lost = b.controller_lost;
    c.controller_ended = b.controller_ended;
    c.controller_intruders = b.controller_intruders;
    c.foreign_states = b.foreign_states;
    c.unknown_writer = b.unknown_writer;
    c.state_ring_overflow = b.state_ring_overflow;
    c.dds_errors += b.dds_errors;
    c.bound_guid = impl_->binding.bound != 0 ? b.bound_guid : std::array<std::uint8_t, 16>{};
  }
  c.tx = impl_->tx.stats();
  c.rx = impl_->rx.stats();
  return c;
}

}  // namespace vigil::link
