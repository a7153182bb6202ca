// The controller's DDS endpoint (dds_host_link.hpp).
#include "vigil/sim/dds_host_link.hpp"

#include <semaphore.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <ctime>
#include <mutex>
#include <thread>

#include <nlohmann/json.hpp>

#include "vigil/sim/dds_state_encoding.hpp"
#include "vigil/wire/codec.hpp"
#include "vigil/wire/sequence.hpp"
#include "vigil/wire/spsc_ring.hpp"

namespace vigil::sim {
namespace {

namespace fw = vigil::firmware;

enum RxTopic : std::uint8_t { kRxHeartbeat = 0, kRxRequest = 1, kRxMotion = 2 };
enum TxTopic : std::uint8_t { kTxState = 0, kTxAck = 1 };
constexpr std::size_t kKinds = 5;  // firmware::HostMessageKind values
constexpr std::size_t kRingCapacity = 256;

struct RxItem {
  std::uint8_t topic = kRxHeartbeat;
  std::uint64_t writer = 0;
  std::int64_t arrival_ns = 0;
  union {
    vigil_wire_Heartbeat heartbeat;
    vigil_wire_Request request;
    vigil_wire_MotionInstruction motion;
  } u{};
};
struct TxItem {
  std::uint8_t topic = kTxState;
  union {
    vigil_wire_RobotState state;
    vigil_wire_Ack ack;
  } u{};
};
/// What publish() hands to the writer thread: the sample and its logical send time.
struct TxOffer {
  TxItem item{};
  std::int64_t t_ns = 0;
};

std::int64_t mono_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

}  // namespace

struct DdsHostLink::Impl {
  struct ListenerArg {
    Impl* self = nullptr;
    std::uint8_t topic = 0;
  };

  DdsHostLinkConfig cfg;
  wire::DdsConfig dds_config;
  wire::SecurityConfig security;
  std::array<ListenerArg, 3> listener_args{};
  std::array<wire::SpscRing<RxItem, kRingCapacity>, 3> rings{};
  std::atomic<std::uint64_t> ring_overflow{0};
  std::atomic<std::uint64_t> take_errors{0};
  std::atomic<std::uint64_t> deadline_missed{0};
  wire::ImpairmentPlan plan;
  wire::ImpairedChannel<RxItem> rx;
  wire::ImpairedChannel<TxItem> tx;
  std::array<wire::SequenceFilter, kKinds> filter{};
  std::array<std::uint32_t, kKinds> offset{};          ///< PC seq -> firmware seq, per writer
  std::array<std::uint32_t, kKinds> delivered_last{};  ///< last firmware seq delivered
  // Writer thread: dds_write allocates inside Cyclone (instance map, serdata), so the loop
  // never calls it. publish() pushes into tx_ring and posts tx_sem; the thread runs the tx
  // impairment with exact release times and writes.
  wire::SpscRing<TxOffer, kRingCapacity> tx_ring{};
  std::atomic<std::uint64_t> tx_ring_overflow{0};
  sem_t tx_sem{};
  bool tx_sem_ok = false;
  std::atomic<bool> tx_stop{false};
  std::thread tx_thread;
  mutable std::mutex tx_stats_mutex;  ///< never taken by the loop thread
  wire::ImpairmentStats tx_stats_snapshot{};
  std::uint64_t write_errors = 0;     ///< guarded by tx_stats_mutex

  void writer_main() {
    TxOffer o;
    TxItem item;
    for (;;) {
      const std::int64_t next = tx.next_release_ns();
      const std::int64_t now0 = mono_ns();
      std::int64_t until = std::min(next, now0 + 100'000'000);
      if (until > now0) {
        timespec ts{static_cast<time_t>(until / 1'000'000'000), static_cast<long>(until % 1'000'000'000)};
        while (sem_clockwait(&tx_sem, CLOCK_MONOTONIC, &ts) != 0 && errno == EINTR) {
        }
      }
      const bool stopping = tx_stop.load(std::memory_order_acquire);
      while (tx_ring.pop(o)) tx.offer(o.item, o.t_ns);
      const std::int64_t now = mono_ns();
      std::uint64_t errors = 0;
      while (tx.pop_due(now, item)) {
        const wire::DdsStatus st =
            item.topic == kTxState ? state_writer.write(item.u.state) : ack_writer.write(item.u.ack);
        if (!st.ok()) ++errors;
      }
      {
        const std::lock_guard<std::mutex> lock(tx_stats_mutex);
        tx_stats_snapshot = tx.stats();
        write_errors += errors;
      }
      if (stopping) return;
    }
  }
  void stop_writer() noexcept {
    if (!tx_thread.joinable()) return;
    tx_stop.store(true, std::memory_order_release);
    sem_post(&tx_sem);
    tx_thread.join();
  }

  std::uint32_t echo_seq = 0;
  std::int64_t echo_send_time_ns = 0;
  std::int64_t echo_release_ns = 0;
  std::uint64_t publish_calls = 0;
  std::uint32_t state_seq = 0;
  DdsLinkCounters c{};

  // Last: deleted first (explicitly, in ~DdsHostLink), so no listener runs on freed rings.
  wire::Participant participant;
  wire::Topic state_topic, heartbeat_topic, request_topic, motion_topic, ack_topic;
  wire::Writer<vigil_wire_RobotState> state_writer;
  wire::Writer<vigil_wire_Ack> ack_writer;
  wire::Reader<vigil_wire_Heartbeat> heartbeat_reader;
  wire::Reader<vigil_wire_Request> request_reader;
  wire::Reader<vigil_wire_MotionInstruction> motion_reader;

  /// Runs on a Cyclone thread: take everything into the topic's ring, stamped on arrival.
  static void on_data(dds_entity_t reader, void* arg) {
    auto* a = static_cast<ListenerArg*>(arg);
    Impl& m = *a->self;
    constexpr std::size_t kBatch = 8;
    dds_sample_info_t infos[kBatch];
    RxItem items[kBatch];
    void* ptrs[kBatch];
    for (;;) {
      for (std::size_t i = 0; i < kBatch; ++i) {
        switch (a->topic) {
          case kRxHeartbeat: ptrs[i] = &items[i].u.heartbeat; break;
          case kRxRequest: ptrs[i] = &items[i].u.request; break;
          default: ptrs[i] = &items[i].u.motion; break;
        }
      }
      const dds_return_t n = dds_take(reader, ptrs, infos, kBatch, kBatch);
      if (n < 0) {
        m.take_errors.fetch_add(1, std::memory_order_relaxed);
        return;
      }
      if (n == 0) return;
      const std::int64_t t = mono_ns();
      for (dds_return_t i = 0; i < n; ++i) {
        if (!infos[i].valid_data) continue;
        items[i].topic = a->topic;
        items[i].writer = infos[i].publication_handle;
        items[i].arrival_ns = t;
        if (!m.rings[a->topic].push(items[i])) m.ring_overflow.fetch_add(1, std::memory_order_relaxed);
      }
    }
  }
  static void on_deadline_missed(dds_entity_t, const dds_requested_deadline_missed_status_t st, void* arg) {
    auto* a = static_cast<ListenerArg*>(arg);
    a->self->deadline_missed.store(st.total_count, std::memory_order_relaxed);
  }

  /// Accepts or drops one PC message by (writer, sequence); renumbers it so that the firmware
  /// sees one increasing sequence per kind even across watchdog restarts.
  bool admit(std::size_t kind, std::uint64_t writer, std::uint32_t pc_seq, std::uint32_t& fw_seq) noexcept {
    std::uint32_t gap = 0;
    bool new_writer = false;
    switch (filter[kind].check(writer, pc_seq, gap, new_writer)) {
      case wire::SeqVerdict::Duplicate: ++c.duplicates_dropped; return false;
      case wire::SeqVerdict::Stale: ++c.stale_dropped; return false;
      case wire::SeqVerdict::Accept: break;
    }
    c.gaps += gap;
    if (new_writer) {
      offset[kind] = delivered_last[kind];
      if (new_writer && kind == static_cast<std::size_t>(fw::HostMessageKind::Heartbeat)) ++c.watchdog_restarts;
    }
    fw_seq = offset[kind] + pc_seq;
    if (fw_seq <= delivered_last[kind]) {  // a new writer starting below (should not happen)
      offset[kind] = delivered_last[kind] + 1 - pc_seq;
      fw_seq = delivered_last[kind] + 1;
    }
    delivered_last[kind] = fw_seq;
    return true;
  }
};

Result<std::unique_ptr<DdsHostLink>, std::string> DdsHostLink::create(const DdsHostLinkConfig& cfg, std::int64_t now_ns) {
  if (cfg.publish_every_cycles < 1 || cfg.publish_every_cycles > 100) {
    return std::string("link.publish_every_cycles must be within 1..100");
  }
  if (cfg.dof == 0 || cfg.dof > kMaxJoints) return std::string("dof out of range");
  auto conf = wire::resolve_config(cfg.link.dds_config);
  if (!conf) return conf.error().message;
  // Checked before anything else exists: bad credentials stop the controller before its loop.
  auto sec = wire::resolve_security(cfg.link.security, wire::SecurityRole::Controller);
  if (!sec) return "DDS Security: " + sec.error().message;

  std::unique_ptr<DdsHostLink> self(new DdsHostLink());
  self->impl_ = std::make_unique<Impl>();
  Impl& m = *self->impl_;
  m.cfg = cfg;
  m.dds_config = *conf;
  m.security = *sec;
  auto pp = wire::Participant::create(cfg.link.domain_id, m.dds_config, m.security);
  if (!pp) return pp.error().message;
  m.participant = std::move(*pp);

#define VIGIL_TRY(dst, expr)                     \
  do {                                           \
    auto r_ = (expr);                            \
    if (!r_) return std::string(r_.error().message); \
    dst = std::move(*r_);                        \
  } while (0)
  VIGIL_TRY(m.state_topic, wire::Topic::create(m.participant, &vigil_wire_RobotState_desc, wire::kStateTopic));
  VIGIL_TRY(m.heartbeat_topic, wire::Topic::create(m.participant, &vigil_wire_Heartbeat_desc, wire::kHeartbeatTopic));
  VIGIL_TRY(m.request_topic, wire::Topic::create(m.participant, &vigil_wire_Request_desc, wire::kRequestTopic));
  VIGIL_TRY(m.motion_topic, wire::Topic::create(m.participant, &vigil_wire_MotionInstruction_desc, wire::kMotionTopic));
  VIGIL_TRY(m.ack_topic, wire::Topic::create(m.participant, &vigil_wire_Ack_desc, wire::kAckTopic));

  // QoS per topic: docs/link.md, "Topics and QoS" (the PC side uses the same values).
  const wire::TopicQos state_qos{false, 1, 0};
  const wire::TopicQos heartbeat_qos{false, 1, cfg.heartbeat_period_ns};
  const wire::TopicQos request_qos{true, 16, 0};
  const wire::TopicQos motion_qos{true, 64, 0};
  // Acks are written from the 16 ms loop: a full reliable history must never block it.
  const wire::TopicQos ack_qos{true, 64, 0, 0};
  VIGIL_TRY(m.state_writer, wire::Writer<vigil_wire_RobotState>::create(m.participant, m.state_topic, state_qos));
  VIGIL_TRY(m.ack_writer, wire::Writer<vigil_wire_Ack>::create(m.participant, m.ack_topic, ack_qos));

  dds_listener_t* listeners[3] = {};
  for (std::uint8_t t = 0; t < 3; ++t) {
    m.listener_args[t] = Impl::ListenerArg{&m, t};
    listeners[t] = dds_create_listener(&m.listener_args[t]);
    dds_lset_data_available(listeners[t], &Impl::on_data);
  }
  dds_lset_requested_deadline_missed(listeners[kRxHeartbeat], &Impl::on_deadline_missed);
  auto hb = wire::Reader<vigil_wire_Heartbeat>::create(m.participant, m.heartbeat_topic, heartbeat_qos,
                                                       listeners[kRxHeartbeat]);
  auto rq = wire::Reader<vigil_wire_Request>::create(m.participant, m.request_topic, request_qos,
                                                     listeners[kRxRequest]);
  auto mo = wire::Reader<vigil_wire_MotionInstruction>::create(m.participant, m.motion_topic, motion_qos,
                                                               listeners[kRxMotion]);
  for (auto* l : listeners) dds_delete_listener(l);
  if (!hb) return hb.error().message;
  if (!rq) return rq.error().message;
  if (!mo) return mo.error().message;
  m.heartbeat_reader = std::move(*hb);
  m.request_reader = std::move(*rq);
  m.motion_reader = std::move(*mo);
#undef VIGIL_TRY

  m.plan = cfg.link.plan;
  m.rx.configure(m.plan, wire::Direction::Rx, now_ns);
  m.tx.configure(m.plan, wire::Direction::Tx, now_ns);
  if (sem_init(&m.tx_sem, 0, 0) != 0) return std::string("sem_init failed for the DDS writer thread");
  m.tx_sem_ok = true;
  m.tx_thread = std::thread([&m] { m.writer_main(); });
  return self;
}

DdsHostLink::~DdsHostLink() {
  if (!impl_) return;
  impl_->stop_writer();
  impl_->participant.close();
  if (impl_->tx_sem_ok) sem_destroy(&impl_->tx_sem);
}

void DdsHostLink::poll(std::int64_t /*now_ns*/,
                       FixedVector<firmware::HostMessage, kMaxHostMessagesPerCycle>& inbox) noexcept {
  Impl& m = *impl_;
  // Link time is the real clock (the listeners stamp arrivals with it), not the loop's nominal time.
  const std::int64_t t = mono_ns();
  RxItem item;
  for (auto& ring : m.rings) {
    while (ring.pop(item)) m.rx.offer(item, item.arrival_ns);
  }
  std::int64_t release = 0;
  while (!inbox.full() && m.rx.pop_due(t, item, &release)) {
    fw::HostMessage msg;
    std::uint32_t fw_seq = 0;
    switch (item.topic) {
      case kRxHeartbeat: {
        wire::Heartbeat h;
        if (!wire::decode(item.u.heartbeat, h)) {
          ++m.c.malformed;
          continue;
        }
        if (!m.admit(static_cast<std::size_t>(fw::HostMessageKind::Heartbeat), item.writer, h.seq, fw_seq)) continue;
        msg.kind = fw::HostMessageKind::Heartbeat;
        msg.seq = fw_seq;
        msg.send_time_ns = h.send_time_ns;
        msg.last_state_seq = h.last_state_seq;
        m.echo_seq = h.seq;
        m.echo_send_time_ns = h.send_time_ns;
        m.echo_release_ns = release;
        ++m.c.heartbeats_taken;
        break;
      }
      case kRxRequest: {
        wire::Request r;
        if (!wire::decode(item.u.request, r)) {
          ++m.c.malformed;
          continue;
        }
        const auto kind = static_cast<std::size_t>(r.kind);
        if (!m.admit(kind, item.writer, r.seq, fw_seq)) continue;
        msg.kind = static_cast<fw::HostMessageKind>(r.kind);
        msg.seq = fw_seq;
        msg.send_time_ns = r.send_time_ns;
        msg.monitor_speed_pct = r.monitor_speed_pct;
        msg.beep_level = r.beep_level;
        msg.message_code = r.message_code;
        ++m.c.requests_taken;
        break;
      }
      default: {
        wire::MotionInstruction mi;
        if (!wire::decode(item.u.motion, mi)) {
          ++m.c.malformed;
          continue;
        }
        if (!m.admit(static_cast<std::size_t>(fw::HostMessageKind::Motion), item.writer, mi.seq, fw_seq)) continue;
        msg.kind = fw::HostMessageKind::Motion;
        msg.seq = fw_seq;
        msg.send_time_ns = mi.send_time_ns;
        msg.move = to_firmware(mi.move);
        ++m.c.motions_taken;
        break;
      }
    }
    (void)inbox.push_back(msg);
  }
}

void DdsHostLink::publish(std::int64_t /*now_ns*/, const firmware::StepOutput& out) noexcept {
  Impl& m = *impl_;
  const std::int64_t t = mono_ns();
  for (const fw::Ack& a : out.acks) {
    if (a.kind == fw::HostMessageKind::Heartbeat) continue;  // heartbeats are acknowledged by the state echo
    const auto kind = static_cast<std::size_t>(a.kind);
    if (kind >= kKinds) continue;
    wire::Ack w;
    w.kind = static_cast<wire::RequestKind>(a.kind);
    w.seq = a.seq - m.offset[kind];
    w.code = static_cast<wire::AckCode>(a.code);
    w.controller_time_ns = out.time_ns;
    TxOffer o;
    o.item.topic = kTxAck;
    o.t_ns = t;
    wire::encode(w, o.item.u.ack);
    if (m.tx_ring.push(o)) ++m.c.acks_published;
    else m.tx_ring_overflow.fetch_add(1, std::memory_order_relaxed);
  }
  if (m.publish_calls++ % m.cfg.publish_every_cycles == 0) {
    wire::RobotState s = to_wire_state(out, m.cfg.dof);
    s.seq = ++m.state_seq;
    s.publish_time_ns = t;
    s.echo_heartbeat_seq = m.echo_seq;
    s.echo_heartbeat_send_time_ns = m.echo_send_time_ns;
    s.echo_hold_ns = m.echo_seq != 0 ? t - m.echo_release_ns : 0;
    s.cell_fingerprint = m.cfg.cell_fingerprint;
    s.cell_label = m.cfg.cell_label;
    TxOffer o;
    o.item.topic = kTxState;
    o.t_ns = t;
    wire::encode(s, o.item.u.state);
    if (m.tx_ring.push(o)) ++m.c.states_published;
    else m.tx_ring_overflow.fetch_add(1, std::memory_order_relaxed);
  }
  sem_post(&m.tx_sem);  // never blocks; wakes the writer thread
}

DdsLinkCounters DdsHostLink::counters() const noexcept {
  DdsLinkCounters c = impl_->c;
  c.take_errors = impl_->take_errors.load(std::memory_order_relaxed);
  c.heartbeat_deadline_missed = impl_->deadline_missed.load(std::memory_order_relaxed);
  {
    const std::lock_guard<std::mutex> lock(impl_->tx_stats_mutex);
    c.tx = impl_->tx_stats_snapshot;
    c.write_errors = impl_->write_errors;
  }
  c.tx.overflow += impl_->tx_ring_overflow.load(std::memory_order_relaxed);
  c.ring_overflow = impl_->ring_overflow.load(std::memory_order_relaxed);
  c.rx = impl_->rx.stats();
  return c;
}

const wire::DdsConfig& DdsHostLink::dds_config() const noexcept { return impl_->dds_config; }
const wire::SecurityConfig& DdsHostLink::security() const noexcept { return impl_->security; }
const DdsHostLinkConfig& DdsHostLink::config() const noexcept { return impl_->cfg; }

bool DdsHostLink::connected() const noexcept {
  return impl_->heartbeat_reader.matched_writers() > 0 && impl_->state_writer.matched_readers() > 0;
}

std::string link_report_json(const DdsHostLink& link) {
  const DdsLinkCounters c = link.counters();
  const auto imp = [](const wire::ImpairmentStats& x) {
    return nlohmann::json{{"offered", x.offered},       {"delivered", x.delivered},   {"lost", x.lost},
                          {"outage_dropped", x.outage_dropped}, {"duplicated", x.duplicated},
                          {"reordered", x.reordered},   {"overflow", x.overflow}};
  };
  const DdsHostLinkConfig& cfg = link.config();
  nlohmann::json j;
  j["transport"] = "dds";
  j["domain"] = cfg.link.domain_id;
  j["dds_config"] = link.dds_config().origin;
  const wire::SecurityConfig& sec = link.security();
  j["security"] = sec.enabled ? nlohmann::json{{"mode", "secure"}, {"role", wire::to_string(sec.role)},
                                               {"dir", sec.dir}, {"dir_origin", sec.dir_origin},
                                               {"governance", sec.governance}, {"permissions", sec.permissions}}
                              : nlohmann::json{{"mode", "insecure"}, {"warning", wire::insecure_warning()}};
  j["publish_every_cycles"] = cfg.publish_every_cycles;
  j["impairment"] = wire::describe(cfg.link.plan);
  j["states_published"] = c.states_published;
  j["acks_published"] = c.acks_published;
  j["heartbeats_taken"] = c.heartbeats_taken;
  j["requests_taken"] = c.requests_taken;
  j["motions_taken"] = c.motions_taken;
  j["duplicates_dropped"] = c.duplicates_dropped;
  j["stale_dropped"] = c.stale_dropped;
  j["gaps"] = c.gaps;
  j["watchdog_restarts"] = c.watchdog_restarts;
  j["ring_overflow"] = c.ring_overflow;
  j["malformed"] = c.malformed;
  j["write_errors"] = c.write_errors;
  j["take_errors"] = c.take_errors;
  j["heartbeat_deadline_missed"] = c.heartbeat_deadline_missed;
  j["tx"] = imp(c.tx);
  j["rx"] = imp(c.rx);
  return j.dump();
}

}  // namespace vigil::sim
