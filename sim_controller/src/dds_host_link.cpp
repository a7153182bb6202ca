// The controller's DDS endpoint (dds_host_link.hpp).
#include "vigil/sim/dds_host_link.hpp"

#include "vigil/core/clock.hpp"
#include "vigil/core/fixed_fifo.hpp"
#include "vigil/wire/writer_identity.hpp"

#include <pthread.h>
#include <sched.h>
#include <semaphore.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>
#include <ctime>
#include <mutex>
#include <thread>

#include <nlohmann/json.hpp>

#include "percentiles_json.hpp"
#include "vigil/wire/codec.hpp"
#include "vigil/wire/sequence.hpp"
#include "vigil/wire/spsc_ring.hpp"

namespace vigil::sim {
namespace {

namespace fw = vigil::firmware;

enum RxTopic : std::uint8_t { kRxHeartbeat = 0, kRxRequest = 1, kRxMotion = 2 };
enum TxTopic : std::uint8_t { kTxState = 0, kTxAck = 1 };
constexpr std::size_t kKinds = kHostKinds;  // firmware::HostMessageKind values
constexpr std::size_t kRingCapacity = 256;  // writer thread ring
constexpr std::size_t kHb = static_cast<std::size_t>(fw::HostMessageKind::Heartbeat);
constexpr std::size_t kMonitor = static_cast<std::size_t>(fw::HostMessageKind::MonitorSpeed);
constexpr std::size_t kEStop = static_cast<std::size_t>(fw::HostMessageKind::EStop);
constexpr std::size_t kFeedback = static_cast<std::size_t>(fw::HostMessageKind::PendantFeedback);
constexpr std::size_t kMotion = static_cast<std::size_t>(fw::HostMessageKind::Motion);
/// Hand-over order to the firmware, and each kind's share of the cycle (limits.hpp).
constexpr std::array<std::size_t, kKinds> kPriority{kEStop, kHb, kMonitor, kFeedback, kMotion};
constexpr std::array<std::size_t, kKinds> kBudget{kHostBudgetHeartbeat, kHostBudgetMonitorSpeed,
                                                  kHostBudgetEStop, kHostBudgetFeedback,
                                                  kHostBudgetMotion};

struct RxItem {
  std::uint8_t topic = kRxHeartbeat;
  std::uint8_t kind =
      0;  ///< firmware::HostMessageKind (requests: from the sample; unknown -> feedback)
  std::uint64_t writer = 0;             ///< DDS publication handle
  std::uint64_t participant = 0;        ///< the writing participant (Cyclone instance handle)
  std::array<std::uint8_t, 16> guid{};  ///< the writing participant's GUID (reports)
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
/// A sample released by the rx link, waiting for its kind's share of a cycle.
struct Staged {
  RxItem item{};
  std::int64_t release_ns = 0;
};

/// What publish() hands to the writer thread: the sample and its logical send time.
struct TxOffer {
  TxItem item{};
  std::int64_t t_ns = 0;
};

Error<DdsHostLinkError> dds_fail(const Error<wire::DdsError>& e) {
  return {DdsHostLinkError::Dds, e.message};
}

}  // namespace

const char* to_string(DdsHostLinkError e) noexcept {
  switch (e) {
    case DdsHostLinkError::BadConfig:
      return "bad_config";
    case DdsHostLinkError::Security:
      return "security";
    case DdsHostLinkError::Dds:
      return "dds";
    case DdsHostLinkError::System:
      return "system";
  }
  return "invalid";
}

struct DdsHostLink::Impl {
  /// Per listener (Cyclone calls one reader's listener from one thread at a time).
  struct ListenerArg {
    Impl* self = nullptr;
    std::uint8_t topic = 0;
    /// publication handle -> participant, so that dds_get_matched_publication_data (which
    /// allocates) runs once per writer, on Cyclone's thread, never on the loop.
    wire::WriterIdentityCache<16> writers{};
    /// Foreign participants heard while one is bound, for the loop to mark as intruders.
    wire::SpscRing<std::uint64_t, 16> foreign{};
    std::uint64_t last_foreign = 0;
    std::int64_t last_foreign_ns = 0;
  };

  DdsHostLinkConfig cfg;
  wire::DdsConfig dds_config;
  wire::SecurityConfig security;
  std::array<ListenerArg, 3> listener_args{};
  std::array<wire::SpscRing<RxItem, kHostRxRingCapacity>, kKinds>
      rings{};  ///< one per message kind
  std::array<FixedFifo<Staged, kHostStagingCapacity>, kKinds> staged{};
  /// The bound watchdog participant as the listeners see it (0: none bound); the loop owns it.
  std::atomic<std::uint64_t> bound_atomic{0};
  /// Heartbeat writers that left (publication-matched listener), for the loop.
  wire::SpscRing<std::uint64_t, 16> writers_gone{};
  std::array<std::atomic<std::uint64_t>, kKinds> refused_at_listener{};
  std::array<std::atomic<std::uint64_t>, kKinds> ring_overflow_kind{};
  std::atomic<std::uint64_t> unknown_writer{0};
  std::atomic<std::uint64_t> ring_overflow{0};
  std::atomic<std::uint64_t> take_errors{0};
  /// DDS and writer-thread wake-up calls that failed at run time (both threads).
  std::atomic<std::uint64_t> runtime_errors{0};
  std::atomic<std::uint64_t> deadline_missed{0};
  wire::ImpairmentPlan plan;
  wire::ImpairedChannel<RxItem> rx;
  wire::ImpairedChannel<TxItem> tx;
  std::array<wire::SequenceFilter, kKinds> filter{};
  std::array<std::uint32_t, kKinds> offset{};          ///< PC seq -> firmware seq, per writer
  std::array<std::uint32_t, kKinds> delivered_last{};  ///< last firmware seq delivered
  std::array<std::uint64_t, kKinds>
      numbering_owner{};  ///< participant whose numbering `offset` maps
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
  wire::FaultStats tx_stats_snapshot{};
  std::uint64_t write_errors = 0;   ///< guarded by tx_stats_mutex
  StateWriteTiming state_timing{};  ///< guarded by tx_stats_mutex

  // Pre-wake: states leave at a steady period, so the writer thread wakes on its own timer
  // kPrewakeNs before the next one is due and spins (at most kPrewakeSpinMaxNs) until publish()
  // has put it in the ring: the state does not wait for the thread's wake-up (docs/link.md,
  // "Where the round trip goes"). It spins one priority below Cyclone's threads, never in their
  // way.
  static constexpr std::int64_t kPrewakeNs = 200'000;
  static constexpr std::int64_t kPrewakeSpinMaxNs = 2'000'000;
  std::atomic<std::int64_t> next_state_ns{0};  ///< publish(): when the next state is expected
  std::int64_t last_state_nominal_ns = -1;     ///< loop thread only
  std::uint64_t prewake_spins = 0, prewake_misses = 0;  ///< guarded by tx_stats_mutex

  /// Sleeps until `until` or a post; false when the time ran out. Anything but a wake-up or
  /// the timeout is counted; the thread then runs its pass now (early, never late).
  bool wait_until(std::int64_t until) {
    const timespec ts{static_cast<time_t>(until / 1'000'000'000),
                      static_cast<long>(until % 1'000'000'000)};
    for (;;) {
      if (sem_clockwait(&tx_sem, CLOCK_MONOTONIC, &ts) == 0) return true;
      if (errno == EINTR) continue;
      if (errno != ETIMEDOUT) runtime_errors.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
  }
  /// Spins until the ring holds something, the writer stops, or `end`.
  void spin_for_state(std::int64_t end) {
    while (tx_ring.size() == 0 && !tx_stop.load(std::memory_order_relaxed) &&
           monotonic_ns() < end) {
#if defined(__x86_64__) || defined(__i386__)
      __builtin_ia32_pause();
#endif
    }
    const std::lock_guard<std::mutex> lock(tx_stats_mutex);
    ++prewake_spins;
    if (tx_ring.size() == 0) ++prewake_misses;
  }
  /// True when the thread runs SCHED_FIFO (now one below Cyclone's threads). Without real-time
  /// scheduling a spin would compete with the loop for the CPU: no pre-wake then.
  static bool below_cyclone_threads() {
    int policy = 0;
    sched_param sp{};
    if (pthread_getschedparam(pthread_self(), &policy, &sp) != 0 || policy != SCHED_FIFO) {
      return false;
    }
    if (sp.sched_priority <= 1) return false;
    --sp.sched_priority;
    return pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp) == 0;
  }
  void writer_main() {
    const bool prewake_enabled = below_cyclone_threads();
    TxOffer o;
    TxItem item;
    for (;;) {
      const std::int64_t now0 = monotonic_ns();
      std::int64_t until = std::min(tx.next_release_ns(), now0 + 100'000'000);
      const std::int64_t prewake = next_state_ns.load(std::memory_order_relaxed) - kPrewakeNs;
      const bool spin = prewake_enabled && prewake > now0 && prewake < until;
      if (spin) until = prewake;
      if (until > now0 && !wait_until(until) && spin) spin_for_state(prewake + kPrewakeSpinMaxNs);
      const bool stopping = tx_stop.load(std::memory_order_acquire);
      while (tx_ring.pop(o)) tx.offer(o.item, o.t_ns);
      const std::uint64_t errors = write_due(item);
      {
        const std::lock_guard<std::mutex> lock(tx_stats_mutex);
        tx_stats_snapshot = tx.stats();
        write_errors += errors;
      }
      if (stopping) return;
    }
  }
  /// Writes what the tx link releases by now; returns the number of refused writes.
  std::uint64_t write_due(TxItem& item) {
    std::uint64_t errors = 0;
    while (tx.pop_due(monotonic_ns(), item)) {
      if (item.topic != kTxState) {
        if (!ack_writer.write(item.u.ack).ok()) ++errors;
        continue;
      }
      const std::int64_t w0 = monotonic_ns();
      if (!state_writer.write(item.u.state).ok()) ++errors;
      const std::int64_t w1 = monotonic_ns();
      const std::lock_guard<std::mutex> lock(tx_stats_mutex);
      state_timing.handoff.record_ns(w0 - item.u.state.publish_time_ns);
      state_timing.write.record_ns(w1 - w0);
    }
    return errors;
  }
  void stop_writer() noexcept {
    if (!tx_thread.joinable()) return;
    tx_stop.store(true, std::memory_order_release);
    // Not posted (counted): the writer still sees tx_stop at its next timeout (<= 100 ms).
    if (sem_post(&tx_sem) != 0) runtime_errors.fetch_add(1, std::memory_order_relaxed);
    tx_thread.join();
  }

  std::uint32_t echo_seq = 0;
  std::int64_t echo_send_time_ns = 0;
  std::int64_t echo_release_ns = 0;
  std::uint64_t publish_calls = 0;
  std::uint32_t state_seq = 0;
  DdsLinkCounters c{};
  // Binding (loop thread): who the one accepted watchdog is.
  std::uint64_t bound = 0;
  std::uint64_t bound_hb_writer = 0;     ///< its heartbeat writer (publication handle)
  std::int64_t bound_hb_arrival_ns = 0;  ///< arrival of its newest heartbeat
  std::uint64_t first_bound = 0;         ///< the first participant ever bound (restart counting)
  wire::RecentHandles<kMaxIntruders> intruders{};
  /// Heartbeat writers that left the domain: a sample of theirs still queued never binds (it
  /// would bind a watchdog that is gone, and its successor would then be taken for an intruder).
  wire::RecentHandles<kMaxIntruders> ended_writers{};

  [[nodiscard]] bool is_intruder(std::uint64_t p) const noexcept { return intruders.contains(p); }
  /// Marks p when the bound watchdog is live (its heartbeat younger than late_ns): a second
  /// live writer. Once marked, p is never bound while it lives (the table keeps the last 16).
  void notice_foreign(std::uint64_t p, std::int64_t t_ns) noexcept {
    if (bound == 0 || p == bound || p == 0 || is_intruder(p)) return;
    if (t_ns - bound_hb_arrival_ns > cfg.heartbeat_late_ns) return;
    if (intruders.insert(p)) ++c.intruders;
  }
  void unbind() noexcept {
    bound = 0;
    bound_hb_writer = 0;
    bound_atomic.store(0, std::memory_order_release);
    c.bound_participant = 0;
    c.bound_guid = {};
  }
  void bind(const RxItem& it) noexcept {
    bound = it.participant;
    bound_hb_writer = it.writer;
    bound_hb_arrival_ns = it.arrival_ns;
    bound_atomic.store(bound, std::memory_order_release);
    ++c.bindings;
    if (first_bound == 0)
      first_bound = bound;
    else if (bound != last_bound)
      ++c.watchdog_restarts;
    last_bound = bound;
    c.bound_participant = bound;
    c.bound_guid = it.guid;
    for (auto& f : filter) f.reset();  // a new binding starts new sequences
  }
  std::uint64_t last_bound = 0;

  /// The link's own NACK of a request or motion it rejected (the PC's sequence number).
  void nack(std::size_t kind, std::uint32_t pc_seq, fw::AckCode code, std::int64_t t_ns) noexcept {
    wire::Ack w;
    w.kind = static_cast<wire::RequestKind>(kind);
    w.seq = pc_seq;
    w.code = static_cast<wire::AckCode>(code);
    w.controller_time_ns = t_ns;
    TxOffer o;
    o.item.topic = kTxAck;
    o.t_ns = t_ns;
    wire::encode(w, o.item.u.ack);
    if (tx_ring.push(o)) {
      ++c.acks_published;
      ++c.nacks;
    } else {
      tx_ring_overflow.fetch_add(1, std::memory_order_relaxed);
    }
  }
  void reject(wire::RejectReason r) noexcept {
    ++c.rejected[static_cast<std::size_t>(r)];
    ++c.malformed;
  }

  // Last: deleted first (explicitly, in ~DdsHostLink), so no listener runs on freed rings.
  wire::Participant participant;
  wire::Topic state_topic, heartbeat_topic, request_topic, motion_topic, ack_topic;
  wire::Writer<vigil_wire_RobotState> state_writer;
  wire::Writer<vigil_wire_Ack> ack_writer;
  wire::Reader<vigil_wire_Heartbeat> heartbeat_reader;
  wire::Reader<vigil_wire_Request> request_reader;
  wire::Reader<vigil_wire_MotionInstruction> motion_reader;

  /// Runs on a Cyclone thread: takes everything, drops what a participant other than the
  /// bound watchdog wrote (counted, noticed for the loop), and pushes the rest, stamped on
  /// arrival, into its kind's ring: a flood of one kind cannot fill another kind's ring.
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
          case kRxHeartbeat:
            ptrs[i] = &items[i].u.heartbeat;
            break;
          case kRxRequest:
            ptrs[i] = &items[i].u.request;
            break;
          default:
            ptrs[i] = &items[i].u.motion;
            break;
        }
      }
      const dds_return_t n = dds_take(reader, ptrs, infos, kBatch, kBatch);
      if (n < 0) {
        m.take_errors.fetch_add(1, std::memory_order_relaxed);
        return;
      }
      if (n == 0) return;
      const std::int64_t t = monotonic_ns();
      const std::uint64_t bound = m.bound_atomic.load(std::memory_order_acquire);
      for (dds_return_t i = 0; i < n; ++i) {
        if (!infos[i].valid_data) continue;
        RxItem& it = items[i];
        it.topic = a->topic;
        switch (a->topic) {
          case kRxHeartbeat:
            it.kind = static_cast<std::uint8_t>(kHb);
            break;
          case kRxMotion:
            it.kind = static_cast<std::uint8_t>(kMotion);
            break;
          default: {
            const std::uint8_t k = it.u.request.kind;
            // Unknown kinds go with the lowest-priority requests; decoding rejects them there.
            it.kind = (k == kMonitor || k == kEStop) ? k : static_cast<std::uint8_t>(kFeedback);
            break;
          }
        }
        it.writer = infos[i].publication_handle;
        it.participant = a->writers.participant_of(reader, it.writer, it.guid);
        it.arrival_ns = t;
        if (it.participant == 0) {
          m.unknown_writer.fetch_add(1, std::memory_order_relaxed);
          continue;
        }
        if (bound != 0 && it.participant != bound) {
          m.refused_at_listener[it.kind].fetch_add(1, std::memory_order_relaxed);
          if (it.participant != a->last_foreign || t - a->last_foreign_ns > 10'000'000) {
            if (a->foreign.push(it.participant)) {
              a->last_foreign = it.participant;
              a->last_foreign_ns = t;
            }
          }
          continue;
        }
        if (!m.rings[it.kind].push(it)) {
          m.ring_overflow.fetch_add(1, std::memory_order_relaxed);
          m.ring_overflow_kind[it.kind].fetch_add(1, std::memory_order_relaxed);
        }
      }
    }
  }
  /// Discovery thread: a heartbeat writer left (the watchdog ended): the loop may unbind at once.
  static void on_publication_matched(dds_entity_t, const dds_subscription_matched_status_t st,
                                     void* arg) {
    auto* a = static_cast<ListenerArg*>(arg);
    if (st.current_count_change < 0) (void)a->self->writers_gone.push(st.last_publication_handle);
  }
  static void on_deadline_missed(dds_entity_t, const dds_requested_deadline_missed_status_t st,
                                 void* arg) {
    auto* a = static_cast<ListenerArg*>(arg);
    a->self->deadline_missed.store(st.total_count, std::memory_order_relaxed);
  }

  /// Accepts or drops one PC message by (writer, sequence); renumbers it so that the firmware
  /// sees one increasing sequence per kind even across watchdog restarts.
  /// A watchdog participant numbers each kind from 1: its numbering starts after everything
  /// delivered so far, the first time one of its requests or heartbeat-carried decisions is seen.
  void own_numbering(std::size_t kind, std::uint64_t participant) noexcept {
    if (numbering_owner[kind] == participant) return;
    numbering_owner[kind] = participant;
    offset[kind] = delivered_last[kind];
  }
  /// The firmware seq of request `pc_seq` of `kind` that a heartbeat's decision names (0: none,
  /// or an implausible step past the last one delivered). Delivers nothing: the request itself
  /// gets the same number when it arrives.
  std::uint32_t decision_seq(std::size_t kind, std::uint64_t participant,
                             std::uint32_t pc_seq) noexcept {
    if (pc_seq == 0) return 0;
    own_numbering(kind, participant);
    const std::uint32_t pc_last = delivered_last[kind] - offset[kind];
    if (pc_seq > pc_last && pc_seq - pc_last > kMaxSequenceStep) {
      reject(wire::RejectReason::SequenceJump);
      return 0;
    }
    return offset[kind] + pc_seq;
  }
  bool admit(std::size_t kind, std::uint64_t writer, std::uint64_t participant,
             std::uint32_t pc_seq, std::uint32_t& fw_seq) noexcept {
    std::uint32_t gap = 0;
    bool new_writer = false;
    switch (filter[kind].check(writer, pc_seq, gap, new_writer)) {
      case wire::SeqVerdict::Duplicate:
        ++c.duplicates_dropped;
        return false;
      case wire::SeqVerdict::Stale:
        ++c.stale_dropped;
        return false;
      case wire::SeqVerdict::Jump:
        reject(wire::RejectReason::SequenceJump);
        return false;
      case wire::SeqVerdict::Accept:
        break;
    }
    c.gaps += gap;
    if (new_writer) offset[kind] = delivered_last[kind];
    own_numbering(kind, participant);
    fw_seq = offset[kind] + pc_seq;
    if (fw_seq <= delivered_last[kind]) {  // a new writer starting below (should not happen)
      offset[kind] = delivered_last[kind] + 1 - pc_seq;
      fw_seq = delivered_last[kind] + 1;
    }
    delivered_last[kind] = fw_seq;
    return true;
  }

  /// The three PC readers, each with its listener (every callback's return code checked).
  Status<Error<DdsHostLinkError>> create_readers(const wire::TopicQos& heartbeat_qos,
                                                 const wire::TopicQos& request_qos,
                                                 const wire::TopicQos& motion_qos) {
    std::array<wire::Listener, 3> listeners;
    for (std::uint8_t t = 0; t < 3; ++t) {
      listener_args[t].self = this;
      listener_args[t].topic = t;
      auto l = wire::Listener::create(&listener_args[t]);
      if (!l) return dds_fail(l.error());
      listeners[t] = std::move(*l);
      if (auto st = listeners[t].on_data_available(&Impl::on_data); !st)
        return dds_fail(st.error());
    }
    if (auto st = listeners[kRxHeartbeat].on_requested_deadline_missed(&Impl::on_deadline_missed);
        !st) {
      return dds_fail(st.error());
    }
    if (auto st = listeners[kRxHeartbeat].on_subscription_matched(&Impl::on_publication_matched);
        !st) {
      return dds_fail(st.error());
    }
    auto hb = wire::Reader<vigil_wire_Heartbeat>::create(
        participant, heartbeat_topic, heartbeat_qos, listeners[kRxHeartbeat].get());
    if (!hb) return dds_fail(hb.error());
    heartbeat_reader = std::move(*hb);
    auto rq = wire::Reader<vigil_wire_Request>::create(participant, request_topic, request_qos,
                                                       listeners[kRxRequest].get());
    if (!rq) return dds_fail(rq.error());
    request_reader = std::move(*rq);
    auto mo = wire::Reader<vigil_wire_MotionInstruction>::create(
        participant, motion_topic, motion_qos, listeners[kRxMotion].get());
    if (!mo) return dds_fail(mo.error());
    motion_reader = std::move(*mo);
    return {};
  }

  // The steps of DdsHostLink::poll, in order. t: the link's real clock.
  /// 1. Binding upkeep: the bound watchdog ended (its heartbeat writer left) or is lost.
  void upkeep_binding(std::int64_t t) noexcept {
    std::uint64_t gone = 0;
    while (writers_gone.pop(gone)) {
      (void)ended_writers.insert(gone);
      if (bound != 0 && gone == bound_hb_writer) {
        unbind();
        ++c.binding_ended;
      }
    }
    if (bound != 0 && t - bound_hb_arrival_ns > cfg.heartbeat_lost_ns) {
      unbind();
      ++c.binding_lost;
    }
    std::uint64_t foreign = 0;
    for (auto& la : listener_args) {
      while (la.foreign.pop(foreign)) notice_foreign(foreign, t);
    }
  }
  /// 2. The listener rings (the bound watchdog's samples, or anyone's while none is bound) into
  ///    the rx link. Heartbeats first, so that a watchdog binds before its requests are judged.
  ///    Each ring holds at most kHostRxRingCapacity: the work is bounded.
  void drain_rings(std::int64_t t) noexcept {
    RxItem item;
    const std::array<std::size_t, kKinds> drain_order{kHb, kEStop, kMonitor, kFeedback, kMotion};
    for (const std::size_t k : drain_order) {
      while (rings[k].pop(item)) {
        if (bound == 0) {
          if (k != kHb || is_intruder(item.participant) || ended_writers.contains(item.writer)) {
            ++c.refused[k];
            continue;
          }
          bind(item);
        }
        if (item.participant != bound) {  // queued before the binding changed
          ++c.refused[k];
          notice_foreign(item.participant, t);
          continue;
        }
        if (k == kHb) bound_hb_arrival_ns = std::max(bound_hb_arrival_ns, item.arrival_ns);
        rx.offer(item, item.arrival_ns);
      }
    }
  }
  /// 3. What the rx link releases goes to its kind's staging queue (full: dropped, counted).
  void stage_released(std::int64_t t) noexcept {
    Staged st;
    while (rx.pop_due(t, st.item, &st.release_ns)) {
      if (!staged[st.item.kind].push(st)) ++c.flood_dropped[st.item.kind];
    }
  }
  /// A heartbeat, validated and admitted, as the firmware's message (and its echo noted).
  bool take_heartbeat(const Staged& st, fw::HostMessage& hb_msg) noexcept {
    const RxItem& it = st.item;
    wire::Heartbeat h;
    if (const wire::DecodeStatus d = wire::decode(it.u.heartbeat, h); !d) {
      reject(d.reason);
      return false;
    }
    std::uint32_t fw_seq = 0;
    if (!admit(kHb, it.writer, it.participant, h.seq, fw_seq)) return false;
    hb_msg.kind = fw::HostMessageKind::Heartbeat;
    hb_msg.seq = fw_seq;
    hb_msg.send_time_ns = h.send_time_ns;
    hb_msg.last_state_seq = h.last_state_seq;
    hb_msg.decision.estop_wanted = h.estop_wanted;
    hb_msg.decision.estop_seq = decision_seq(kEStop, it.participant, h.estop_request_seq);
    hb_msg.decision.monitor_speed_pct = h.monitor_speed_target_pct;
    hb_msg.decision.monitor_speed_seq =
        decision_seq(kMonitor, it.participant, h.monitor_speed_request_seq);
    hb_msg.decision.beep_level = h.beep_level;
    hb_msg.decision.message_code = h.message_code;
    hb_msg.decision.feedback_seq = decision_seq(kFeedback, it.participant, h.feedback_request_seq);
    echo_seq = h.seq;
    echo_send_time_ns = h.send_time_ns;
    echo_release_ns = st.release_ns;
    return true;
  }
  /// A request, validated (a malformed one of a known kind is NACKed) and admitted.
  bool take_request(const RxItem& it, std::int64_t t, fw::HostMessage& msg) noexcept {
    wire::Request r;
    if (const wire::DecodeStatus d = wire::decode(it.u.request, r); !d) {
      reject(d.reason);
      const std::uint8_t raw = it.u.request.kind;
      if (raw == kMonitor || raw == kEStop || raw == kFeedback) {
        nack(raw, it.u.request.seq, fw::AckCode::RejectedMalformed, t);
      }
      return false;
    }
    std::uint32_t fw_seq = 0;
    if (!admit(static_cast<std::size_t>(r.kind), it.writer, it.participant, r.seq, fw_seq)) {
      return false;
    }
    msg.kind = static_cast<fw::HostMessageKind>(r.kind);
    msg.seq = fw_seq;
    msg.send_time_ns = r.send_time_ns;
    msg.monitor_speed_pct = r.monitor_speed_pct;
    msg.beep_level = r.beep_level;
    msg.message_code = r.message_code;
    ++c.requests_taken;
    return true;
  }
  /// A motion instruction, validated (a malformed one is NACKed) and admitted.
  bool take_motion(const RxItem& it, std::int64_t t, fw::HostMessage& msg) noexcept {
    wire::MotionInstruction mi;
    if (const wire::DecodeStatus d = wire::decode(it.u.motion, mi); !d) {
      reject(d.reason);
      nack(kMotion, it.u.motion.seq, fw::AckCode::RejectedMalformed, t);
      return false;
    }
    std::uint32_t fw_seq = 0;
    if (!admit(kMotion, it.writer, it.participant, mi.seq, fw_seq)) return false;
    msg.kind = fw::HostMessageKind::Motion;
    msg.seq = fw_seq;
    msg.send_time_ns = mi.send_time_ns;
    msg.move = mi.move;
    ++c.motions_taken;
    return true;
  }
  /// 4. One kind's staged samples to the firmware, within its budget. Of the heartbeats only
  ///    the newest of a cycle is delivered.
  void hand_over(std::size_t k, std::int64_t t,
                 FixedVector<fw::HostMessage, kMaxHostMessagesPerCycle>& inbox) noexcept {
    std::size_t given = 0;
    bool have_hb = false;
    fw::HostMessage hb_msg;
    Staged st;
    while (given < kBudget[k] && staged[k].pop(st)) {
      fw::HostMessage msg;
      switch (st.item.topic) {
        case kRxHeartbeat:
          if (!take_heartbeat(st, hb_msg)) continue;
          if (have_hb) ++c.heartbeats_superseded;
          have_hb = true;
          // Only the newest heartbeat of a cycle matters: keep taking them (bounded by staging).
          if (!staged[k].empty()) continue;
          msg = hb_msg;
          have_hb = false;
          ++c.heartbeats_taken;
          break;
        case kRxRequest:
          if (!take_request(st.item, t, msg)) continue;
          break;
        default:
          if (!take_motion(st.item, t, msg)) continue;
          break;
      }
      if (inbox.push_back(msg)) ++given;
    }
    if (have_hb && inbox.push_back(hb_msg)) ++c.heartbeats_taken;  // followed by rejected ones
  }
};

Result<std::unique_ptr<DdsHostLink>, Error<DdsHostLinkError>> DdsHostLink::create(
    const DdsHostLinkConfig& cfg, std::int64_t now_ns) {
  if (cfg.publish_every_cycles < 1 || cfg.publish_every_cycles > 100) {
    return Error<DdsHostLinkError>{DdsHostLinkError::BadConfig,
                                   "link.publish_every_cycles must be within 1..100"};
  }
  if (cfg.heartbeat_late_ns <= 0 || cfg.heartbeat_lost_ns <= cfg.heartbeat_late_ns) {
    return Error<DdsHostLinkError>{DdsHostLinkError::BadConfig,
                                   "heartbeat thresholds: need 0 < late < lost"};
  }
  auto conf = wire::resolve_config(cfg.link.dds_config);
  if (!conf) return Error<DdsHostLinkError>{DdsHostLinkError::BadConfig, conf.error().message};
  // Checked before anything else exists: bad credentials stop the controller before its loop.
  auto sec = wire::resolve_security(cfg.link.security, wire::SecurityRole::Controller);
  if (!sec) {
    return Error<DdsHostLinkError>{DdsHostLinkError::Security,
                                   "DDS Security: " + sec.error().message};
  }

  std::unique_ptr<DdsHostLink> self(new DdsHostLink());
  self->impl_ = std::make_unique<Impl>();
  Impl& m = *self->impl_;
  m.cfg = cfg;
  m.dds_config = *conf;
  m.security = *sec;
  auto pp = wire::Participant::create(cfg.link.domain_id, m.dds_config, m.security);
  if (!pp) return dds_fail(pp.error());
  m.participant = std::move(*pp);

#define VIGIL_TRY(dst, expr)              \
  do {                                    \
    auto r_ = (expr);                     \
    if (!r_) return dds_fail(r_.error()); \
    (dst) = std::move(*r_);               \
  } while (0)
  VIGIL_TRY(m.state_topic,
            wire::Topic::create(m.participant, &vigil_wire_RobotState_desc, wire::kStateTopic));
  VIGIL_TRY(m.heartbeat_topic,
            wire::Topic::create(m.participant, &vigil_wire_Heartbeat_desc, wire::kHeartbeatTopic));
  VIGIL_TRY(m.request_topic,
            wire::Topic::create(m.participant, &vigil_wire_Request_desc, wire::kRequestTopic));
  VIGIL_TRY(m.motion_topic, wire::Topic::create(m.participant, &vigil_wire_MotionInstruction_desc,
                                                wire::kMotionTopic));
  VIGIL_TRY(m.ack_topic, wire::Topic::create(m.participant, &vigil_wire_Ack_desc, wire::kAckTopic));

  // QoS per topic: docs/link.md, "Topics and QoS" (the PC side uses the same values).
  const wire::TopicQos state_qos{false, 1, 0};
  const wire::TopicQos heartbeat_qos{false, 1, cfg.heartbeat_period_ns};
  const wire::TopicQos request_qos{true, 16, 0};
  const wire::TopicQos motion_qos{true, 64, 0};
  // Acks are written from the 16 ms loop: a full reliable history must never block it.
  const wire::TopicQos ack_qos{true, 64, 0, 0};
  VIGIL_TRY(m.state_writer,
            wire::Writer<vigil_wire_RobotState>::create(m.participant, m.state_topic, state_qos));
  VIGIL_TRY(m.ack_writer,
            wire::Writer<vigil_wire_Ack>::create(m.participant, m.ack_topic, ack_qos));

  if (auto readers = m.create_readers(heartbeat_qos, request_qos, motion_qos); !readers) {
    return readers.error();
  }
#undef VIGIL_TRY

  m.plan = cfg.plan;
  m.rx.configure(m.plan, wire::Direction::Rx, now_ns);
  m.tx.configure(m.plan, wire::Direction::Tx, now_ns);
  if (sem_init(&m.tx_sem, 0, 0) != 0)
    return Error<DdsHostLinkError>{DdsHostLinkError::System,
                                   "sem_init failed for the DDS writer thread"};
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

void DdsHostLink::poll(
    std::int64_t /*now_ns*/,
    FixedVector<firmware::HostMessage, kMaxHostMessagesPerCycle>& inbox) noexcept {
  Impl& m = *impl_;
  // Link time is the real clock (the listeners stamp arrivals with it), not the loop's nominal
  // time.
  const std::int64_t t = monotonic_ns();
  m.upkeep_binding(t);
  m.drain_rings(t);
  m.stage_released(t);
  // E-stops first, then the newest heartbeat, then the rest. Every sample is validated before
  // use.
  for (const std::size_t k : kPriority) m.hand_over(k, t, inbox);
}

std::uint32_t DdsHostLink::publish(std::int64_t now_ns, const firmware::StepOutput& out) noexcept {
  Impl& m = *impl_;
  const std::int64_t t = monotonic_ns();
  for (const fw::Ack& a : out.acks) {
    if (a.kind == fw::HostMessageKind::Heartbeat)
      continue;  // heartbeats are acknowledged by the state echo
    const auto kind = static_cast<std::size_t>(a.kind);
    if (kind >= kKinds) continue;
    wire::Ack w;
    w.kind = static_cast<wire::RequestKind>(a.kind);
    w.seq = a.seq - m.offset[kind];
    w.code = static_cast<wire::AckCode>(a.code);
    w.controller_time_ns = out.controller_time_ns;
    TxOffer o;
    o.item.topic = kTxAck;
    o.t_ns = t;
    wire::encode(w, o.item.u.ack);
    if (m.tx_ring.push(o))
      ++m.c.acks_published;
    else
      m.tx_ring_overflow.fetch_add(1, std::memory_order_relaxed);
  }
  std::uint32_t published = 0;
  if (m.publish_calls++ % m.cfg.publish_every_cycles == 0) {
    wire::RobotState s = out.published();  // then the link's own fields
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
    if (m.tx_ring.push(o))
      ++m.c.states_published;
    else
      m.tx_ring_overflow.fetch_add(1, std::memory_order_relaxed);
    published = s.seq;  // numbered even if the ring was full: an echo of it cannot come, no harm
    // The next state is due one state period (in the loop's nominal time) after this one.
    const std::int64_t period = m.last_state_nominal_ns >= 0 ? now_ns - m.last_state_nominal_ns : 0;
    m.last_state_nominal_ns = now_ns;
    m.next_state_ns.store(period > 0 && period <= 1'000'000'000 ? t + period : 0,
                          std::memory_order_relaxed);
  }
  // Never blocks; wakes the writer thread. Not posted (counted): the writer writes at its next
  // timeout (<= 100 ms) instead, and the watchdog's supervision sees the late states.
  if (sem_post(&m.tx_sem) != 0) m.runtime_errors.fetch_add(1, std::memory_order_relaxed);
  return published;
}

DdsLinkCounters DdsHostLink::counters() const noexcept {
  DdsLinkCounters c = impl_->c;
  c.take_errors = impl_->take_errors.load(std::memory_order_relaxed);
  c.dds_errors = impl_->runtime_errors.load(std::memory_order_relaxed);
  c.heartbeat_deadline_missed = impl_->deadline_missed.load(std::memory_order_relaxed);
  {
    const std::lock_guard<std::mutex> lock(impl_->tx_stats_mutex);
    c.tx = impl_->tx_stats_snapshot;
    c.write_errors = impl_->write_errors;
  }
  c.tx.overflow += impl_->tx_ring_overflow.load(std::memory_order_relaxed);
  c.ring_overflow = impl_->ring_overflow.load(std::memory_order_relaxed);
  c.unknown_writer = impl_->unknown_writer.load(std::memory_order_relaxed);
  for (std::size_t k = 0; k < kKinds; ++k) {
    c.refused[k] += impl_->refused_at_listener[k].load(std::memory_order_relaxed);
    c.flood_dropped[k] += impl_->ring_overflow_kind[k].load(std::memory_order_relaxed);
  }
  c.rx = impl_->rx.stats();
  return c;
}

StateWriteTiming DdsHostLink::state_write_timing() const {
  const std::lock_guard<std::mutex> lock(impl_->tx_stats_mutex);
  StateWriteTiming t = impl_->state_timing;
  t.prewake_spins = impl_->prewake_spins;
  t.prewake_misses = impl_->prewake_misses;
  return t;
}

const wire::DdsConfig& DdsHostLink::dds_config() const noexcept { return impl_->dds_config; }
const wire::SecurityConfig& DdsHostLink::security() const noexcept { return impl_->security; }
const DdsHostLinkConfig& DdsHostLink::config() const noexcept { return impl_->cfg; }

bool DdsHostLink::connected() const noexcept {
  return impl_->heartbeat_reader.matched_writers() > 0 && impl_->state_writer.matched_readers() > 0;
}

std::string guid_text(const std::array<std::uint8_t, 16>& g) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string s;
  for (std::size_t i = 0; i < g.size(); ++i) {
    if (i > 0 && i % 4 == 0) s += ':';
    s += kHex[g[i] >> 4];
    s += kHex[g[i] & 15];
  }
  return s;
}

std::string link_report_json(const DdsHostLink& link) {
  const DdsLinkCounters c = link.counters();
  const auto imp = [](const wire::FaultStats& x) {
    nlohmann::json j = nlohmann::json::object();
    wire::for_each_counter(x, [&](const char* name, std::uint64_t v) { j[name] = v; });
    return j;
  };
  const DdsHostLinkConfig& cfg = link.config();
  nlohmann::json j;
  j["transport"] = "dds";
  j["domain"] = cfg.link.domain_id;
  j["dds_config"] = link.dds_config().origin;
  const wire::SecurityConfig& sec = link.security();
  j["security"] = sec.enabled
                      ? nlohmann::json{{"mode", "secure"},
                                       {"role", wire::to_string(sec.role)},
                                       {"dir", sec.dir},
                                       {"dir_origin", sec.dir_origin},
                                       {"governance", sec.governance},
                                       {"permissions", sec.permissions}}
                      : nlohmann::json{{"mode", "insecure"}, {"warning", wire::insecure_warning()}};
  j["publish_every_cycles"] = cfg.publish_every_cycles;
  j["impairment"] = wire::describe(cfg.plan);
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
  j["dds_errors"] = c.dds_errors;
  j["heartbeat_deadline_missed"] = c.heartbeat_deadline_missed;
  const auto per_kind = [](const std::array<std::uint64_t, kHostKinds>& a) {
    nlohmann::json o = nlohmann::json::object();
    for (std::size_t k = 0; k < kHostKinds; ++k)
      o[wire::to_string(static_cast<wire::RequestKind>(k))] = a[k];
    return o;
  };
  nlohmann::json b;
  b["bound"] = c.bound_participant != 0;
  b["bound_guid"] = c.bound_participant != 0 ? guid_text(c.bound_guid) : std::string();
  b["bindings"] = c.bindings;
  b["lost"] = c.binding_lost;
  b["ended"] = c.binding_ended;
  b["intruders"] = c.intruders;
  b["refused"] = per_kind(c.refused);
  b["unknown_writer"] = c.unknown_writer;
  j["binding"] = b;
  j["flood_dropped"] = per_kind(c.flood_dropped);
  nlohmann::json rj = nlohmann::json::object();
  for (std::size_t r = 1; r < wire::kRejectReasons; ++r)
    rj[wire::to_string(static_cast<wire::RejectReason>(r))] = c.rejected[r];
  j["rejected"] = rj;
  j["heartbeats_superseded"] = c.heartbeats_superseded;
  j["nacks"] = c.nacks;
  j["tx"] = imp(c.tx);
  j["rx"] = imp(c.rx);
  const StateWriteTiming w = link.state_write_timing();
  j["state_handoff_us"] = percentiles_us(w.handoff);
  j["state_write_us"] = percentiles_us(w.write);
  j["state_prewake"] = {{"spins", w.prewake_spins}, {"misses", w.prewake_misses}};
  return j.dump();
}

}  // namespace vigil::sim
